// PSO: determinism across thread counts, run(n) = n steps, save/restore continuation, settings
// validation, and convergence on a known function.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <utility>

#include "felis/pso.hpp"
#include "felis/thread_pool.hpp"

namespace felis {
namespace {

FlipProblem paper_problem() {
  return FlipProblem(ModelParams{}, ProblemSettings{},
                     std::make_shared<CubicSplineBasis>(2.5, 5, true));
}

PsoSettings with_threads(int threads, std::uint64_t seed = 3) {
  PsoSettings s;
  s.threads = threads;
  s.seed = seed;
  return s;
}

TEST(Pso, SameSeedSameResultForOneAndTwoThreads) {
  const FlipProblem problem = paper_problem();
  const Pso one(with_threads(1)), two(with_threads(2));
  Swarm a = one.initialize(problem), b = two.initialize(problem);
  one.run(problem, a, 60);
  two.run(problem, b, 60);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.global_best_cost, b.global_best_cost);
}

// Many threads on a long trajectory run as fewer: each thread's input table is 240 MB at
// T/dt = 10⁶, and 16 of them took 3.9 GB. The paper's problem keeps every thread.
TEST(Pso, ThreadsOnALongTrajectoryAreBoundedByTheirScratch) {
  ProblemSettings settings;
  settings.dt = 2.5e-6;  // 10⁶ RK4 steps
  const FlipProblem long_problem(ModelParams{}, settings,
                                 std::make_shared<CubicSplineBasis>(2.5, 5, true));
  const FlipProblem::Workspace work = long_problem.make_workspace();
  const std::size_t held =
      (static_cast<std::size_t>(work.stage_inputs.size()) + work.lane_inputs.size()) *
      sizeof(double);
  EXPECT_EQ(long_problem.workspace_bytes(), held);
  EXPECT_GT(held, std::size_t{200} << 20);
  const int threads = threads_within_scratch(16, held);
  EXPECT_EQ(threads, static_cast<int>(kMaxScratchBytes / held));
  EXPECT_LE(static_cast<std::size_t>(threads) * held, kMaxScratchBytes);
  EXPECT_LT(threads, 16);
  EXPECT_EQ(threads_within_scratch(16, paper_problem().workspace_bytes()), 16);
  EXPECT_EQ(threads_within_scratch(3, kMaxScratchBytes * 2), 1);  // one always runs
}

TEST(Pso, DifferentSeedsDiffer) {
  const FlipProblem problem = paper_problem();
  Swarm a = Pso(with_threads(2, 1)).initialize(problem);
  Swarm b = Pso(with_threads(2, 2)).initialize(problem);
  EXPECT_NE(a.positions, b.positions);
}

TEST(Pso, RunEqualsStepsAndResumesFromACopy) {
  const FlipProblem problem = paper_problem();
  const Pso pso(with_threads(2));
  Swarm whole = pso.initialize(problem);
  pso.run(problem, whole, 40);
  Swarm stepped = pso.initialize(problem);
  for (int k = 0; k < 20; ++k) pso.step(problem, stepped);
  const Swarm saved = stepped;  // plain data: a copy is a save
  Swarm resumed = saved;
  Pso(with_threads(1)).run(problem, resumed, 20);  // a different thread count, too
  EXPECT_TRUE(resumed == whole);
  EXPECT_EQ(whole.iteration, 40);
  EXPECT_EQ(whole.history.size(), 41u);
  EXPECT_EQ(whole.evaluations, 20 * 41);
  for (size_t k = 1; k < whole.history.size(); ++k)
    EXPECT_LE(whole.history[k], whole.history[k - 1]);
}

TEST(Pso, ZeroIterationsChangeNothing) {
  const FlipProblem problem = paper_problem();
  const Pso pso(with_threads(2));
  Swarm swarm = pso.initialize(problem);
  const Swarm before = swarm;
  pso.run(problem, swarm, 0);
  EXPECT_TRUE(swarm == before);
  EXPECT_THROW(pso.run(problem, swarm, -1), std::invalid_argument);
}

TEST(Pso, WarmStartPlacesParticleZeroAndBoundsHold) {
  const FlipProblem problem = paper_problem();
  PsoSettings s = with_threads(2);
  s.bound_low = -3.0;
  s.bound_high = 3.0;
  s.max_velocity = 1.0;
  const Pso pso(s);
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(12, 0.5);
  Swarm swarm = pso.initialize(problem, start);
  EXPECT_EQ(swarm.positions.col(0), start);
  pso.run(problem, swarm, 30);
  EXPECT_LE(swarm.positions.maxCoeff(), 3.0);
  EXPECT_GE(swarm.positions.minCoeff(), -3.0);
  EXPECT_LE(swarm.velocities.cwiseAbs().maxCoeff(), 1.0);
}

TEST(Pso, InvalidSettingsRejectedByName) {
  const auto message = [](PsoSettings s) {
    try {
      validate(s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  PsoSettings s;
  s.particles = 0;
  EXPECT_NE(message(s).find("particles"), std::string::npos);
  s = PsoSettings{};
  s.inertia = std::nan("");
  EXPECT_NE(message(s).find("inertia"), std::string::npos);
  s = PsoSettings{};
  s.social = -1;
  EXPECT_NE(message(s).find("social"), std::string::npos);
  s = PsoSettings{};
  s.init_low = 5;
  s.init_high = 5;
  EXPECT_NE(message(s).find("initial box"), std::string::npos);
  s = PsoSettings{};
  s.bound_low = 1;
  EXPECT_NE(message(s).find("bound"), std::string::npos);
  s = PsoSettings{};
  s.max_velocity = 0;
  EXPECT_NE(message(s).find("max_velocity"), std::string::npos);
  s = PsoSettings{};
  s.threads = -2;
  EXPECT_NE(message(s).find("threads"), std::string::npos);
  EXPECT_EQ(message(PsoSettings{}), "");
}

TEST(Pso, SwarmOfAnotherProblemIsRejected) {
  const FlipProblem problem = paper_problem();
  const FlipProblem bigger(ModelParams{}, ProblemSettings{},
                           std::make_shared<CubicSplineBasis>(2.5, 6, true));
  const Pso pso(with_threads(1));
  Swarm swarm = pso.initialize(problem);
  EXPECT_THROW(pso.step(bigger, swarm), std::invalid_argument);
}

TEST(Pso, ConvergesOnAQuadraticBowl) {
  // With τ = 0 the cost is the spline energy, a positive definite quadratic with minimum 0 at ζ =
  // 0.
  ProblemSettings settings;
  settings.penalty = 0.0;
  const FlipProblem problem(ModelParams{}, settings,
                            std::make_shared<CubicSplineBasis>(2.5, 5, true));
  const Pso pso(with_threads(2));
  Swarm swarm = pso.initialize(problem);
  const double start = swarm.global_best_cost;
  pso.run(problem, swarm, 300);
  EXPECT_LT(swarm.global_best_cost, 1e-6);
  EXPECT_LT(swarm.global_best.norm(), 1e-3);
  EXPECT_GT(start, 1.0);
}

// Settings outside the stability region make the swarm diverge: ω = 1.1 grows the velocities by
// 10 % an iteration, past 1e308 (∞, then ∞ − ∞ = NaN) after about 7500 iterations without the
// hard limit; c1 = c2 = 10 much sooner. Whatever the settings, the swarm stays finite (so that its
// session can be saved, loaded and continued) and within ±kCoefficientLimit.
TEST(Pso, DivergingSettingsKeepTheSwarmFinite) {
  const FlipProblem problem = paper_problem();
  PsoSettings fast_inertia = with_threads(2);
  fast_inertia.inertia = 1.1;
  PsoSettings strong_pulls = with_threads(2);
  strong_pulls.cognitive = 10.0;
  strong_pulls.social = 10.0;
  for (const auto& [settings, iterations] : {std::pair{fast_inertia, 8000}, {strong_pulls, 3000}}) {
    EXPECT_FALSE(in_stability_region(settings));
    const Pso pso(settings);
    Swarm swarm = pso.initialize(problem);
    pso.run(problem, swarm, iterations);
    for (const Eigen::MatrixXd* m : {&swarm.positions, &swarm.velocities, &swarm.best_positions}) {
      EXPECT_TRUE(m->allFinite());
      EXPECT_LE(m->cwiseAbs().maxCoeff(), kCoefficientLimit);
    }
    EXPECT_TRUE(swarm.costs.allFinite());
    EXPECT_TRUE(swarm.global_best.allFinite());
    // The swarm did diverge, to near the limit (the test checks the hold, not a tame run).
    EXPECT_GT(swarm.positions.cwiseAbs().maxCoeff(), 1e-3 * kCoefficientLimit);
    // And the held swarm continues like any other: a copy continued on one thread agrees.
    Swarm copy = swarm;
    pso.run(problem, swarm, 5);
    PsoSettings one_thread = settings;
    one_thread.threads = 1;
    Pso(one_thread).run(problem, copy, 5);
    EXPECT_TRUE(copy == swarm);
  }
}

TEST(Pso, TableOneLiesInsideTheStabilityRegion) {
  EXPECT_TRUE(in_stability_region(PsoSettings{}));  // ω = 0.729, c1 + c2 = 2.988 < 3.35
  PsoSettings s;
  s.inertia = 0.999;
  s.cognitive = s.social = 0.01;
  EXPECT_TRUE(in_stability_region(s));
  s.inertia = 1.0;
  EXPECT_FALSE(in_stability_region(s));
  s = PsoSettings{};
  s.cognitive = s.social = 1.7;  // 3.4 > 24(1 − ω²)/(7 − 5ω) = 3.35
  EXPECT_FALSE(in_stability_region(s));
}

// A stop raised before a step or an initialisation ends it with nothing changed.
TEST(Pso, RaisedStopChangesNothing) {
  const FlipProblem problem = paper_problem();
  const Pso pso(with_threads(2));
  const std::atomic<bool> stop{true};
  EXPECT_TRUE(pso.initialize(problem, {}, &stop).empty());
  Swarm swarm = pso.initialize(problem);
  pso.run(problem, swarm, 3);
  const Swarm before = swarm;
  EXPECT_FALSE(pso.step(problem, swarm, &stop));
  EXPECT_TRUE(swarm == before);
  const std::atomic<bool> go{false};
  EXPECT_TRUE(pso.step(problem, swarm, &go));
  EXPECT_EQ(swarm.iteration, 4);
}

// A stop raised by another thread while the swarm is being evaluated: the step either discards the
// whole iteration (false, the swarm as it was) or has finished it (true, as without a stop). Then
// the run goes on exactly as an uninterrupted one. Where the stop lands is left to the scheduler
// (so how many steps were discarded is only reported); both outcomes are checked.
TEST(Pso, StopDuringAStepDiscardsTheWholeIteration) {
  const FlipProblem problem = paper_problem();
  PsoSettings settings = with_threads(2);
  settings.particles = 4000;  // a step of some milliseconds, so that the stop often lands inside
  const Pso pso(settings);
  Swarm start = pso.initialize(problem);
  Swarm uninterrupted = start;
  pso.run(problem, uninterrupted, 2);
  int discarded = 0;
  for (int delay_us = 0; delay_us <= 8000; delay_us += 400) {
    Swarm swarm = start;
    std::atomic<bool> stop{false};
    std::thread raiser([&] {
      std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
      stop.store(true);
    });
    const bool stepped = pso.step(problem, swarm, &stop);
    raiser.join();
    if (!stepped) {
      ++discarded;
      EXPECT_TRUE(swarm == start) << "a discarded step changed the swarm";
    }
    while (swarm.iteration < 2) ASSERT_TRUE(pso.step(problem, swarm));
    EXPECT_TRUE(swarm == uninterrupted) << "delay " << delay_us << " us";
  }
  RecordProperty("discarded_steps", discarded);
}

TEST(CounterUniform, InUnitIntervalAndSensitiveToEveryCounter) {
  const double base = counter_uniform(1, 2, 3, 4, 5);
  EXPECT_GE(base, 0.0);
  EXPECT_LT(base, 1.0);
  EXPECT_NE(base, counter_uniform(2, 2, 3, 4, 5));
  EXPECT_NE(base, counter_uniform(1, 3, 3, 4, 5));
  EXPECT_NE(base, counter_uniform(1, 2, 4, 4, 5));
  EXPECT_NE(base, counter_uniform(1, 2, 3, 5, 5));
  EXPECT_NE(base, counter_uniform(1, 2, 3, 4, 6));
  double mean = 0.0;
  for (int i = 0; i < 100000; ++i) mean += counter_uniform(9, 0, 0, 0, i);
  EXPECT_NEAR(mean / 100000, 0.5, 0.005);
}

}  // namespace
}  // namespace felis
