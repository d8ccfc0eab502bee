// The optimiser thread beside a UI thread that keeps editing settings, sending commands and
// reading snapshots (STYLE.md #5). Run under ThreadSanitizer this finds data races; in every
// build it checks that what the UI reads is always a consistent, published state.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <thread>

#include "felis/session/parameters.hpp"
#include "felis/workbench/runner.hpp"

namespace felis::workbench {
namespace {

RunCommand command(RunCommandKind kind, int iterations = 0) {
  RunCommand c;
  c.kind = kind;
  c.iterations = iterations;
  return c;
}

TEST(RunnerConcurrency, UiEditsAndReadsWhileTheOptimiserRuns) {
  Session session;
  session.optimizer.pso.particles = 12;
  session.optimizer.pso.seed = 3;
  session.optimizer.pso.threads = 2;
  OptimiserRunner runner(session);
  runner.send(command(RunCommandKind::kOptimise, 1'000'000));

  std::mt19937 random(11);
  std::uniform_real_distribution<double> penalty(50.0, 300.0);
  int last_iteration = 0;
  int snapshots_with_swarm = 0;
  std::uint64_t last_commands_done = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  for (int frame = 0; std::chrono::steady_clock::now() < end; ++frame) {
    // The UI's frame: read the snapshot in full, as the dashboard does.
    const auto run = runner.snapshot();
    ASSERT_NE(run, nullptr);
    EXPECT_GE(run->commands_done, last_commands_done);
    last_commands_done = run->commands_done;
    if (run->has_swarm()) {
      ++snapshots_with_swarm;
      const Swarm& swarm = *run->swarm();
      EXPECT_EQ(swarm.history.size(), static_cast<std::size_t>(swarm.iteration) + 1);
      EXPECT_TRUE(std::isfinite(swarm.global_best_cost));
      EXPECT_EQ(swarm.positions.cols(), 12);
      // Only Step and Stop follow the first Optimise: the run never restarts, never goes back.
      EXPECT_GE(swarm.iteration, last_iteration);
      last_iteration = swarm.iteration;
      for (double value : swarm.history) EXPECT_TRUE(std::isfinite(value));
    }
    // Edits that keep the swarm (the cost changes) and commands, at UI rates.
    if (frame % 3 == 0) {
      apply_setting(session, "problem.penalty=" + std::to_string(penalty(random)));
      runner.update_session(session);
    }
    if (frame % 50 == 25) runner.send(command(RunCommandKind::kStep, 1'000'000));
    if (frame % 200 == 199) runner.send(command(RunCommandKind::kStop));
    if (frame % 200 == 100) runner.send(command(RunCommandKind::kStep, 1'000'000));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  runner.send(command(RunCommandKind::kStop));
  ASSERT_TRUE(runner.wait_idle(120.0));
  const auto final_run = runner.snapshot();
  EXPECT_FALSE(final_run->running);
  EXPECT_EQ(final_run->commands_done, runner.commands_sent());
  EXPECT_GT(snapshots_with_swarm, 0);
  ASSERT_TRUE(final_run->has_swarm());
  EXPECT_GT(final_run->iteration(), 0);
  // One more iteration takes the last edit: the published best is then the evaluation of the
  // published swarm's best under the settings the UI holds.
  runner.send(command(RunCommandKind::kStep, 1));
  ASSERT_TRUE(runner.wait_idle(120.0));
  const auto stepped = runner.snapshot();
  EXPECT_EQ(stepped->iteration(), final_run->iteration() + 1);
  const FlipProblem problem = make_problem(session);
  EXPECT_DOUBLE_EQ(stepped->best.cost, problem.evaluate(stepped->best_decision).cost);
}

}  // namespace
}  // namespace felis::workbench
