// `felis simulate`: simulates the session's current controls and reports J, energy and x(T);
// optionally writes the trajectory as CSV.
#include <memory>

#include "felis/io/files.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/trajectory_csv.hpp"

#include "cli_support.hpp"
#include "commands/commands.hpp"

namespace felis::app {

namespace {

struct SimulateOptions {
  std::string session_path;
  std::string csv_path;
  std::string integrator;
  bool json = false;
  std::vector<std::string> settings;
};

Json violation_json(const std::optional<DomainViolation>& violation) {
  if (!violation) return nullptr;
  Json out = Json::object();
  out["message"] = violation->message();
  out["time"] = violation->time;
  out["component"] = violation->component >= 0 ? Json(kStateNames[violation->component]) : Json();
  out["value"] = std::isfinite(violation->value) ? Json(violation->value) : Json();
  return out;
}

void run_simulate(const SimulateOptions& options, const Context& context) {
  Session session = load_session(options.session_path);
  // Simulating writes no session, so edits that would invalidate a stored swarm are fine here.
  apply_settings(session, options.settings, true);
  if (!options.integrator.empty()) {
    apply_setting(session, "problem.integrator=" + options.integrator);
  }
  const io::Inputs inputs = inputs_of({options.session_path});
  if (!options.csv_path.empty()) check_writable(options.csv_path, inputs);

  const FlipProblem problem = make_problem(session);
  const Eigen::VectorXd decision = decision_vector(session);
  const Evaluation evaluation = problem.evaluate(decision);
  const Trajectory trajectory = problem.simulate(decision);
  if (!options.csv_path.empty()) {
    io::write_file(options.csv_path, trajectory_csv(trajectory), inputs);
  }

  const double terminal = session.problem.penalty * evaluation.terminal_error.squaredNorm();
  const Landing landed = landing(evaluation);
  // The session's stored run, when its best lies elsewhere than these controls (as its result
  // says, made again under the settings simulated here).
  std::optional<RunBest> run_best;
  if (session.result) {
    refresh_result(session, problem);
    run_best = session.result->run_best;
  }
  std::ostream& out = *context.out;
  if (options.json) {
    Json summary = Json::object();
    summary["J"] = evaluation.cost;
    summary["energy"] = evaluation.energy;
    summary["terminal_cost"] = terminal;
    summary["terminal_error"] =
        std::vector<double>(evaluation.terminal_error.begin(), evaluation.terminal_error.end());
    summary["xT"] =
        std::vector<double>(evaluation.final_state.begin(), evaluation.final_state.end());
    summary["xf"] =
        std::vector<double>(session.problem.target.begin(), session.problem.target.end());
    summary["feasible"] = evaluation.feasible();
    // felis/problem.hpp's one definition: feasible and every |x(T) − x_f| < kLandingTolerance.
    summary["landed"] = landed.landed;
    summary["landing_tolerance"] = kLandingTolerance;
    summary["largest_error"] = {{"component", kStateNames[landed.worst]},
                                {"value", landed.worst_error}};
    if (run_best) {
      summary["run_best"] = {{"J", run_best->cost}, {"at_controls", run_best->at_controls}};
    }
    summary["violation"] = violation_json(evaluation.violation);
    summary["step_underflow"] = evaluation.step_underflow;
    summary["integrator"] = to_string(session.problem.integrator);
    summary["samples"] = trajectory.time.size();
    out << summary.dump(2) << '\n';
    return;
  }
  out << format("simulated %s with %s: %zu samples over T = %g s\n", options.session_path.c_str(),
                to_string(session.problem.integrator), trajectory.time.size(),
                session.problem.duration);
  if (evaluation.violation) {
    out << "domain violation: " << evaluation.violation->message() << '\n';
    out << format("J = %.6g (the graded cost of an infeasible motion)\n", evaluation.cost);
  } else if (evaluation.step_underflow) {
    out << "dopri5 step size underflow: the motion could not be integrated to T\n";
    out << format("J = %.6g (the graded cost of an infeasible motion)\n", evaluation.cost);
  } else {
    out << format("J = %.4f  (energy %.4f + terminal %.4f)\n", evaluation.cost, evaluation.energy,
                  terminal);
  }
  out << format("energy ∫u·u dt = %.4f\n", evaluation.energy);
  out << landing_text(landed, evaluation) << '\n';
  if (run_best && !run_best->at_controls) {
    out << "these are the session's controls; " << run_best_text(*session.result) << '\n';
  }
  out << format("%-10s %12s %12s %12s\n", "state", "x(T)", "x_f", "error");
  for (int i = 0; i < kStateDim; ++i) {
    out << format("%-10s %12.4f %12.4f %12.4f\n", kStateNames[i], evaluation.final_state[i],
                  session.problem.target[i], evaluation.terminal_error[i]);
  }
  if (!options.csv_path.empty()) out << "wrote " << options.csv_path << '\n';
}

}  // namespace

void add_simulate_command(CLI::App& app, Context& context) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* command = app.add_subcommand(
      "simulate", "Simulate the session's current controls: J, energy, x(T), optional CSV");
  command->add_option("SESSION", options->session_path, "Session file (JSON, or a PNG Felis wrote)")
      ->required();
  command->add_flag("--json", options->json, "Print a JSON summary on stdout");
  command->add_option("--csv", options->csv_path,
                      "Write the trajectory (t, the nine states, u1..u3) as CSV");
  command->add_option("--integrator", options->integrator, "Integrator (default: the session's)")
      ->check(CLI::IsMember({"rk4", "dopri5"}));
  add_set_option(*command, options->settings);
  command->callback([options, &context] { run_simulate(*options, context); });
}

}  // namespace felis::app
