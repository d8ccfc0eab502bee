// `felis validate`: reads a session with every check and prints a one-line summary (and a line
// on what a stale stored result said).
#include <memory>

#include "cli_support.hpp"
#include "commands/commands.hpp"
#include "felis/session/files.hpp"

namespace felis::app {

namespace {

std::string controls_text(const Session& s, int dimension) {
  if (s.controls.basis == BasisKind::kFourier) {
    return format("fourier K = %d (%d free values)", s.controls.harmonics, dimension);
  }
  return format("spline N = %d%s (%d free values)", s.controls.intervals,
                s.controls.zero_ends ? ", zero ends" : "", dimension);
}

}  // namespace

void add_validate_command(CLI::App& app, Context& context) {
  auto path = std::make_shared<std::string>();
  CLI::App* command =
      app.add_subcommand("validate", "Check a session file and print a one-line summary");
  command->add_option("SESSION", *path, "Session file (JSON, or a PNG Felis wrote)")->required();
  command->callback([path, &context] {
    const Session session = load_session(*path);
    const FlipProblem problem = make_problem(session);
    make_basis(session);
    std::string summary = format(
        "ok: %s: %s, T = %g s, dt = %g s (%d %s steps), tau = %g; %s, %d particles, %d iterations, "
        "seed %llu",
        path->c_str(), controls_text(session, problem.dimension()).c_str(),
        session.problem.duration, session.problem.dt, problem.steps(),
        to_string(session.problem.integrator), session.problem.penalty,
        session.optimizer.method.c_str(), session.optimizer.pso.particles,
        session.optimizer.iterations, static_cast<unsigned long long>(session.optimizer.pso.seed));
    const RunResult* result = session.result ? &*session.result : nullptr;
    if (result) {
      // The result is always the controls' (the loader made it so); where the run's best is, and
      // what a stale file said, are said beside it.
      summary +=
          format("; result J = %.4f (of the controls) after %d iterations%s", result->cost,
                 result->iterations, result->swarm ? " (swarm stored: optimize continues it)" : "");
      if (const std::string best = run_best_text(*result); !best.empty()) summary += "; " + best;
    } else {
      summary += "; no result";
    }
    *context.out << summary << '\n';
    // A stale claim is no bad input (exit 0): the file loads, and what it said is replaced.
    if (result && result->stale_on_load) {
      *context.out << "stale: " << stale_result_text(*result->stale_on_load, *result) << '\n';
    }
  });
}

}  // namespace felis::app
