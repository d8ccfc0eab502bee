// The mlsl method (NLopt's G_MLSL_LDS with the exact-gradient L-BFGS): it reaches the paper
// preset's optimum, is deterministic, independent of the thread count, a stop discards a unit
// whole, and a saved state (through the session file) continues exactly.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "felis/polish/method.hpp"

namespace felis {
namespace {

FlipProblem paper_problem() {
  return FlipProblem(ModelParams{}, ProblemSettings{},
                     std::make_shared<CubicSplineBasis>(2.5, 5, true));
}

MethodSettings mlsl_settings(std::uint64_t seed, int threads, int evaluations = 300) {
  MethodSettings s;
  s.method = Method::kMlsl;
  s.pso.seed = seed;
  s.pso.threads = threads;
  s.mlsl.max_evaluations = evaluations;
  return s;
}

// The optimum an independent multistart found (J = 34.4771, README), reached from every seed
// tried; nothing lower exists.
TEST(Mlsl, ReachesThePaperOptimum) {
  const FlipProblem problem = paper_problem();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    MethodState state;
    run_method(problem, mlsl_settings(seed, 1), state, 2, std::nullopt);
    const MethodBest best = best_of(state);
    EXPECT_LE(best.cost, 34.478) << "seed " << seed;
    EXPECT_GE(best.cost, 34.477) << "seed " << seed;
    EXPECT_EQ(best.cost, problem.fitness(best.decision));  // the stored J is the point's
    EXPECT_EQ(state.mlsl.units, 2);
    EXPECT_EQ(state.mlsl.history.size(), 3u);
    EXPECT_LE(state.mlsl.history[2], state.mlsl.history[1]);
    EXPECT_GT(state.mlsl.gradient_evaluations, 0);
    // A unit stays within its budget (NLopt's MLSL may pass it by one) and the initial evaluation.
    EXPECT_LE(state.mlsl.evaluations, 1 + 2 * (300 + 1));
    EXPECT_GE(state.mlsl.evaluations, 2 * 250);
    EXPECT_TRUE(state.swarm.empty());
    EXPECT_TRUE(state.polishes.empty());
  }
}

TEST(Mlsl, DeterministicAndIndependentOfThreads) {
  const FlipProblem problem = paper_problem();
  MethodState a, b, c;
  run_method(problem, mlsl_settings(5, 1), a, 3, std::nullopt);
  run_method(problem, mlsl_settings(5, 2), b, 3, std::nullopt);
  run_method(problem, mlsl_settings(5, 1), c, 3, std::nullopt);
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(a == c);
  // Units of another seed sample other points (their maps differ), so their counts differ.
  MethodState other;
  run_method(problem, mlsl_settings(6, 1), other, 3, std::nullopt);
  EXPECT_FALSE(other.mlsl == a.mlsl);
}

TEST(Mlsl, AStateContinuesExactly) {
  const FlipProblem problem = paper_problem();
  const MethodSettings settings = mlsl_settings(7, 2);
  MethodState whole;
  run_method(problem, settings, whole, 4, std::nullopt);
  for (int stop_after : {0, 1, 3}) {
    MethodState part;
    begin_run(problem, settings, part, 4, std::nullopt);
    for (int k = 0; k < stop_after; ++k) ASSERT_TRUE(advance(problem, settings, part));
    MethodState resumed = part;                               // plain data: a copy is a save
    run_method(problem, settings, resumed, 0, std::nullopt);  // --iterations 0 finishes the plan
    EXPECT_TRUE(resumed == whole) << "stopped after " << stop_after << " units";
  }
  // Planned in two runs (2 units, then 2 more) equals one run of 4.
  MethodState twice;
  run_method(problem, settings, twice, 2, std::nullopt);
  run_method(problem, settings, twice, 2, std::nullopt);
  EXPECT_TRUE(twice == whole);
}

TEST(Mlsl, ARaisedStopDiscardsTheUnitWhole) {
  const FlipProblem problem = paper_problem();
  const MethodSettings settings = mlsl_settings(3, 1, 3000);
  MethodState whole;
  run_method(problem, settings, whole, 1, std::nullopt);
  MethodState part;
  ASSERT_TRUE(begin_run(problem, settings, part, 1, std::nullopt));
  const MethodState before = part;
  const MethodDriver driver(settings);
  const std::atomic<bool> raised{true};
  EXPECT_FALSE(driver.advance(problem, part, &raised));
  EXPECT_TRUE(part == before);
  // Raised from another thread in the middle of the unit's NLopt run (nlopt_force_stop).
  std::atomic<bool> stop{false};
  std::thread raiser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    stop = true;
  });
  const bool ended = driver.advance(problem, part, &stop);
  raiser.join();
  if (!ended) {
    EXPECT_TRUE(part == before);
  }
  while (driver.advance(problem, part)) {
  }
  EXPECT_TRUE(part == whole);
}

TEST(Mlsl, BadSettingsAndBoxesAreRefused) {
  const FlipProblem problem = paper_problem();
  MethodState state;
  MethodSettings s = mlsl_settings(1, 1);
  s.mlsl.max_evaluations = 0;
  EXPECT_THROW(begin_run(problem, s, state, 1, std::nullopt), std::invalid_argument);
  s = mlsl_settings(1, 1);
  s.mlsl.local_ftol_rel = -1.0;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = mlsl_settings(1, 1);
  s.pso.bound_low = 9.0;  // above init_high = 8: the box is empty
  EXPECT_THROW(begin_run(problem, s, state, 1, std::nullopt), std::invalid_argument);
  EXPECT_TRUE(state.empty());
  // The box is the PSO's bounds where set.
  s.pso.bound_low = -2.0;
  s.pso.bound_high = 3.0;
  EXPECT_EQ(mlsl_box(s.pso).low, -2.0);
  EXPECT_EQ(mlsl_box(s.pso).high, 3.0);
}

}  // namespace
}  // namespace felis
