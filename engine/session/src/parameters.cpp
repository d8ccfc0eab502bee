// The parameter table of a session: one row per scalar setting (key, default, range, unit,
// tooltip, accessors). parameter_text.cpp holds the checks and text conversions built on it.
#include <cmath>
#include <limits>

#include "felis/session/parameters.hpp"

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

  // The gradient polish (polish and pso+polish; felis/polish/polish.hpp, method.hpp).
  const OptimizerConfig optimizer;
  const PolishSettings& polish = optimizer.polish;
  rows.push_back({
      .key = "optimizer.polish.algorithm",
      .type = ParameterType::kChoice,
      .default_value = std::string(to_string(polish.algorithm)),
      .choices = {"lbfgs", "slsqp"},
      .tooltip = "lbfgs minimises J; slsqp minimises the energy with x(T) = x_f as 9 equality "
                 "constraints",
      .get = [](const Session& s) -> ParameterValue {
        return std::string(to_string(s.optimizer.polish.algorithm));
      },
      .set =
          [](Session& s, const ParameterValue& v) {
            s.optimizer.polish.algorithm = parse_polish_algorithm(std::get<std::string>(v));
          },
  });
  rows.push_back({
      .key = "optimizer.polish.max_evaluations",
      .type = ParameterType::kInteger,
      .default_value = integer(polish.max_evaluations),
      .low = 1,
      .high = 10'000'000,
      .tooltip = "Most objective and gradient evaluations of one polish round (one NLopt run)",
      .get = [](const Session& s) -> ParameterValue {
        return integer(s.optimizer.polish.max_evaluations);
      },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.polish.max_evaluations = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.max_rounds",
      .type = ParameterType::kInteger,
      .default_value = integer(polish.max_rounds),
      .low = 1,
      .high = 100'000,
      .tooltip = "Most rounds each polish runs (fewer when a round improves by < converged_rel)",
      .get = [](const Session& s) -> ParameterValue {
        return integer(s.optimizer.polish.max_rounds);
      },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.polish.max_rounds = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.ftol_rel",
      .type = ParameterType::kReal,
      .default_value = polish.ftol_rel,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .tooltip = "NLopt's relative tolerance on the objective within a round (0: off)",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.polish.ftol_rel; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.polish.ftol_rel = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.xtol_rel",
      .type = ParameterType::kReal,
      .default_value = polish.xtol_rel,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .tooltip = "NLopt's relative tolerance on the decision vector within a round (0: off)",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.polish.xtol_rel; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.polish.xtol_rel = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.converged_rel",
      .type = ParameterType::kReal,
      .default_value = polish.converged_rel,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .tooltip = "A round that lowers the objective by less than this (relative) ends the polish",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.polish.converged_rel; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.polish.converged_rel = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.memory",
      .type = ParameterType::kInteger,
      .default_value = integer(polish.memory),
      .low = 1,
      .high = 1000,
      .tooltip = "lbfgs: stored corrections (at least the dimension makes it full quasi-Newton)",
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.polish.memory); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.polish.memory = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.constraint_tol",
      .type = ParameterType::kReal,
      .default_value = polish.constraint_tol,
      .low = 0.0,
      .high = kInf,
      .low_open = true,
      .high_open = true,
      .unit = "rad",
      .tooltip = "slsqp: tolerance on each |x_i(T) − x_f,i|",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.polish.constraint_tol; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.polish.constraint_tol = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.candidates",
      .type = ParameterType::kInteger,
      .default_value = integer(optimizer.candidates),
      .low = 1,
      .high = 10000,
      .tooltip =
          "pso+polish: polish the global best and up to this many − 1 distinct personal bests",
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.candidates); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.candidates = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.distinct_distance",
      .type = ParameterType::kReal,
      .default_value = optimizer.distinct_distance,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .unit = "N·m",
      .tooltip = "pso+polish: a further start lies at least this far (Euclidean) from every other",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.distinct_distance; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.distinct_distance = as_real(v); },
  });
  return rows;
}
}  // namespace

std::span<const Parameter> parameters() {
  // A constant table, built once on first use (thread-safe) and never modified.
  static const std::vector<Parameter> table = build_table();
  return table;
}

}  // namespace felis
