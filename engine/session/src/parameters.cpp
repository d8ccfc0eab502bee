// The parameter table of a session: one row per scalar setting (key, default, range, unit,
// tooltip, accessors). parameter_text.cpp holds the checks and text conversions built on it.
#include <cmath>
#include <limits>

#include "parameter_rows.hpp"

// Each row names the fields it sets (designated initialisers); the others keep Parameter's
// defaults. GCC 12 warns of every field so left out (-Wmissing-field-initializers; GCC 13 no
// longer does for designated initialisers), so the table is built with that warning off.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace felis {

// [SECTION] value helpers
namespace {

using namespace parameter_rows;

const char* basis_name(BasisKind kind) {
  return kind == BasisKind::kSpline ? "spline" : "fourier";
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
  rows.push_back({
      .key = std::string(initial ? "problem.x0." : "problem.xf.") + std::to_string(kIndex),
      .type = is_angle ? ParameterType::kAngle : ParameterType::kReal,
      .default_value = defaults[kIndex],
      .low = low,
      .high = high,
      .low_open = open,
      .high_open = open,
      .unit = is_angle ? "rad" : "rad/s",
      .tooltip = std::string(initial ? "Initial " : "Target ") + kStateDescriptions[kIndex] + " (" +
                 kStateNames[kIndex] + ")",
      .resets_run = true,
      .get = initial ? &get_initial<kIndex> : &get_target<kIndex>,
      .set = initial ? &set_initial<kIndex> : &set_target<kIndex>,
  });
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
  rows.push_back({
      .key = "model.I1",
      .type = ParameterType::kReal,
      .default_value = defaults.model.inertia,
      .low = 0.0,
      .high = 1e6,
      .low_open = true,
      .unit = "kg·m²",
      .tooltip = "I1, transverse moment of inertia of one body",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.model.inertia; },
      .set = [](Session& s, const ParameterValue& v) { s.model.inertia = as_real(v); },
  });
  rows.push_back({
      .key = "model.nu",
      .type = ParameterType::kReal,
      .default_value = defaults.model.inertia_ratio,
      .low = 0.0,
      .high = 1e3,
      .low_open = true,
      .tooltip = "ν = I3/I1, axial over transverse moment of inertia",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.model.inertia_ratio; },
      .set = [](Session& s, const ParameterValue& v) { s.model.inertia_ratio = as_real(v); },
  });
  rows.push_back({
      .key = "model.lambda",
      .type = ParameterType::kReal,
      .default_value = defaults.model.mass_ratio,
      .low = 0.0,
      .high = 1e3,
      .low_open = true,
      .tooltip = "λ = m l²/I1, mass ratio",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.model.mass_ratio; },
      .set = [](Session& s, const ParameterValue& v) { s.model.mass_ratio = as_real(v); },
  });

  // Problem (paper eq. 9 and Table I).
  rows.push_back({
      .key = "problem.T",
      .type = ParameterType::kReal,
      .default_value = problem.duration,
      .low = 0.0,
      .high = 1000.0,
      .low_open = true,
      .unit = "s",
      .tooltip = "T, duration of the flip; T/dt must be an integer",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.problem.duration; },
      .set = [](Session& s, const ParameterValue& v) { s.problem.duration = as_real(v); },
  });
  rows.push_back({
      .key = "problem.dt",
      .type = ParameterType::kReal,
      .default_value = problem.dt,
      .low = 0.0,
      .high = 10.0,
      .low_open = true,
      .unit = "s",
      .tooltip = "ΔT, the RK4 step (the paper's sampling time)",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.problem.dt; },
      .set = [](Session& s, const ParameterValue& v) { s.problem.dt = as_real(v); },
  });
  add_states(rows, true, std::make_integer_sequence<int, kStateDim>{});
  add_states(rows, false, std::make_integer_sequence<int, kStateDim>{});
  rows.push_back({
      .key = "problem.penalty",
      .type = ParameterType::kReal,
      .default_value = problem.penalty,
      .low = 0.0,
      .high = 1e6,
      .tooltip = "τ, weight of the terminal error ‖x(T) − x_f‖² in J",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.problem.penalty; },
      .set = [](Session& s, const ParameterValue& v) { s.problem.penalty = as_real(v); },
  });
  rows.push_back({
      .key = "problem.integrator",
      .type = ParameterType::kChoice,
      .default_value = std::string("rk4"),
      .choices = {"rk4", "dopri5"},
      .tooltip = "Integrator of the cost: rk4 with step dt (the paper) or adaptive dopri5",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue {
        return std::string(to_string(s.problem.integrator));
      },
      .set =
          [](Session& s, const ParameterValue& v) {
            s.problem.integrator = parse_integrator(std::get<std::string>(v));
          },
  });
  rows.push_back({
      .key = "problem.dopri5.rtol",
      .type = ParameterType::kReal,
      .default_value = problem.dopri5.rtol,
      .low = 0.0,
      .high = 1.0,
      .low_open = true,
      .high_open = true,
      .tooltip = "Relative tolerance of the dopri5 integrator",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.problem.dopri5.rtol; },
      .set = [](Session& s, const ParameterValue& v) { s.problem.dopri5.rtol = as_real(v); },
  });
  rows.push_back({
      .key = "problem.dopri5.atol",
      .type = ParameterType::kReal,
      .default_value = problem.dopri5.atol,
      .low = 0.0,
      .high = 1.0,
      .low_open = true,
      .high_open = true,
      .tooltip = "Absolute tolerance of the dopri5 integrator",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.problem.dopri5.atol; },
      .set = [](Session& s, const ParameterValue& v) { s.problem.dopri5.atol = as_real(v); },
  });
  rows.push_back({
      .key = "problem.dopri5.max_steps",
      .type = ParameterType::kInteger,
      .default_value = integer(problem.dopri5.max_steps),
      .low = 1,
      .high = kMaxDopri5Steps,
      .tooltip = "Most steps the dopri5 integrator may take (each accepted one is a stored sample)",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return integer(s.problem.dopri5.max_steps); },
      .set = [](Session& s, const ParameterValue& v) { s.problem.dopri5.max_steps = as_int(v); },
  });

  // Controls (paper Sec. III; the Fourier comparison of Sec. V.B).
  rows.push_back({
      .key = "controls.basis",
      .type = ParameterType::kChoice,
      .default_value = std::string("spline"),
      .choices = {"spline", "fourier"},
      .tooltip = "Control parametrisation: natural cubic spline (the paper) or Fourier series",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue {
        return std::string(basis_name(s.controls.basis));
      },
      .set =
          [](Session& s, const ParameterValue& v) {
            const BasisKind kind =
                std::get<std::string>(v) == "spline" ? BasisKind::kSpline : BasisKind::kFourier;
            reshape_controls(s, kind, s.controls.intervals, s.controls.zero_ends,
                             s.controls.harmonics);
          },
  });
  rows.push_back({
      .key = "controls.intervals",
      .type = ParameterType::kInteger,
      .default_value = integer(defaults.controls.intervals),
      .low = 2,
      .high = 1000,
      .tooltip = "N, spline intervals: N + 1 uniform knots per input",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return integer(s.controls.intervals); },
      .set =
          [](Session& s, const ParameterValue& v) {
            reshape_controls(s, s.controls.basis, as_int(v), s.controls.zero_ends,
                             s.controls.harmonics);
          },
  });
  rows.push_back({
      .key = "controls.zero_ends",
      .type = ParameterType::kBoolean,
      .default_value = defaults.controls.zero_ends,
      .tooltip = "Fix the first and last knot values of every input at 0 (the paper)",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.controls.zero_ends; },
      .set =
          [](Session& s, const ParameterValue& v) {
            reshape_controls(s, s.controls.basis, s.controls.intervals, as_bool(v),
                             s.controls.harmonics);
          },
  });
  rows.push_back({
      .key = "controls.harmonics",
      .type = ParameterType::kInteger,
      .default_value = integer(defaults.controls.harmonics),
      .low = 0,
      .high = 100,
      .tooltip = "K, Fourier harmonics: 2K + 1 coefficients per input",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return integer(s.controls.harmonics); },
      .set =
          [](Session& s, const ParameterValue& v) {
            reshape_controls(s, s.controls.basis, s.controls.intervals, s.controls.zero_ends,
                             as_int(v));
          },
  });

  add_optimizer_rows(rows);
  return rows;
}
}  // namespace

std::span<const Parameter> parameters() {
  // A constant table, built once on first use (thread-safe) and never modified.
  static const std::vector<Parameter> table = build_table();
  return table;
}

}  // namespace felis
