// The optimiser runner: a run driven through its queue equals Pso::run, edits reach the next
// iteration, size changes ask for a restart, and the UI's snapshot never waits for an iteration.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/session/session.hpp"
#include "felis/workbench/runner.hpp"
#include "felis/workbench/workbench.hpp"
#include "slow_problem.hpp"

namespace felis::workbench {
namespace {

Session small_session() {
  Session s;
  s.optimizer.pso.particles = 8;
  s.optimizer.pso.seed = 7;
  s.optimizer.pso.threads = 2;
  return s;
}

RunCommand command(RunCommandKind kind, int iterations = 0) {
  RunCommand c;
  c.kind = kind;
  c.iterations = iterations;
  return c;
}

// Loads a PSO run at this swarm (it continues from the swarm's iteration).
RunCommand load_of(const Swarm& swarm) {
  RunCommand load = command(RunCommandKind::kLoad);
  load.state.method = Method::kPso;
  load.state.swarm = swarm;
  load.state.pso_target = swarm.iteration;
  return load;
}

TEST(Runner, OptimiseEqualsPsoRun) {
  const Session session = small_session();
  OptimiserRunner runner(session);
  runner.send(command(RunCommandKind::kOptimise, 15));
  ASSERT_TRUE(runner.wait_idle(60.0));
  const auto run = runner.snapshot();
  ASSERT_TRUE(run->has_swarm());

  const FlipProblem problem = make_problem(session);
  const Pso pso = make_pso(session);
  Swarm expected = pso.initialize(problem);
  pso.run(problem, expected, 15);
  EXPECT_EQ(run->iteration(), 15);
  EXPECT_TRUE(*run->swarm() == expected);
  EXPECT_EQ(run->swarm()->history.size(), 16u);
  EXPECT_DOUBLE_EQ(run->best.cost, problem.evaluate(expected.global_best).cost);
  EXPECT_EQ(run->done, 15);
  EXPECT_FALSE(run->running);
}

TEST(Runner, StepsAndLoadContinueExactly) {
  const Session session = small_session();
  OptimiserRunner runner(session);
  runner.send(command(RunCommandKind::kStep, 4));  // no swarm yet: a new one, then 4
  runner.send(command(RunCommandKind::kStep, 1));
  ASSERT_TRUE(runner.wait_idle(60.0));
  const Swarm after_five = *runner.snapshot()->swarm();
  runner.send(command(RunCommandKind::kStep, 3));
  ASSERT_TRUE(runner.wait_idle(60.0));
  const Swarm after_eight = *runner.snapshot()->swarm();

  // A second runner that loads the five-iteration swarm and continues by three.
  OptimiserRunner other(session);
  other.send(load_of(after_five));
  other.send(command(RunCommandKind::kStep, 3));
  ASSERT_TRUE(other.wait_idle(60.0));
  EXPECT_TRUE(*other.snapshot()->swarm() == after_eight);
  EXPECT_EQ(after_eight.iteration, 8);
}

TEST(Runner, WarmStartAndSeedFromKnots) {
  Session session = small_session();
  session.controls.coefficients[1] = {0, 1.0, -2.0, 0.5, 1.5, 0};
  OptimiserRunner runner(session);
  RunCommand seed = command(RunCommandKind::kSeedFromKnots);
  seed.decision = decision_vector(session);
  runner.send(seed);
  ASSERT_TRUE(runner.wait_idle(60.0));
  const auto run = runner.snapshot();
  ASSERT_TRUE(run->has_swarm());
  EXPECT_EQ(run->iteration(), 0);
  const Eigen::VectorXd particle0 = run->swarm()->positions.col(0);
  EXPECT_TRUE(particle0.isApprox(decision_vector(session)));

  RunCommand wrong = command(RunCommandKind::kSeedFromKnots);
  wrong.decision = Eigen::VectorXd::Zero(3);
  runner.send(wrong);
  ASSERT_TRUE(runner.wait_idle(60.0));
  EXPECT_NE(runner.snapshot()->error.find("free values"), std::string::npos);
}

TEST(Runner, EditsApplyFromTheNextIterationAndSizeChangesAskForARestart) {
  Session session = small_session();
  OptimiserRunner runner(session);
  runner.send(command(RunCommandKind::kOptimise, 3));
  ASSERT_TRUE(runner.wait_idle(60.0));
  const Swarm swarm = *runner.snapshot()->swarm();

  // τ changes the cost but not the size: the best is re-evaluated and the run continues.
  apply_setting(session, "problem.penalty=50");
  runner.update_session(session);
  runner.send(command(RunCommandKind::kStep, 2));
  ASSERT_TRUE(runner.wait_idle(60.0));
  auto run = runner.snapshot();
  EXPECT_EQ(run->iteration(), 5);
  EXPECT_TRUE(run->restart_reason.empty());
  const FlipProblem problem = make_problem(session);
  EXPECT_DOUBLE_EQ(run->best.cost, problem.evaluate(run->swarm()->global_best).cost);
  // The same as stepping the 3-iteration swarm twice with the new τ.
  Swarm expected = swarm;
  make_pso(session).run(problem, expected, 2);
  EXPECT_TRUE(*run->swarm() == expected);

  // N = 6 changes the decision vector's size: no more iterations until a new run.
  apply_setting(session, "controls.intervals=6");
  runner.update_session(session);
  runner.send(command(RunCommandKind::kStep, 2));
  ASSERT_TRUE(runner.wait_idle(60.0));
  run = runner.snapshot();
  EXPECT_EQ(run->iteration(), 5);
  EXPECT_NE(run->restart_reason.find("dimension"), std::string::npos) << run->restart_reason;
  runner.send(command(RunCommandKind::kOptimise, 1));
  ASSERT_TRUE(runner.wait_idle(60.0));
  run = runner.snapshot();
  EXPECT_TRUE(run->restart_reason.empty());
  EXPECT_EQ(run->swarm()->dimension(), 15);
  EXPECT_EQ(run->iteration(), 1);

  // A new seed: the stored swarm's random stream no longer matches.
  apply_setting(session, "optimizer.pso.seed=8");
  runner.update_session(session);
  runner.send(command(RunCommandKind::kStep, 1));
  ASSERT_TRUE(runner.wait_idle(60.0));
  EXPECT_NE(runner.snapshot()->restart_reason.find("seed"), std::string::npos);
}

TEST(Runner, StopAndReset) {
  const Session session = small_session();
  OptimiserRunner runner(session);
  runner.send(command(RunCommandKind::kOptimise, kMaxIterations));
  runner.send(command(RunCommandKind::kStop));
  ASSERT_TRUE(runner.wait_idle(60.0));
  auto run = runner.snapshot();
  EXPECT_FALSE(run->running);
  EXPECT_LT(run->iteration(), kMaxIterations);
  runner.send(command(RunCommandKind::kResetSwarm));
  ASSERT_TRUE(runner.wait_idle(60.0));
  run = runner.snapshot();
  EXPECT_FALSE(run->has_swarm());
  EXPECT_EQ(run->commands_done, 3u);
}

// The slow problem (slow_problem.hpp) on two threads, PSO alone.
Session slow_session() {
  Session s;
  for (const std::string& setting : test::kSlowProblemSettings) apply_setting(s, setting);
  apply_setting(s, "optimizer.pso.threads=2");
  apply_setting(s, "optimizer.method=pso");
  return s;
}

// Stop is honoured within an evaluation, during a swarm's initialisation and in the middle of an
// iteration (it used to wait for the iteration's end: minutes here); the unfinished work is
// discarded, so the run is as it was before it.
TEST(Runner, StopEndsAnInitialisationOrAnIterationAtOnce) {
  const Session session = slow_session();
  using std::chrono::steady_clock;
  {
    OptimiserRunner runner(session);
    runner.send(command(RunCommandKind::kOptimise, 5));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto stop = steady_clock::now();
    runner.send(command(RunCommandKind::kStop));
    ASSERT_TRUE(runner.wait_idle(30.0)) << "Stop waited for the whole initialisation";
    EXPECT_LT(steady_clock::now() - stop, std::chrono::seconds(30));
    EXPECT_FALSE(runner.snapshot()->has_swarm());
  }
  // A swarm at iteration 3, then one more iteration.
  const Swarm swarm = test::made_up_swarm(session, 12, 3);
  OptimiserRunner runner(session);
  runner.send(load_of(swarm));
  runner.send(command(RunCommandKind::kStep, 1));
  // Until the runner shows the iteration under way (its thread runs at a lower priority).
  const auto give_up = steady_clock::now() + std::chrono::seconds(30);
  while (!runner.snapshot()->running && steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(runner.snapshot()->running) << "the iteration ended before Stop: not a test";
  runner.send(command(RunCommandKind::kStop));
  ASSERT_TRUE(runner.wait_idle(30.0)) << "Stop waited for the whole iteration";
  const auto run = runner.snapshot();
  ASSERT_TRUE(run->has_swarm());
  EXPECT_TRUE(*run->swarm() == swarm);  // the unfinished iteration left nothing behind
  EXPECT_FALSE(run->running);
}

// Issue 12, defect 9: the run's statistics add up (its rate is its evaluations over its own
// time), Stop reads "stopped at K of N" (it read "idle (N / N)"), and a finished run "done".
TEST(Runner, RunStatisticsAddUpAndStopIsNotDone) {
  const Session session = small_session();
  OptimiserRunner runner(session);
  runner.send(command(RunCommandKind::kOptimise, 20));
  ASSERT_TRUE(runner.wait_idle(60.0));
  auto run = runner.snapshot();
  EXPECT_FALSE(run->stopped);
  EXPECT_EQ(run->done, 20);
  EXPECT_EQ(run->goal, 20);
  EXPECT_EQ(progress_text(*run), "done (20 / 20)");
  // 20 iterations of 8 particles (the initialisation is counted with the swarm, before the run).
  EXPECT_EQ(run->run_evaluations, 20 * 8);
  ASSERT_GT(run->run_seconds, 0.0);
  EXPECT_DOUBLE_EQ(run->evaluations_per_second,
                   static_cast<double>(run->run_evaluations) / run->run_seconds);
  EXPECT_LE(run->run_seconds, run->seconds);

  runner.send(command(RunCommandKind::kStep, kMaxIterations - 20));
  runner.send(command(RunCommandKind::kStop));
  ASSERT_TRUE(runner.wait_idle(60.0));
  run = runner.snapshot();
  EXPECT_TRUE(run->stopped);
  EXPECT_LT(run->done, run->goal);
  EXPECT_EQ(progress_text(*run),
            "stopped at " + std::to_string(run->done) + " of " + std::to_string(run->goal));
  runner.send(command(RunCommandKind::kStep, 1));
  ASSERT_TRUE(runner.wait_idle(60.0));
  EXPECT_FALSE(runner.snapshot()->stopped);
}

TEST(Runner, BadSettingsAreReportedNotThrown) {
  Session session = small_session();
  OptimiserRunner runner(session);
  session.problem.dt = 0.07;  // T/dt is not an integer: no problem can be made
  runner.update_session(session);
  runner.send(command(RunCommandKind::kOptimise, 5));
  ASSERT_TRUE(runner.wait_idle(60.0));
  const auto run = runner.snapshot();
  EXPECT_FALSE(run->has_swarm());
  EXPECT_NE(run->error.find("dt"), std::string::npos) << run->error;
}

// The polish library's methods go through the same runner: the result is the method driver's.
TEST(Runner, PsoPlusPolishAndPolishEqualTheMethodDriver) {
  Session session = small_session();
  session.optimizer.method = "pso+polish";
  session.optimizer.polish.max_rounds = 2;
  session.optimizer.polish.max_evaluations = 40;
  OptimiserRunner runner(session);
  runner.send(command(RunCommandKind::kOptimise, 6));
  ASSERT_TRUE(runner.wait_idle(120.0));
  const FlipProblem problem = make_problem(session);
  const MethodSettings settings = method_settings(session);
  MethodState expected;
  run_method(problem, settings, expected, 6, std::nullopt);
  auto run = runner.snapshot();
  ASSERT_TRUE(run->has_run());
  EXPECT_TRUE(*run->state == expected);
  EXPECT_FALSE(expected.polishes.empty());
  EXPECT_EQ(run->best_decision, best_of(expected).decision);
  EXPECT_LE(run->best.cost, expected.swarm.global_best_cost);

  // "polish" starts from the current controls (zero torques: feasible, J ≈ 17428).
  session.optimizer.method = "polish";
  runner.update_session(session);
  runner.send(command(RunCommandKind::kOptimise, 0));
  ASSERT_TRUE(runner.wait_idle(120.0));
  MethodState polished;
  run_method(problem, method_settings(session), polished, 0, decision_vector(session));
  run = runner.snapshot();
  EXPECT_TRUE(*run->state == polished);
  EXPECT_FALSE(run->has_swarm());
  EXPECT_LT(run->best.cost, problem.evaluate(decision_vector(session)).cost);
}

}  // namespace
}  // namespace felis::workbench
