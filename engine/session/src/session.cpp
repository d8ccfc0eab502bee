// The session as a value: its defaults, the engine objects it describes, the map between its
// controls and the decision vector (the basis's), the run it stores and the rule of its result.
// [SECTION] engine objects   [SECTION] controls and the decision vector
// [SECTION] the optimiser and its run   [SECTION] the result's rule
#include "felis/session/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace felis {

int ControlsConfig::values_per_input() const {
  return basis == BasisKind::kFourier ? 2 * harmonics + 1 : intervals + 1;
}

Session::Session() {
  for (auto& values : controls.coefficients) values.assign(controls.values_per_input(), 0.0);
}

void ControlsEvaluation::set(const Evaluation& evaluation) {
  cost = evaluation.cost;
  energy = evaluation.energy;
  terminal_error = evaluation.terminal_error;
  final_state = evaluation.final_state;
  feasible = evaluation.feasible();
}

bool agrees_to_round_off(double a, double b) {
  if (!std::isfinite(a) || !std::isfinite(b)) return a == b || (std::isnan(a) && std::isnan(b));
  return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
}

bool ControlsEvaluation::agrees_with(const ControlsEvaluation& other) const {
  if (feasible != other.feasible || !agrees_to_round_off(cost, other.cost) ||
      !agrees_to_round_off(energy, other.energy)) {
    return false;
  }
  for (int i = 0; i < kStateDim; ++i) {
    if (!agrees_to_round_off(final_state[i], other.final_state[i]) ||
        !agrees_to_round_off(terminal_error[i], other.terminal_error[i])) {
      return false;
    }
  }
  return true;
}

const std::vector<std::string>& optimizer_methods() {
  static const std::vector<std::string> methods(kMethodNames.begin(), kMethodNames.end());
  return methods;
}

// [SECTION] engine objects
std::shared_ptr<const ControlBasis> make_basis(const Session& session) {
  const ControlsConfig& c = session.controls;
  try {
    if (c.basis == BasisKind::kSpline) {
      return std::make_shared<CubicSplineBasis>(session.problem.duration, c.intervals, c.zero_ends);
    }
    return std::make_shared<FourierBasis>(session.problem.duration, c.harmonics);
  } catch (const std::invalid_argument& e) {
    throw SessionError("", "/controls", e.what());
  }
}

FlipProblem make_problem(const Session& session) {
  auto basis = make_basis(session);
  try {
    return FlipProblem(session.model, session.problem, std::move(basis));
  } catch (const std::invalid_argument& e) {
    throw SessionError("", "/problem", e.what());
  }
}

Pso make_pso(const Session& session) {
  try {
    return Pso(session.optimizer.pso);
  } catch (const std::invalid_argument& e) {
    throw SessionError("", "/optimizer/pso", e.what());
  }
}

// [SECTION] controls and the decision vector
Eigen::VectorXd decision_vector(const Session& session) {
  const ControlsConfig& c = session.controls;
  const auto basis = make_basis(session);
  const int n = basis->coefficients_per_input();
  Eigen::VectorXd decision(basis->dimension());
  for (int j = 0; j < kInputDim; ++j) {
    const auto& values = c.coefficients[j];
    if (static_cast<int>(values.size()) != basis->values_per_input()) {
      throw SessionError("", "/controls",
                         "input " + std::to_string(j + 1) + " has " +
                             std::to_string(values.size()) + " values, expected " +
                             std::to_string(basis->values_per_input()));
    }
    const Eigen::Map<const Eigen::VectorXd> stored(values.data(),
                                                   static_cast<Eigen::Index>(values.size()));
    decision.segment(j * n, n) = basis->free_values(stored);
  }
  return decision;
}

void set_decision_vector(Session& session, const Eigen::VectorXd& decision) {
  const auto basis = make_basis(session);
  const int n = basis->coefficients_per_input();
  if (decision.size() != basis->dimension()) {
    throw SessionError("", "/controls",
                       "decision vector has " + std::to_string(decision.size()) +
                           " values, the controls need " + std::to_string(basis->dimension()));
  }
  for (int j = 0; j < kInputDim; ++j) {
    const Eigen::VectorXd stored = basis->stored_values(decision.segment(j * n, n));
    session.controls.coefficients[j].assign(stored.begin(), stored.end());
  }
}

void reshape_controls(Session& session, BasisKind basis, int intervals, bool zero_ends,
                      int harmonics) {
  ControlsConfig& c = session.controls;
  ControlsConfig next = c;
  next.basis = basis;
  next.intervals = intervals;
  next.zero_ends = zero_ends;
  next.harmonics = harmonics;
  const auto n = static_cast<std::size_t>(next.values_per_input());
  const bool sizes_ok = std::all_of(
      c.coefficients.begin(), c.coefficients.end(),
      [&](const auto& v) { return static_cast<int>(v.size()) == c.values_per_input(); });
  for (int j = 0; j < kInputDim; ++j) {
    std::vector<double> values(n, 0.0);
    const auto& old = c.coefficients[j];
    if (sizes_ok && basis == c.basis && basis == BasisKind::kSpline && intervals == c.intervals) {
      values = old;  // same knots: keep them exactly
      if (zero_ends) {
        values.front() = 0.0;
        values.back() = 0.0;
      }
    } else if (sizes_ok && basis == c.basis && basis == BasisKind::kFourier) {
      std::copy_n(old.begin(), std::min(n, old.size()), values.begin());
    } else if (sizes_ok && basis == c.basis && basis == BasisKind::kSpline &&
               std::isfinite(session.problem.duration) && session.problem.duration > 0.0) {
      // The old spline through all its knots, sampled at the new knot times.
      const CubicSplineBasis old_spline(session.problem.duration, c.intervals, false);
      const Eigen::Map<const Eigen::VectorXd> knots(old.data(),
                                                    static_cast<Eigen::Index>(old.size()));
      for (std::size_t k = 0; k < n; ++k) {
        const double t = session.problem.duration * static_cast<double>(k) / intervals;
        values[k] = old_spline.weights(t).dot(knots);
      }
      if (zero_ends) {
        values.front() = 0.0;
        values.back() = 0.0;
      }
    }
    next.coefficients[j] = std::move(values);
  }
  c = std::move(next);
}

bool is_table_one(const Session& s) {
  const ProblemSettings defaults;
  const ControlsConfig controls;
  return s.model == ModelParams{} && s.problem.duration == defaults.duration &&
         s.problem.dt == defaults.dt && s.problem.penalty == defaults.penalty &&
         s.problem.initial == paper_initial_state() &&
         (s.problem.target == paper_target_state() ||
          s.problem.target == paper_printed_target_state()) &&
         s.controls.basis == BasisKind::kSpline && s.controls.intervals == controls.intervals &&
         s.controls.zero_ends;
}

// [SECTION] the optimiser and its run
MethodSettings method_settings(const Session& session, const std::string& source_name) {
  const OptimizerConfig& o = session.optimizer;
  MethodSettings s;
  try {
    s.method = parse_method(o.method);
  } catch (const std::invalid_argument& e) {
    throw SessionError(source_name, "/optimizer/method", e.what());
  }
  s.pso = o.pso;
  s.polish = o.polish;
  s.candidates = o.candidates;
  s.distinct_distance = o.distinct_distance;
  s.handover_window = o.handover_window;
  s.handover_rel = o.handover_rel;
  s.handover_min = o.handover_min;
  s.mlsl = o.mlsl;
  try {
    validate(s.mlsl);
  } catch (const std::invalid_argument& e) {
    throw SessionError(source_name, "/optimizer/mlsl", e.what());
  }
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    throw SessionError(source_name, "/optimizer/polish", e.what());
  }
  return s;
}

MethodState method_state(const Session& session, const std::string& source_name) {
  MethodState state;
  if (!session.result) return state;
  const RunResult& r = *session.result;
  if (r.swarm) {
    state.swarm = *r.swarm;
    state.pso_target = r.swarm->iteration;
    state.method = Method::kPso;
  }
  if (r.mlsl) {
    state.method = Method::kMlsl;
    state.mlsl = *r.mlsl;
    return state;
  }
  if (!r.polish) return state;
  const PolishRecord& p = *r.polish;
  state.method = p.method;
  state.pso_target = p.pso_target;
  state.polish_round_target = p.round_target;
  state.polished_at = p.polished_at;
  state.polishes = p.runs;
  const std::string path = "/result/polish";
  if (uses_pso(state.method) && state.swarm.empty()) {
    throw SessionError(
        source_name, path + "/method",
        std::string("method ") + to_string(state.method) + " needs result.swarm, which is missing");
  }
  if (uses_pso(state.method) && state.pso_target < state.swarm.iteration) {
    throw SessionError(
        source_name, path + "/pso_target",
        "expected an iteration >= the swarm's (" + std::to_string(state.swarm.iteration) + ")");
  }
  return state;
}

void store_method_state(Session& session, const FlipProblem& problem, const MethodState& state,
                        double seconds, StoredControls controls) {
  const double previous = session.result ? session.result->seconds : 0.0;
  if (controls == StoredControls::kMoveToBest)
    set_decision_vector(session, best_of(state).decision);
  RunResult r;
  if (!state.swarm.empty()) {
    r.history = state.swarm.history;
    r.iterations = state.swarm.iteration;
    r.evaluations = state.swarm.evaluations;
    r.swarm = state.swarm;
  }
  if (!state.mlsl.empty()) {
    r.history = state.mlsl.history;
    r.iterations = state.mlsl.units;
    r.evaluations = state.mlsl.evaluations;
    r.mlsl = state.mlsl;
  }
  if (uses_polish(state.method)) {
    double polished = std::numeric_limits<double>::infinity();
    for (const PolishState& p : state.polishes) {
      r.evaluations += p.evaluations;
      if (p.feasible) polished = std::min(polished, p.cost);
    }
    if (std::isfinite(polished)) r.history.push_back(polished);  // the best J after the polish
    r.polish = PolishRecord{state.method, state.pso_target, state.polish_round_target,
                            state.polished_at, state.polishes};
  }
  r.seconds = previous + seconds;
  session.result = std::move(r);
  refresh_result(session, problem);
}

// [SECTION] the result's rule
std::optional<StaleResult> refresh_result(Session& session, const FlipProblem& problem) {
  if (!session.result) return std::nullopt;
  RunResult& r = *session.result;
  const ControlsEvaluation before = r;
  const std::optional<RunBest> before_best = r.run_best;
  const Eigen::VectorXd controls = decision_vector(session);
  const Evaluation of_controls = problem.evaluate(controls);
  r.set(of_controls);
  r.run_best.reset();
  const MethodState state = method_state(session);
  if (!state.empty()) {
    const Eigen::VectorXd best = best_of(state).decision;
    RunBest run_best;
    run_best.at_controls = best.size() == controls.size() && best == controls;
    run_best.set(run_best.at_controls ? of_controls : problem.evaluate(best));
    Session at_best;  // only what the map to stored values reads: T and the basis
    at_best.problem = session.problem;
    at_best.controls = session.controls;
    set_decision_vector(at_best, best);
    run_best.coefficients = at_best.controls.coefficients;
    r.run_best = std::move(run_best);
  }

  StaleResult stale;
  stale.controls = !before.agrees_with(r);
  stale.stored = before;
  if (before_best) {
    stale.stored_run_best = before_best;
    stale.run_best = !r.run_best || before_best->at_controls != r.run_best->at_controls ||
                     !before_best->agrees_with(*r.run_best) ||
                     before_best->coefficients != r.run_best->coefficients;
  }
  if (!stale.controls && !stale.run_best) return std::nullopt;
  return stale;
}

std::optional<StaleResult> refresh_result(Session& session) {
  if (!session.result) return std::nullopt;
  return refresh_result(session, make_problem(session));
}

namespace {

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

// "J = 146.987, energy 138.522, x(T) psi = 2.37129": what `said` states, naming the component of
// x(T) in which it differs most from `other`.
std::string claim_text(const ControlsEvaluation& said, const ControlsEvaluation& other,
                       bool with_state_name) {
  int worst = 0;
  for (int i = 1; i < kStateDim; ++i) {
    if (std::abs(said.final_state[i] - other.final_state[i]) >
        std::abs(said.final_state[worst] - other.final_state[worst])) {
      worst = i;
    }
  }
  const double value = said.final_state[worst];
  std::string text = "J = " + number_text(said.cost) + ", energy " + number_text(said.energy);
  text += std::string(with_state_name ? ", x(T) " : ", ") + kStateNames[worst] + " = " +
          number_text(value);
  if (said.feasible != other.feasible) text += said.feasible ? ", feasible" : ", infeasible";
  return text;
}

}  // namespace

std::string run_best_text(const RunResult& result) {
  if (!result.run_best || result.run_best->at_controls) return {};
  return "the run's best J = " + number_text(result.run_best->cost) +
         " is at other controls (edited after the run)";
}

std::string stale_result_text(const StaleResult& stale, const RunResult& now) {
  std::string text;
  if (stale.controls) {
    text = "the stored result was not that of its controls: it said " +
           claim_text(stale.stored, now, true) + "; they give " +
           claim_text(now, stale.stored, false) + " (recomputed)";
  }
  if (stale.run_best) {
    if (!text.empty()) text += "; ";
    text += "its run_best was not the run's best point";
    if (stale.stored_run_best && now.run_best) {
      text += ": it said " + claim_text(*stale.stored_run_best, *now.run_best, true) +
              (stale.stored_run_best->at_controls ? " at the controls" : " at other controls") +
              ", the run's best gives J = " + number_text(now.run_best->cost) +
              (now.run_best->at_controls ? " at the controls" : " at other controls");
    }
    text += " (recomputed)";
  }
  return text;
}

}  // namespace felis
