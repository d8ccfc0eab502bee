// The parameter table of a session and the checks and text conversions built on it.
// [SECTION] value helpers   [SECTION] the table   [SECTION] checks and text
#include "felis/parameters.hpp"
#include "felis/pi_fraction.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace felis {

// [SECTION] value helpers
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double as_real(const ParameterValue& v) {
  return std::get<double>(v);
}
int as_int(const ParameterValue& v) {
  return static_cast<int>(std::get<std::int64_t>(v));
}
bool as_bool(const ParameterValue& v) {
  return std::get<bool>(v);
}
std::optional<double> as_optional_real(const ParameterValue& v) {
  if (std::holds_alternative<std::monostate>(v)) return std::nullopt;
  return std::get<double>(v);
}
ParameterValue from_optional(const std::optional<double>& v) {
  if (!v) return std::monostate{};
  return *v;
}
ParameterValue integer(int v) {
  return static_cast<std::int64_t>(v);
}

const char* basis_name(BasisKind kind) {
  return kind == BasisKind::kSpline ? "spline" : "fourier";
}

// Text for a range bound: multiples of π with small denominators are written as such.
std::string bound_text(double value) {
  if (value == kInf) return "∞";
  if (value == -kInf) return "-∞";
  if (const auto fraction = pi_fraction(value, 1e-12, 48)) return pi_fraction_text(*fraction);
  char buffer[32];
  if (value == std::round(value) && std::abs(value) < 1e15) {
    std::snprintf(buffer, sizeof buffer, "%.0f", value);
  } else {
    std::snprintf(buffer, sizeof buffer, "%g", value);
  }
  return buffer;
}

// Builders for the table rows.
Parameter real(std::string key, double default_value, double low, double high, bool low_open,
               bool high_open, std::string unit, std::string tooltip, bool resets_run,
               ParameterValue (*get)(const Session&),
               void (*set)(Session&, const ParameterValue&)) {
  Parameter p;
  p.key = std::move(key);
  p.type = ParameterType::kReal;
  p.default_value = default_value;
  p.low = low;
  p.high = high;
  p.low_open = low_open;
  p.high_open = high_open;
  p.unit = std::move(unit);
  p.tooltip = std::move(tooltip);
  p.resets_run = resets_run;
  p.get = get;
  p.set = set;
  return p;
}

Parameter integer_parameter(std::string key, int default_value, int low, int high,
                            std::string tooltip, bool resets_run,
                            ParameterValue (*get)(const Session&),
                            void (*set)(Session&, const ParameterValue&)) {
  Parameter p;
  p.key = std::move(key);
  p.type = ParameterType::kInteger;
  p.default_value = integer(default_value);
  p.low = low;
  p.high = high;
  p.tooltip = std::move(tooltip);
  p.resets_run = resets_run;
  p.get = get;
  p.set = set;
  return p;
}

Parameter boolean(std::string key, bool default_value, std::string tooltip, bool resets_run,
                  ParameterValue (*get)(const Session&),
                  void (*set)(Session&, const ParameterValue&)) {
  Parameter p;
  p.key = std::move(key);
  p.type = ParameterType::kBoolean;
  p.default_value = default_value;
  p.tooltip = std::move(tooltip);
  p.resets_run = resets_run;
  p.get = get;
  p.set = set;
  return p;
}

Parameter choice(std::string key, std::string default_value, std::vector<std::string> choices,
                 std::string tooltip, bool resets_run, ParameterValue (*get)(const Session&),
                 void (*set)(Session&, const ParameterValue&)) {
  Parameter p;
  p.key = std::move(key);
  p.type = ParameterType::kChoice;
  p.default_value = std::move(default_value);
  p.choices = std::move(choices);
  p.tooltip = std::move(tooltip);
  p.resets_run = resets_run;
  p.get = get;
  p.set = set;
  return p;
}

// One state component of x0 or xf: a template so each row gets its own plain function pointers.
template <int kIndex>
ParameterValue get_initial(const Session& s) {
  return s.problem.initial[kIndex];
}
template <int kIndex>
void set_initial(Session& s, const ParameterValue& v) {
  s.problem.initial[kIndex] = as_real(v);
}
template <int kIndex>
ParameterValue get_target(const Session& s) {
  return s.problem.target[kIndex];
}
template <int kIndex>
void set_target(Session& s, const ParameterValue& v) {
  s.problem.target[kIndex] = as_real(v);
}

const char* const kStateDescriptions[kStateDim] = {
    "ψ, bending angle between the two bodies",
    "θ1, twist of the front body",
    "θ2, twist of the rear body",
    "χ1, Euler angle about e1",
    "χ2, Euler angle about the spine e2 (the righting half turn)",
    "χ3, Euler angle about e3",
    "ψ̇, bending rate",
    "φ̇1 = (θ̇1 + θ̇2)/2, mean twist rate",
    "φ̇2 = (θ̇1 − θ̇2)/2, differential twist rate",
};

// Angles of x0 and xf within 16 turns either way and rates within 1000 rad/s (the paper's are 2π
// and 0): wide for any flip, and a θ1 of 1e308 is refused instead of printed with 300 digits.
constexpr double kMaxStateAngle = 32.0 * kPi;
constexpr double kMaxStateRate = 1000.0;

template <int kIndex>
void add_state_rows(std::vector<Parameter>& rows, bool initial) {
  const bool is_angle = kIndex < 6;
  double low = is_angle ? -kMaxStateAngle : -kMaxStateRate;
  double high = is_angle ? kMaxStateAngle : kMaxStateRate;
  bool open = false;
  if (initial && kIndex == kBend) {
    low = 0.0;
    high = kPi;
    open = true;
  } else if (initial && kIndex == kEuler3) {
    low = -kPi / 2;
    high = kPi / 2;
    open = true;
  }
  const State defaults = initial ? paper_initial_state() : paper_target_state();
  Parameter p = real(std::string(initial ? "problem.x0." : "problem.xf.") + std::to_string(kIndex),
                     defaults[kIndex], low, high, open, open, is_angle ? "rad" : "rad/s",
                     std::string(initial ? "Initial " : "Target ") + kStateDescriptions[kIndex] +
                         " (" + kStateNames[kIndex] + ")",
                     true, initial ? &get_initial<kIndex> : &get_target<kIndex>,
                     initial ? &set_initial<kIndex> : &set_target<kIndex>);
  if (is_angle) p.type = ParameterType::kAngle;
  rows.push_back(std::move(p));
}

template <int... kIndices>
void add_states(std::vector<Parameter>& rows, bool initial,
                std::integer_sequence<int, kIndices...>) {
  (add_state_rows<kIndices>(rows, initial), ...);
}

// [SECTION] the table
std::vector<Parameter> build_table() {
  std::vector<Parameter> rows;
  const Session defaults;
  const PsoSettings pso;
  const ProblemSettings problem;

  // Model (paper Sec. V.A).
  rows.push_back(real(
      "model.I1", defaults.model.inertia, 0.0, 1e6, true, false, "kg·m²",
      "I1, transverse moment of inertia of one body", true,
      [](const Session& s) -> ParameterValue { return s.model.inertia; },
      [](Session& s, const ParameterValue& v) { s.model.inertia = as_real(v); }));
  rows.push_back(real(
      "model.nu", defaults.model.inertia_ratio, 0.0, 1e3, true, false, "",
      "ν = I3/I1, axial over transverse moment of inertia", true,
      [](const Session& s) -> ParameterValue { return s.model.inertia_ratio; },
      [](Session& s, const ParameterValue& v) { s.model.inertia_ratio = as_real(v); }));
  rows.push_back(real(
      "model.lambda", defaults.model.mass_ratio, 0.0, 1e3, true, false, "",
      "λ = m l²/I1, mass ratio", true,
      [](const Session& s) -> ParameterValue { return s.model.mass_ratio; },
      [](Session& s, const ParameterValue& v) { s.model.mass_ratio = as_real(v); }));

  // Problem (paper eq. 9 and Table I).
  rows.push_back(real(
      "problem.T", problem.duration, 0.0, 1000.0, true, false, "s",
      "T, duration of the flip; T/dt must be an integer", true,
      [](const Session& s) -> ParameterValue { return s.problem.duration; },
      [](Session& s, const ParameterValue& v) { s.problem.duration = as_real(v); }));
  rows.push_back(real(
      "problem.dt", problem.dt, 0.0, 10.0, true, false, "s",
      "ΔT, the RK4 step (the paper's sampling time)", true,
      [](const Session& s) -> ParameterValue { return s.problem.dt; },
      [](Session& s, const ParameterValue& v) { s.problem.dt = as_real(v); }));
  add_states(rows, true, std::make_integer_sequence<int, kStateDim>{});
  add_states(rows, false, std::make_integer_sequence<int, kStateDim>{});
  rows.push_back(real(
      "problem.penalty", problem.penalty, 0.0, 1e6, false, false, "",
      "τ, weight of the terminal error ‖x(T) − x_f‖² in J", true,
      [](const Session& s) -> ParameterValue { return s.problem.penalty; },
      [](Session& s, const ParameterValue& v) { s.problem.penalty = as_real(v); }));
  rows.push_back(choice(
      "problem.integrator", "rk4", {"rk4", "dopri5"},
      "Integrator of the cost: rk4 with step dt (the paper) or adaptive dopri5", true,
      [](const Session& s) -> ParameterValue {
        return std::string(to_string(s.problem.integrator));
      },
      [](Session& s, const ParameterValue& v) {
        s.problem.integrator = parse_integrator(std::get<std::string>(v));
      }));
  rows.push_back(real(
      "problem.dopri5.rtol", problem.dopri5.rtol, 0.0, 1.0, true, true, "",
      "Relative tolerance of the dopri5 integrator", true,
      [](const Session& s) -> ParameterValue { return s.problem.dopri5.rtol; },
      [](Session& s, const ParameterValue& v) { s.problem.dopri5.rtol = as_real(v); }));
  rows.push_back(real(
      "problem.dopri5.atol", problem.dopri5.atol, 0.0, 1.0, true, true, "",
      "Absolute tolerance of the dopri5 integrator", true,
      [](const Session& s) -> ParameterValue { return s.problem.dopri5.atol; },
      [](Session& s, const ParameterValue& v) { s.problem.dopri5.atol = as_real(v); }));
  rows.push_back(integer_parameter(
      "problem.dopri5.max_steps", problem.dopri5.max_steps, 1, kMaxDopri5Steps,
      "Most steps the dopri5 integrator may take (each accepted one is a stored sample)", true,
      [](const Session& s) -> ParameterValue { return integer(s.problem.dopri5.max_steps); },
      [](Session& s, const ParameterValue& v) { s.problem.dopri5.max_steps = as_int(v); }));

  // Controls (paper Sec. III; the Fourier comparison of Sec. V.B).
  rows.push_back(choice(
      "controls.basis", "spline", {"spline", "fourier"},
      "Control parametrisation: natural cubic spline (the paper) or Fourier series", true,
      [](const Session& s) -> ParameterValue { return std::string(basis_name(s.controls.basis)); },
      [](Session& s, const ParameterValue& v) {
        const BasisKind kind =
            std::get<std::string>(v) == "spline" ? BasisKind::kSpline : BasisKind::kFourier;
        reshape_controls(s, kind, s.controls.intervals, s.controls.zero_ends, s.controls.harmonics);
      }));
  rows.push_back(integer_parameter(
      "controls.intervals", defaults.controls.intervals, 2, 1000,
      "N, spline intervals: N + 1 uniform knots per input", true,
      [](const Session& s) -> ParameterValue { return integer(s.controls.intervals); },
      [](Session& s, const ParameterValue& v) {
        reshape_controls(s, s.controls.basis, as_int(v), s.controls.zero_ends,
                         s.controls.harmonics);
      }));
  rows.push_back(boolean(
      "controls.zero_ends", defaults.controls.zero_ends,
      "Fix the first and last knot values of every input at 0 (the paper)", true,
      [](const Session& s) -> ParameterValue { return s.controls.zero_ends; },
      [](Session& s, const ParameterValue& v) {
        reshape_controls(s, s.controls.basis, s.controls.intervals, as_bool(v),
                         s.controls.harmonics);
      }));
  rows.push_back(integer_parameter(
      "controls.harmonics", defaults.controls.harmonics, 0, 100,
      "K, Fourier harmonics: 2K + 1 coefficients per input", true,
      [](const Session& s) -> ParameterValue { return integer(s.controls.harmonics); },
      [](Session& s, const ParameterValue& v) {
        reshape_controls(s, s.controls.basis, s.controls.intervals, s.controls.zero_ends,
                         as_int(v));
      }));

  // Optimiser (paper Sec. IV and Table I).
  rows.push_back(choice(
      "optimizer.method", defaults.optimizer.method, optimizer_methods(), "Optimisation method",
      false, [](const Session& s) -> ParameterValue { return s.optimizer.method; },
      [](Session& s, const ParameterValue& v) { s.optimizer.method = std::get<std::string>(v); }));
  rows.push_back(integer_parameter(
      "optimizer.iterations", defaults.optimizer.iterations, 0, kMaxIterations,
      "Iterations one `felis optimize` runs (a stored swarm continues for this many more)", false,
      [](const Session& s) -> ParameterValue { return integer(s.optimizer.iterations); },
      [](Session& s, const ParameterValue& v) { s.optimizer.iterations = as_int(v); }));
  rows.push_back(boolean(
      "optimizer.warm_start", defaults.optimizer.warm_start,
      "Start particle 0 of a new swarm at the session's current controls", false,
      [](const Session& s) -> ParameterValue { return s.optimizer.warm_start; },
      [](Session& s, const ParameterValue& v) { s.optimizer.warm_start = as_bool(v); }));
  rows.push_back(integer_parameter(
      "optimizer.pso.particles", pso.particles, 1, 100000, "M, number of particles", true,
      [](const Session& s) -> ParameterValue { return integer(s.optimizer.pso.particles); },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.particles = as_int(v); }));
  rows.push_back(real(
      "optimizer.pso.inertia", pso.inertia, 0.0, 10.0, false, false, "",
      "ω, inertia weight of eq. (10)", false,
      [](const Session& s) -> ParameterValue { return s.optimizer.pso.inertia; },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.inertia = as_real(v); }));
  rows.push_back(real(
      "optimizer.pso.cognitive", pso.cognitive, 0.0, 10.0, false, false, "",
      "c1, pull towards the particle's own best", false,
      [](const Session& s) -> ParameterValue { return s.optimizer.pso.cognitive; },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.cognitive = as_real(v); }));
  rows.push_back(real(
      "optimizer.pso.social", pso.social, 0.0, 10.0, false, false, "",
      "c2, pull towards the swarm's best", false,
      [](const Session& s) -> ParameterValue { return s.optimizer.pso.social; },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.social = as_real(v); }));
  rows.push_back(real(
      "optimizer.pso.init_low", pso.init_low, -1e6, 1e6, false, false, "N·m",
      "Lower end of the initial box of every coefficient", false,
      [](const Session& s) -> ParameterValue { return s.optimizer.pso.init_low; },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.init_low = as_real(v); }));
  rows.push_back(real(
      "optimizer.pso.init_high", pso.init_high, -1e6, 1e6, false, false, "N·m",
      "Upper end of the initial box of every coefficient", false,
      [](const Session& s) -> ParameterValue { return s.optimizer.pso.init_high; },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.init_high = as_real(v); }));
  rows.push_back(real(
      "optimizer.pso.initial_velocity", pso.initial_velocity, 0.0, 100.0, false, false, "",
      "Initial velocities are uniform in ± this times the box width", false,
      [](const Session& s) -> ParameterValue { return s.optimizer.pso.initial_velocity; },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.initial_velocity = as_real(v); }));
  Parameter bound_low = real(
      "optimizer.pso.bound_low", 0.0, -1e6, 1e6, false, false, "N·m",
      "Hard lower bound on positions (null: off, as the paper)", false,
      [](const Session& s) -> ParameterValue { return from_optional(s.optimizer.pso.bound_low); },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.bound_low = as_optional_real(v); });
  bound_low.nullable = true;
  bound_low.default_value = std::monostate{};
  rows.push_back(bound_low);
  Parameter bound_high = real(
      "optimizer.pso.bound_high", 0.0, -1e6, 1e6, false, false, "N·m",
      "Hard upper bound on positions (null: off, as the paper)", false,
      [](const Session& s) -> ParameterValue { return from_optional(s.optimizer.pso.bound_high); },
      [](Session& s, const ParameterValue& v) {
        s.optimizer.pso.bound_high = as_optional_real(v);
      });
  bound_high.nullable = true;
  bound_high.default_value = std::monostate{};
  rows.push_back(bound_high);
  Parameter max_velocity = real(
      "optimizer.pso.max_velocity", 0.0, 0.0, 1e6, true, false, "N·m",
      "Clamp |V| per component (null: off, as the paper)", false,
      [](const Session& s) -> ParameterValue {
        return from_optional(s.optimizer.pso.max_velocity);
      },
      [](Session& s, const ParameterValue& v) {
        s.optimizer.pso.max_velocity = as_optional_real(v);
      });
  max_velocity.nullable = true;
  max_velocity.default_value = std::monostate{};
  rows.push_back(max_velocity);
  Parameter seed;
  seed.key = "optimizer.pso.seed";
  seed.type = ParameterType::kSeed;
  seed.default_value = pso.seed;
  seed.low = 0.0;
  seed.high = 18446744073709551615.0;
  seed.tooltip = "Seed of the counter-based random generator (64-bit)";
  seed.resets_run = true;
  seed.get = [](const Session& s) -> ParameterValue { return s.optimizer.pso.seed; };
  seed.set = [](Session& s, const ParameterValue& v) {
    s.optimizer.pso.seed = std::get<std::uint64_t>(v);
  };
  rows.push_back(seed);
  rows.push_back(integer_parameter(
      "optimizer.pso.threads", pso.threads, 0, 1024,
      "Threads evaluating the swarm (0: all cores); never changes a result", false,
      [](const Session& s) -> ParameterValue { return integer(s.optimizer.pso.threads); },
      [](Session& s, const ParameterValue& v) { s.optimizer.pso.threads = as_int(v); }));
  return rows;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

// [SECTION] checks and text
std::span<const Parameter> parameters() {
  // A constant table, built once on first use (thread-safe) and never modified.
  static const std::vector<Parameter> table = build_table();
  return table;
}

const Parameter* find_parameter(std::string_view key) {
  for (const Parameter& p : parameters()) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

std::string nearest_key(std::string_view key, const std::vector<std::string>& known) {
  const std::string wanted = lower(key);
  const std::size_t tolerance = std::max<std::size_t>(2, wanted.size() / 3);
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const std::string& candidate : known) {
    // The distance is at least the difference in length: a 10 MB key is compared with nothing
    // (its edit distance would take seconds).
    const std::size_t gap = wanted.size() > candidate.size() ? wanted.size() - candidate.size()
                                                             : candidate.size() - wanted.size();
    if (gap > tolerance) continue;
    const std::size_t d = edit_distance(wanted, lower(candidate));
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best_distance <= tolerance ? best : std::string{};
}

std::string Parameter::json_pointer() const {
  std::string pointer = "/" + key;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  return pointer;
}

std::string Parameter::expectation() const {
  const std::string range = std::string(low_open ? "(" : "[") + bound_text(low) + ", " +
                            bound_text(high) + (high_open ? ")" : "]");
  std::string text;
  switch (type) {
    case ParameterType::kReal:
    case ParameterType::kAngle:
      if (low == -kInf && high == kInf) {
        text = "a finite number";
      } else {
        text = "a number in " + range;
      }
      if (type == ParameterType::kAngle) text += " (or an angle such as \"7pi/12\")";
      break;
    case ParameterType::kInteger:
      text = "an integer in " + range;
      break;
    case ParameterType::kBoolean:
      text = "true or false";
      break;
    case ParameterType::kChoice: {
      text = "one of:";
      for (std::size_t i = 0; i < choices.size(); ++i) {
        text += (i == 0 ? " \"" : ", \"") + choices[i] + "\"";
      }
      break;
    }
    case ParameterType::kSeed:
      text = "an integer in [0, 2^64 - 1]";
      break;
  }
  if (nullable) text += ", or null (off)";
  return text;
}

std::optional<std::string> check_value(const Parameter& p, const ParameterValue& value) {
  const std::string expected = "expected " + p.expectation();
  if (std::holds_alternative<std::monostate>(value)) {
    if (p.nullable) return std::nullopt;
    return expected;
  }
  auto in_range = [&](double v) {
    if (!std::isfinite(v)) return false;
    if (p.low_open ? !(v > p.low) : !(v >= p.low)) return false;
    if (p.high_open ? !(v < p.high) : !(v <= p.high)) return false;
    return true;
  };
  switch (p.type) {
    case ParameterType::kReal:
    case ParameterType::kAngle:
      if (!std::holds_alternative<double>(value) || !in_range(std::get<double>(value))) {
        return expected;
      }
      return std::nullopt;
    case ParameterType::kInteger:
      if (!std::holds_alternative<std::int64_t>(value) ||
          !in_range(static_cast<double>(std::get<std::int64_t>(value)))) {
        return expected;
      }
      return std::nullopt;
    case ParameterType::kBoolean:
      if (!std::holds_alternative<bool>(value)) return expected;
      return std::nullopt;
    case ParameterType::kChoice:
      if (!std::holds_alternative<std::string>(value) ||
          std::find(p.choices.begin(), p.choices.end(), std::get<std::string>(value)) ==
              p.choices.end()) {
        return expected;
      }
      return std::nullopt;
    case ParameterType::kSeed:
      if (!std::holds_alternative<std::uint64_t>(value)) return expected;
      return std::nullopt;
  }
  return expected;
}

ParameterValue parse_parameter_text(const Parameter& p, std::string_view text) {
  const std::string where = "--set " + p.key;
  auto fail = [&]() -> ParameterValue {
    throw SessionError("", where,
                       "expected " + p.expectation() + ", got \"" + shortened(text) + "\"");
  };
  ParameterValue value;
  if (p.nullable && (text == "null" || text == "off" || text == "none")) {
    value = std::monostate{};
  } else {
    switch (p.type) {
      case ParameterType::kReal:
      case ParameterType::kAngle: {
        std::optional<double> number;
        if (p.type == ParameterType::kAngle) {
          number = parse_angle(text);
        } else {
          double v = 0.0;
          const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
          if (ec == std::errc() && end == text.data() + text.size()) number = v;
        }
        if (!number) return fail();
        value = *number;
        break;
      }
      case ParameterType::kInteger: {
        std::int64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size()) return fail();
        value = v;
        break;
      }
      case ParameterType::kSeed: {
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size()) return fail();
        value = v;
        break;
      }
      case ParameterType::kBoolean:
        if (text == "true" || text == "1" || text == "on" || text == "yes") {
          value = true;
        } else if (text == "false" || text == "0" || text == "off" || text == "no") {
          value = false;
        } else {
          return fail();
        }
        break;
      case ParameterType::kChoice:
        value = std::string(text);
        break;
    }
  }
  if (check_value(p, value)) return fail();
  return value;
}

const Parameter& apply_setting(Session& session, std::string_view assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos || equals == 0) {
    throw SessionError("", "--set " + std::string(assignment),
                       "expected key=value, e.g. problem.penalty=100");
  }
  const std::string_view key = assignment.substr(0, equals);
  const std::string_view text = assignment.substr(equals + 1);
  const Parameter* p = find_parameter(key);
  if (!p) {
    std::vector<std::string> keys;
    for (const Parameter& q : parameters()) keys.push_back(q.key);
    const std::string suggestion = nearest_key(key, keys);
    throw SessionError("", "--set " + std::string(key),
                       "unknown parameter" +
                           (suggestion.empty() ? std::string(" (felis optimize --help lists them)")
                                               : " (did you mean \"" + suggestion + "\"?)"));
  }
  const ParameterValue value = parse_parameter_text(*p, text);
  Session edited = session;
  // A stored swarm belongs to the old cost function; the caller decides whether that may go.
  if (p->resets_run) edited.result.reset();
  p->set(edited, value);
  try {
    validate_session(edited);
  } catch (const SessionError& e) {
    throw SessionError("", "--set " + p->key,
                       "the session is invalid with this value: " +
                           (e.path().empty() ? "" : e.path() + ": ") + e.message());
  }
  session = std::move(edited);
  return *p;
}

std::string format_value(const ParameterValue& value) {
  struct Visitor {
    std::string operator()(std::monostate) const { return "off"; }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(std::uint64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const {
      // The shortest text that reads back exactly: plain digits from 1e-4 to 1e7 (100 is "100",
      // 150 "150" and 1000000 "1000000": the shortest %g wrote "1e+02", "1.5e+02", "1e+06"),
      // scientific outside (1e-12, 1e+09).
      char buffer[400];
      const double magnitude = std::abs(v);
      const bool plain = magnitude == 0.0 || (magnitude >= 1e-4 && magnitude <= 1e7);
      const auto [end, error] =
          std::to_chars(buffer, buffer + sizeof buffer, v,
                        plain ? std::chars_format::fixed : std::chars_format::scientific);
      if (error != std::errc()) return std::to_string(v);
      return std::string(buffer, end);
    }
    std::string operator()(const std::string& v) const { return v; }
  };
  return std::visit(Visitor{}, value);
}

}  // namespace felis
