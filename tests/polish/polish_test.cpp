// The polish (L-BFGS on J, SLSQP with x(T) = x_f) and the method driver: descent, stationarity,
// the constraint mode's violation, resume = uninterrupted, thread count, settings validation, and
// the paper preset's optimum J ≈ 34.477 from pso+polish.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>

#include "felis/polish/gradient.hpp"
#include "felis/polish/method.hpp"

namespace felis {
namespace {

FlipProblem paper_problem() {
  return FlipProblem(ModelParams{}, ProblemSettings{},
                     std::make_shared<CubicSplineBasis>(2.5, 5, true));
}

// A feasible point of the paper problem, J in the hundreds: a short PSO run's best.
Eigen::VectorXd rough_point(const FlipProblem& problem, std::uint64_t seed = 1) {
  PsoSettings s;
  s.seed = seed;
  s.threads = 1;
  const Pso pso(s);
  Swarm swarm = pso.initialize(problem);
  pso.run(problem, swarm, 30);
  return swarm.global_best;
}

TEST(Polish, LbfgsDescendsToAStationaryPoint) {
  const FlipProblem problem = paper_problem();
  const Polish polish(PolishSettings{});
  PolishState state = polish.initialize(problem, rough_point(problem));
  const double start = state.cost;
  ASSERT_TRUE(state.feasible);
  polish.run_to_convergence(problem, state);
  EXPECT_TRUE(state.converged) << state.status;
  EXPECT_LT(state.cost, 0.5 * start);
  for (std::size_t k = 1; k < state.history.size(); ++k) {
    EXPECT_LE(state.history[k], state.history[k - 1]);  // never worse than where a round began
  }
  EXPECT_EQ(state.cost, problem.fitness(state.point));
  const CostDerivatives d = cost_derivatives(problem, state.point);
  ASSERT_TRUE(d.value.feasible());
  // Stationary: the gradient is tiny against its size at the start.
  const double start_gradient = cost_derivatives(problem, rough_point(problem)).gradient.norm();
  EXPECT_LT(d.gradient.norm(), 1e-5 * start_gradient);
}

TEST(Polish, RunEqualsStepsAndResumesFromACopy) {
  const FlipProblem problem = paper_problem();
  PolishSettings settings;
  settings.max_evaluations = 40;  // short rounds, so that several happen
  const Polish polish(settings);
  PolishState whole = polish.initialize(problem, rough_point(problem));
  polish.run(problem, whole, 4);
  PolishState stepped = polish.initialize(problem, rough_point(problem));
  polish.step(problem, stepped);
  polish.step(problem, stepped);
  PolishState resumed = stepped;  // plain data: a copy is a save
  polish.run(problem, resumed, 2);
  EXPECT_TRUE(resumed == whole);
  EXPECT_EQ(whole.rounds, 4);
  EXPECT_EQ(whole.history.size(), 5u);
  EXPECT_GT(whole.evaluations, 4);
  EXPECT_EQ(whole.status, "max_evaluations reached");
}

TEST(Polish, ConstrainedModeMeetsTheTargetAndPaysForIt) {
  const FlipProblem problem = paper_problem();
  const Polish soft(PolishSettings{});
  PolishState penalised = soft.initialize(problem, rough_point(problem));
  soft.run_to_convergence(problem, penalised);

  PolishSettings hard_settings;
  hard_settings.algorithm = PolishAlgorithm::kConstrained;
  const Polish hard(hard_settings);
  PolishState constrained = hard.initialize(problem, penalised.point);
  EXPECT_GT(constrained.constraint_violation, 1e-3);  // the soft optimum misses x_f
  hard.run_to_convergence(problem, constrained);
  ASSERT_TRUE(constrained.feasible) << constrained.status;
  EXPECT_LT(constrained.constraint_violation, 1e-8) << constrained.status;
  EXPECT_EQ(constrained.objective, constrained.energy);
  // x(T) = x_f exactly is a candidate of the soft problem too, with J = its energy: so the
  // constrained energy cannot be below the soft optimum's J, nor the soft energy above it.
  EXPECT_GE(constrained.energy, penalised.cost - 1e-6);
  EXPECT_GT(constrained.energy, penalised.energy);
  const Evaluation e = problem.evaluate(constrained.point);
  EXPECT_NEAR(e.terminal_error.cwiseAbs().maxCoeff(), constrained.constraint_violation, 1e-15);
}

TEST(Polish, InfeasibleStartIsReportedNotPolished) {
  const FlipProblem problem = paper_problem();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(problem.dimension());
  c.head(4).setConstant(60.0);  // straightens the robot: ψ reaches π
  const Polish polish(PolishSettings{});
  PolishState state = polish.initialize(problem, c);
  EXPECT_FALSE(state.feasible);
  EXPECT_EQ(state.status, "start point is outside the domain");
  EXPECT_GE(state.cost, kInfeasibleCost);
  polish.step(problem, state);  // no gradient there: nothing to do, and no crash
  EXPECT_EQ(state.point, c);
  EXPECT_FALSE(state.feasible);
}

TEST(Polish, SettingsAreValidatedByName) {
  const auto message = [](PolishSettings s) {
    try {
      Polish{s};
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  PolishSettings s;
  s.max_evaluations = 0;
  EXPECT_NE(message(s).find("max_evaluations"), std::string::npos);
  s = {};
  s.max_rounds = 0;
  EXPECT_NE(message(s).find("max_rounds"), std::string::npos);
  s = {};
  s.ftol_rel = -1.0;
  EXPECT_NE(message(s).find("ftol_rel"), std::string::npos);
  s = {};
  s.memory = 0;
  EXPECT_NE(message(s).find("memory"), std::string::npos);
  s = {};
  s.constraint_tol = 0.0;
  EXPECT_NE(message(s).find("constraint_tol"), std::string::npos);
  EXPECT_EQ(parse_polish_algorithm("lbfgs"), PolishAlgorithm::kLbfgs);
  EXPECT_EQ(parse_polish_algorithm("slsqp"), PolishAlgorithm::kConstrained);
  EXPECT_THROW(parse_polish_algorithm("bfgs"), std::invalid_argument);
  EXPECT_EQ(parse_polish_algorithm(to_string(PolishAlgorithm::kConstrained)),
            PolishAlgorithm::kConstrained);
}

TEST(Polish, RejectsMisfitStatesAndNonRk4Problems) {
  const FlipProblem problem = paper_problem();
  const Polish polish(PolishSettings{});
  EXPECT_THROW((void)polish.initialize(problem, Eigen::VectorXd::Zero(5)), std::invalid_argument);
  PolishState empty;
  EXPECT_THROW(polish.step(problem, empty), std::invalid_argument);
  ProblemSettings adaptive;
  adaptive.integrator = Integrator::kDopri5;
  const FlipProblem reference(ModelParams{}, adaptive,
                              std::make_shared<CubicSplineBasis>(2.5, 5, true));
  EXPECT_THROW((void)polish.initialize(reference, Eigen::VectorXd::Zero(12)),
               std::invalid_argument);
}

MethodSettings hybrid(std::uint64_t seed, int threads) {
  MethodSettings s;
  s.method = Method::kPsoPolish;
  s.pso.seed = seed;
  s.pso.threads = threads;
  return s;
}

TEST(Method, NamesRoundTripAndBadOnesAreRejected) {
  for (const char* name : kMethodNames) EXPECT_STREQ(to_string(parse_method(name)), name);
  EXPECT_THROW(parse_method("pso+lbfgs"), std::invalid_argument);
  MethodSettings s;
  s.candidates = 0;
  const FlipProblem problem = paper_problem();
  MethodState state;
  EXPECT_THROW(begin_run(problem, s, state, 10, std::nullopt), std::invalid_argument);
  s = MethodSettings{};
  s.method = Method::kPolish;
  EXPECT_THROW(begin_run(problem, s, state, 0, std::nullopt), std::invalid_argument);  // no start
}

// The paper preset (Table I, intended target): the optimum an independent multistart found,
// J = 34.477, from every seed, where PSO alone ends anywhere between 60 and 260. Here after 100
// PSO iterations with the stagnation hand-over off (it has its own tests below).
TEST(Method, PsoPlusPolishReachesThePaperOptimumOnEverySeed) {
  const FlipProblem problem = paper_problem();
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    MethodState state;
    MethodSettings settings = hybrid(seed, 2);
    settings.handover_window = 0;
    run_method(problem, settings, state, 100, std::nullopt);
    const MethodBest best = best_of(state);
    EXPECT_LE(best.cost, 34.50) << "seed " << seed;
    EXPECT_GE(best.cost, 34.47) << "seed " << seed;  // nothing below the known optimum
    EXPECT_LE(best.cost, state.swarm.global_best_cost);
    EXPECT_EQ(best.cost, problem.fitness(best.decision));
    EXPECT_EQ(state.swarm.iteration, 100);
    EXPECT_EQ(state.polished_at, 100);
    EXPECT_GE(state.polishes.size(), 1u);
  }
}

// The rule itself on a made-up history: the improvement over the window against rel·|J|.
TEST(Method, StagnationRuleComparesTheWindowsImprovementWithRel) {
  Swarm swarm;
  swarm.history = {100.0, 90.0, 89.0, 88.5, 88.4};
  swarm.iteration = 4;
  EXPECT_FALSE(swarm_stagnated(swarm, 2, 0.001));    // 89 → 88.4: 0.6 > 0.0884
  EXPECT_TRUE(swarm_stagnated(swarm, 2, 0.01));      // 0.6 <= 0.884
  EXPECT_FALSE(swarm_stagnated(swarm, 4, 0.01));     // 100 → 88.4 over four iterations
  EXPECT_FALSE(swarm_stagnated(swarm, 5, 1.0));      // fewer iterations than the window
  EXPECT_FALSE(swarm_stagnated(swarm, 0, 1.0));      // window 0: off
  EXPECT_FALSE(swarm_stagnated(swarm, 2, 0.01, 5));  // before the minimum
  EXPECT_TRUE(swarm_stagnated(swarm, 2, 0.01, 4));
  swarm.history.push_back(88.4);
  swarm.iteration = 5;
  EXPECT_TRUE(swarm_stagnated(swarm, 1, 0.0));  // no improvement at all stagnates at rel 0
}

// The first iteration at which the rule holds, from the swarm's history alone (-1: none).
int first_stagnation(const std::vector<double>& history, const MethodSettings& s) {
  for (std::size_t k = 1; k < history.size(); ++k) {
    const int it = static_cast<int>(k);
    if (it < s.handover_window || it < s.handover_min) continue;
    const double now = history[k];
    if (history[k - static_cast<std::size_t>(s.handover_window)] - now <=
        s.handover_rel * std::abs(now)) {
      return it;
    }
  }
  return -1;
}

// With the default settings the hand-over fires on the paper preset's 500 iterations: the PSO
// phase ends at the first iteration the rule holds (recomputed here from the stored history), the
// state says so, the optimum is reached, one thread and two give the same bits, and a second run
// of the same seed too.
TEST(Method, TheStagnationHandOverFiresOnThePaperPresetAndIsDeterministic) {
  const FlipProblem problem = paper_problem();
  for (std::uint64_t seed : {1u, 7u}) {
    MethodState one, two, again;
    run_method(problem, hybrid(seed, 1), one, 500, std::nullopt);
    run_method(problem, hybrid(seed, 2), two, 500, std::nullopt);
    run_method(problem, hybrid(seed, 2), again, 500, std::nullopt);
    EXPECT_TRUE(one == two) << "seed " << seed;
    EXPECT_TRUE(two == again) << "seed " << seed;
    const MethodSettings s = hybrid(seed, 1);
    EXPECT_GE(one.swarm.iteration, s.handover_min) << "seed " << seed;
    EXPECT_LT(one.swarm.iteration, 500) << "seed " << seed;
    EXPECT_EQ(one.swarm.iteration, first_stagnation(one.swarm.history, s)) << "seed " << seed;
    EXPECT_EQ(one.pso_target, one.swarm.iteration);
    EXPECT_EQ(one.polished_at, one.swarm.iteration);
    EXPECT_EQ(one.swarm.history.size(), static_cast<std::size_t>(one.swarm.iteration) + 1);
    EXPECT_LE(best_of(one).cost, 34.478) << "seed " << seed;
    EXPECT_GE(best_of(one).cost, 34.47) << "seed " << seed;
  }
}

// The paper's "pso" keeps Table I's iterations, however the swarm stagnates; pso+polish with the
// hand-over off (window 0) runs them all too, as before the rule.
TEST(Method, PsoAndAWindowOfZeroRunEveryIteration) {
  const FlipProblem problem = paper_problem();
  MethodSettings hand_over = hybrid(1, 2);
  MethodState fired;
  run_method(problem, hand_over, fired, 150, std::nullopt);
  ASSERT_LT(fired.swarm.iteration, 150);  // the seed and length where the rule fires

  MethodSettings pso = hand_over;
  pso.method = Method::kPso;
  MethodState alone;
  run_method(problem, pso, alone, 150, std::nullopt);
  EXPECT_EQ(alone.swarm.iteration, 150);
  EXPECT_TRUE(alone.polishes.empty());
  // The same swarm up to the hand-over: the rule only ends the phase, it changes no iteration.
  for (int k = 0; k <= fired.swarm.iteration; ++k) {
    EXPECT_EQ(alone.swarm.history[static_cast<std::size_t>(k)],
              fired.swarm.history[static_cast<std::size_t>(k)]);
  }

  MethodSettings off = hand_over;
  off.handover_window = 0;
  MethodState all;
  run_method(problem, off, all, 150, std::nullopt);
  EXPECT_EQ(all.swarm.iteration, 150);
  EXPECT_EQ(all.polished_at, 150);
  EXPECT_EQ(all.swarm, alone.swarm);
}

// A run stopped before, at and after the hand-over (a save is a copy of the plain data) and
// continued, or finished with zero iterations, gives the uninterrupted run's bits.
TEST(Method, ARunStoppedAroundTheHandOverResumesExactly) {
  const FlipProblem problem = paper_problem();
  const MethodSettings settings = hybrid(2, 2);
  MethodState whole;
  run_method(problem, settings, whole, 500, std::nullopt);
  const int at = whole.polished_at;
  ASSERT_LT(at, 500);
  for (int stop_after : {10, at - 1, at, at + 1, at + 2}) {
    MethodState part;
    begin_run(problem, settings, part, 500, std::nullopt);
    for (int k = 0; k < stop_after && advance(problem, settings, part); ++k) {
    }
    MethodState resumed = part;
    while (advance(problem, settings, resumed)) {
    }
    EXPECT_TRUE(resumed == whole) << "stopped after " << stop_after << " units";
    run_method(problem, settings, part, 0, std::nullopt);
    EXPECT_TRUE(part == whole) << "finished with zero iterations after " << stop_after;
  }
}

TEST(Method, ThreadCountNeverChangesTheResult) {
  const FlipProblem problem = paper_problem();
  MethodSettings one = hybrid(4, 1), two = hybrid(4, 2);
  one.candidates = two.candidates = 3;
  MethodState a, b;
  run_method(problem, one, a, 40, std::nullopt);
  run_method(problem, two, b, 40, std::nullopt);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.polishes.size(), 3u);
}

TEST(Method, ASavedRunContinuesExactly) {
  const FlipProblem problem = paper_problem();
  const MethodSettings settings = hybrid(6, 2);
  MethodState whole;
  run_method(problem, settings, whole, 30, std::nullopt);
  for (int stop_after : {10, 30, 31, 32}) {  // in the PSO phase, at its end, while polishing
    MethodState part;
    begin_run(problem, settings, part, 30, std::nullopt);
    for (int k = 0; k < stop_after && advance(problem, settings, part); ++k) {
    }
    MethodState resumed = part;  // plain data: a copy is a save
    while (advance(problem, settings, resumed)) {
    }
    EXPECT_TRUE(resumed == whole) << "stopped after " << stop_after << " units";
  }
}

// What `felis optimize --iterations 0` does with an interrupted session: begin_run keeps the plan.
TEST(Method, AnInterruptedRunFinishesExactlyWithZeroIterations) {
  const FlipProblem problem = paper_problem();
  const MethodSettings settings = hybrid(8, 2);
  MethodState whole;
  run_method(problem, settings, whole, 30, std::nullopt);
  for (int stop_after : {12, 31, 32}) {
    MethodState part;
    begin_run(problem, settings, part, 30, std::nullopt);
    for (int k = 0; k < stop_after && advance(problem, settings, part); ++k) {
    }
    run_method(problem, settings, part, 0, std::nullopt);
    EXPECT_TRUE(part == whole) << "stopped after " << stop_after << " units";
  }
  // On a finished run zero iterations polish its converged points again: J stays where it is.
  MethodState again = whole;
  run_method(problem, settings, again, 0, std::nullopt);
  EXPECT_LE(best_of(again).cost, best_of(whole).cost);
  EXPECT_NEAR(best_of(again).cost, best_of(whole).cost, 1e-9 * best_of(whole).cost);
  EXPECT_EQ(again.swarm, whole.swarm);
}

// A stop (Ctrl-C in the CLI) raised before a unit of work ends discards it whole: every unit of a
// pso+polish run (PSO iterations, the choice of starts, polish rounds), the initial swarm, and a
// polish round whose NLopt run is told to end. Continuing then equals the uninterrupted run.
TEST(Method, ARaisedStopDiscardsTheUnitAndTheRunStillFinishesExactly) {
  const FlipProblem problem = paper_problem();
  const MethodSettings settings = hybrid(8, 2);
  MethodState whole;
  run_method(problem, settings, whole, 30, std::nullopt);
  const std::atomic<bool> stop{true};
  MethodState fresh;
  EXPECT_FALSE(begin_run(problem, settings, fresh, 30, std::nullopt, &stop));
  EXPECT_TRUE(fresh == MethodState{});
  MethodState part;
  ASSERT_TRUE(begin_run(problem, settings, part, 30, std::nullopt));
  const MethodDriver driver(settings);
  int units = 0;
  do {
    const MethodState before = part;
    EXPECT_FALSE(driver.advance(problem, part, &stop));
    EXPECT_TRUE(part == before) << "unit " << units << " was not discarded";
    ++units;
  } while (driver.advance(problem, part));
  EXPECT_GT(units, 32);  // 30 iterations, the starts and at least one round of polish
  EXPECT_TRUE(part == whole);

  const Polish polish(settings.polish);
  PolishState state = polish.initialize(problem, rough_point(problem));
  const PolishState before = state;
  EXPECT_FALSE(polish.step(problem, state, &stop));
  EXPECT_TRUE(state == before);
}

// pso+polish on a problem the polish cannot take (dopri5) is refused before the PSO phase, not
// after it (when its work would be lost).
TEST(Method, PsoPolishOnDopri5IsRefusedBeforeThePso) {
  ProblemSettings adaptive;
  adaptive.integrator = Integrator::kDopri5;
  const FlipProblem problem(ModelParams{}, adaptive,
                            std::make_shared<CubicSplineBasis>(2.5, 5, true));
  MethodState state;
  EXPECT_THROW(begin_run(problem, hybrid(1, 1), state, 5, std::nullopt), std::invalid_argument);
  EXPECT_TRUE(state.swarm.empty());
}

TEST(Method, PolishContinuesFromItsStoredPointAndPsoIgnoresPolish) {
  const FlipProblem problem = paper_problem();
  MethodSettings settings;
  settings.method = Method::kPolish;
  settings.polish.max_rounds = 1;
  settings.polish.max_evaluations = 30;
  MethodState state;
  run_method(problem, settings, state, 0, rough_point(problem));
  ASSERT_EQ(state.polishes.size(), 1u);
  EXPECT_TRUE(state.swarm.empty());
  const double first = state.polishes[0].cost;
  EXPECT_EQ(state.polishes[0].rounds, 1);
  run_method(problem, settings, state, 0, std::nullopt);  // again: continues
  EXPECT_EQ(state.polishes[0].rounds, 2);
  EXPECT_LT(state.polishes[0].cost, first);

  MethodSettings pso_only;
  pso_only.method = Method::kPso;
  pso_only.pso.threads = 2;
  MethodState swarm_state;
  run_method(problem, pso_only, swarm_state, 20, std::nullopt);
  EXPECT_EQ(swarm_state.swarm.iteration, 20);
  EXPECT_TRUE(swarm_state.polishes.empty());
  const Pso pso(pso_only.pso);
  Swarm direct = pso.initialize(problem);
  pso.run(problem, direct, 20);
  EXPECT_TRUE(direct == swarm_state.swarm);  // "pso" is the plain PSO
}

TEST(Method, PolishStartsAreDistinctPersonalBestsByCost) {
  const FlipProblem problem = paper_problem();
  PsoSettings s;
  s.threads = 1;
  const Pso pso(s);
  Swarm swarm = pso.initialize(problem);
  pso.run(problem, swarm, 20);
  const std::vector<Eigen::VectorXd> starts = polish_starts(swarm, 5, 1.0);
  ASSERT_EQ(starts.size(), 5u);
  EXPECT_EQ(starts[0], swarm.global_best);
  for (std::size_t i = 0; i < starts.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE((starts[i] - starts[j]).norm(), 1.0);
  }
  EXPECT_EQ(polish_starts(swarm, 1, 1.0).size(), 1u);
  // With a huge distance only the global best remains.
  EXPECT_EQ(polish_starts(swarm, 5, 1e9).size(), 1u);
}

}  // namespace
}  // namespace felis
