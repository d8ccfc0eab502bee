// `felis optimize --method polish | pso+polish`: the method driver of felis_polish on a session.
#include "commands/optimize_method.hpp"

#include <algorithm>
#include <chrono>

#include "cli_support.hpp"
#include "felis/session/format.hpp"
#include "felis/session/session.hpp"

namespace felis::app {

std::string pso_stability_warning(const PsoSettings& settings) {
  if (in_stability_region(settings)) return {};
  return format(
      "optimize: warning: optimizer.pso inertia %g, cognitive %g, social %g lie outside PSO's "
      "stability region (inertia < 1 and cognitive + social < 24(1 - inertia^2)/(7 - 5 inertia)): "
      "the swarm may diverge; its positions and velocities stay within +-%g\n",
      settings.inertia, settings.cognitive, settings.social, kCoefficientLimit);
}

std::optional<std::string> run_method_optimize(Session& session, const std::string& session_path,
                                               int iterations, std::optional<int> threads,
                                               const InterruptGuard& interrupt, Context& context) {
  MethodSettings settings = method_settings(session, session_path);
  if (threads) settings.pso.threads = *threads;
  const FlipProblem problem = make_problem(session);
  MethodState state = method_state(session, session_path);
  std::optional<Eigen::VectorXd> start;
  const bool fresh = state.empty() || state.method != settings.method;
  if (settings.method == Method::kPolish) {
    // Polish from the current controls unless the session continues its own polish.
    if (fresh || state.method != Method::kPolish) start = decision_vector(session);
  } else if ((fresh && state.swarm.empty()) && session.optimizer.warm_start) {
    start = decision_vector(session);
  }
  const int pso_iterations = uses_pso(settings.method) ? iterations : 0;
  const auto begin = std::chrono::steady_clock::now();
  try {
    if (!begin_run(problem, settings, state, pso_iterations, start, interrupt.stop_flag())) {
      return std::nullopt;
    }
  } catch (const std::invalid_argument& e) {
    throw SessionError(session_path, state.empty() ? "/optimizer" : "/result", e.what());
  }
  // After begin_run, so that a refusal stays the only line (a Ctrl-C during it is honoured too).
  if (uses_pso(settings.method)) *context.err << pso_stability_warning(settings.pso);
  *context.err << "optimize: " << to_string(settings.method)
               << " (Ctrl-C stops and saves the last whole iteration or polish round)\n"
               << std::flush;
  const int first_iteration = state.swarm.iteration;
  const std::int64_t first_evaluations = state.swarm.evaluations;
  Progress progress(context, std::max(0, state.pso_target - first_iteration));
  const MethodDriver driver(settings);
  while (driver.advance(problem, state, interrupt.stop_flag())) {
    if (uses_pso(settings.method) && state.polished_at < 0) {
      progress.update(state.swarm.iteration - first_iteration, state.swarm.global_best_cost,
                      state.swarm.evaluations - first_evaluations);
    }
  }
  progress.finish();
  const bool interrupted = interrupt.requested() && has_work_left(state);
  if (interrupted) {
    *context.err << "optimize: interrupted; the session is saved and `felis optimize SESSION "
                    "--iterations 0` finishes this run exactly\n"
                 << std::flush;
    context.exit_code = interrupt.exit_code();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  store_method_state(session, problem, state, seconds);

  std::string text;
  const char* algorithm = to_string(settings.polish.algorithm);
  if (uses_pso(settings.method)) {
    text += format("  PSO alone   J = %.4f after %d iterations\n", state.swarm.global_best_cost,
                   state.swarm.iteration);
  }
  const MethodBest best = best_of(state);
  for (std::size_t k = 0; k < state.polishes.size(); ++k) {
    const PolishState& p = state.polishes[k];
    std::string from = settings.method == Method::kPolish ? "the controls"
                       : k == 0                           ? "the global best"
                                                          : "a personal best";
    // The objective is J for lbfgs and the energy for slsqp (x(T) = x_f as a constraint).
    const char* objective = settings.polish.algorithm == PolishAlgorithm::kLbfgs ? "J" : "energy";
    text += format(
        "  polish %zu (%s, from %s): %s %.4f -> %.4f, J %.4f, energy %.4f,"
        " max|x(T) - x_f| %.3g, %d rounds, %lld evaluations, %s%s\n",
        k, algorithm, from.c_str(), objective, p.history.front(), p.objective, p.cost, p.energy,
        p.constraint_violation, p.rounds, static_cast<long long>(p.evaluations), p.status.c_str(),
        static_cast<int>(k) == best.source ? "  <- best" : "");
  }
  return text;
}

Json method_summary_json(const Session& session) {
  Json out = Json::object();
  out["method"] = session.optimizer.method;
  if (!session.result) return out;
  const MethodState state = method_state(session);
  if (!state.swarm.empty()) {
    out["pso_J"] = state.swarm.global_best_cost;
    out["pso_iterations"] = state.swarm.iteration;
  }
  Json runs = Json::array();
  for (const PolishState& p : state.polishes) {
    Json run = Json::object();
    run["start_objective"] = p.history.front();  // J (lbfgs) or the energy (slsqp)
    run["objective"] = p.objective;
    run["J"] = p.cost;
    run["energy"] = p.energy;
    run["constraint_violation"] = p.constraint_violation;
    run["rounds"] = p.rounds;
    run["evaluations"] = p.evaluations;
    run["status"] = p.status;
    runs.push_back(run);
  }
  out["polish"] = runs;
  return out;
}

}  // namespace felis::app
