// `felis optimize`'s run: the method driver of felis_polish on a session, for every method.
#include "commands/optimize_method.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>

#include "cli_support.hpp"

namespace felis::app {

std::string pso_stability_warning(const PsoSettings& settings) {
  if (in_stability_region(settings)) return {};
  return format(
      "optimize: warning: optimizer.pso inertia %g, cognitive %g, social %g lie outside PSO's "
      "stability region (inertia < 1 and cognitive + social < 24(1 - inertia^2)/(7 - 5 inertia)): "
      "the swarm may diverge; its positions and velocities stay within +-%g\n",
      settings.inertia, settings.cognitive, settings.social, kCoefficientLimit);
}

std::optional<OptimizeRun> run_method_optimize(Session& session, const std::string& session_path,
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
  const bool mlsl = settings.method == Method::kMlsl;
  const int pso_iterations = uses_pso(settings.method) || mlsl ? iterations : 0;
  const bool resume = !state.swarm.empty();
  const int first_iteration = state.swarm.iteration;
  // The plan is checked before anything is printed, so that a refusal stays the only line: a
  // probe of begin_run with the stop already raised checks it and does no work.
  const auto refuse = [&](const std::invalid_argument& e) {
    // The settings do not fit the problem or the stored run (e.g. a swarm too large): bad input.
    const bool pso = settings.method == Method::kPso;
    return SessionError(session_path,
                        state.empty() ? (pso ? "/optimizer/pso" : "/optimizer")
                                      : (pso ? "/result/swarm" : "/result"),
                        e.what());
  };
  try {
    const std::atomic<bool> stopped{true};
    MethodState probe = state;
    (void)begin_run(problem, settings, probe, pso_iterations, start, &stopped);
  } catch (const std::invalid_argument& e) {
    throw refuse(e);
  }
  if (uses_pso(settings.method)) *context.err << pso_stability_warning(settings.pso);
  const std::string plan = mlsl ? format(", %d unit%s of %d evaluations", iterations,
                                         iterations == 1 ? "" : "s", settings.mlsl.max_evaluations)
                           : !uses_pso(settings.method) || pso_iterations == 0 ? std::string()
                           : resume
                               ? format(" from iteration %d", first_iteration)
                               : format(" after initialising %d particles", settings.pso.particles);
  *context.err << "optimize: " << to_string(settings.method)
               << (uses_pso(settings.method) ? format(", %d iteration%s%s", pso_iterations,
                                                      pso_iterations == 1 ? "" : "s", plan.c_str())
                                             : std::string())
               << (mlsl ? plan : std::string())
               << (mlsl ? " (Ctrl-C stops and saves the last whole unit"
                        : " (Ctrl-C stops and saves the last whole iteration")
               << (uses_polish(settings.method) ? " or polish round" : "") << ")\n"
               << std::flush;
  const auto begin = std::chrono::steady_clock::now();
  try {
    if (!begin_run(problem, settings, state, pso_iterations, start, interrupt.stop_flag())) {
      return std::nullopt;
    }
  } catch (const std::invalid_argument& e) {
    throw refuse(e);
  }
  // The progress line counts from the swarm's first iteration of this run (a new swarm's
  // initialisation is iteration 0).
  const int progress_from = mlsl ? state.mlsl.units : resume ? first_iteration : 0;
  const std::int64_t first_evaluations = mlsl     ? state.mlsl.evaluations
                                         : resume ? state.swarm.evaluations
                                                  : 0;
  Progress progress(context, std::max(0, mlsl ? state.mlsl.unit_target - progress_from
                                              : state.pso_target - progress_from));
  const int planned_target = state.pso_target;
  const MethodDriver driver(settings);
  while (driver.advance(problem, state, interrupt.stop_flag())) {
    if (uses_pso(settings.method) && state.polished_at < 0) {
      progress.update(state.swarm.iteration - progress_from, state.swarm.global_best_cost,
                      state.swarm.evaluations - first_evaluations);
    } else if (mlsl) {
      progress.update(state.mlsl.units - progress_from, state.mlsl.cost,
                      state.mlsl.evaluations - first_evaluations);
    }
  }
  progress.finish();
  if (settings.method == Method::kPsoPolish && state.pso_target < planned_target) {
    *context.err << format(
        "optimize: the swarm stagnated at iteration %d of %d, so the polish took over (the "
        "stagnation hand-over, optimizer.polish.handover_*)\n",
        state.pso_target, planned_target);
  }
  OptimizeRun run;
  run.iterations = (mlsl ? state.mlsl.units : state.swarm.iteration) - progress_from;
  if (interrupt.requested() && has_work_left(state)) {
    if (settings.method == Method::kPso) {
      *context.err << format(
          "optimize: interrupted after %d of %d iterations; the session is saved and optimize "
          "continues it exactly\n",
          run.iterations, pso_iterations);
    } else {
      *context.err << "optimize: interrupted; the session is saved and `felis optimize SESSION "
                      "--iterations 0` finishes this run exactly\n";
    }
    *context.err << std::flush;
    context.exit_code = interrupt.exit_code();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  store_method_state(session, problem, state, seconds);
  run.report = method_report(state, settings);
  return run;
}

std::string report_text(const MethodReport& report) {
  std::string text;
  if (report.method == Method::kPso) return text;  // the summary's J is the swarm's
  if (report.pso_cost) {
    text += format("  PSO alone   J = %.4f after %d iterations\n", *report.pso_cost,
                   report.pso_iterations);
  }
  if (report.mlsl) {
    const MethodReport::Mlsl& m = *report.mlsl;
    text +=
        format("  mlsl: J %.4f -> %.4f, %d unit%s, %lld evaluations (%lld with the gradient), %s\n",
               m.start_cost, m.cost, m.units, m.units == 1 ? "" : "s",
               static_cast<long long>(m.evaluations),
               static_cast<long long>(m.gradient_evaluations), m.status.c_str());
  }
  for (std::size_t k = 0; k < report.starts.size(); ++k) {
    const MethodReport::Start& s = report.starts[k];
    text += format(
        "  polish %zu (%s, from %s): %s %.4f -> %.4f, J %.4f, energy %.4f,"
        " max|x(T) - x_f| %.3g, %d rounds, %lld evaluations, %s%s\n",
        k, to_string(report.algorithm), s.from.c_str(), s.objective.c_str(), s.start_objective,
        s.final_objective, s.cost, s.energy, s.constraint_violation, s.rounds,
        static_cast<long long>(s.evaluations), s.status.c_str(), s.best ? "  <- best" : "");
  }
  return text;
}

Json report_json(const MethodReport& report) {
  Json out = Json::object();
  out["method"] = to_string(report.method);
  if (report.pso_cost) {
    out["pso_J"] = *report.pso_cost;
    out["pso_iterations"] = report.pso_iterations;
  }
  Json runs = Json::array();
  for (const MethodReport::Start& s : report.starts) {
    Json run = Json::object();
    run["start_objective"] = s.start_objective;  // J (lbfgs) or the energy (slsqp)
    run["objective"] = s.final_objective;
    run["J"] = s.cost;
    run["energy"] = s.energy;
    run["constraint_violation"] = s.constraint_violation;
    run["rounds"] = s.rounds;
    run["evaluations"] = s.evaluations;
    run["status"] = s.status;
    runs.push_back(run);
  }
  out["polish"] = runs;
  if (report.mlsl) {
    const MethodReport::Mlsl& m = *report.mlsl;
    Json mlsl = Json::object();
    mlsl["units"] = m.units;
    mlsl["start_J"] = m.start_cost;
    mlsl["J"] = m.cost;
    mlsl["evaluations"] = m.evaluations;
    mlsl["gradient_evaluations"] = m.gradient_evaluations;
    mlsl["status"] = m.status;
    out["mlsl"] = mlsl;
  }
  return out;
}

}  // namespace felis::app
