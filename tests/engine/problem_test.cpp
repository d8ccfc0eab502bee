// The cost of paper eq. (9): the paper's printed optimum replayed (MODEL.md inconsistency 2), the
// fast path against the general one, and infeasible candidates.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>

#include "felis/problem.hpp"
#include "felis/pso.hpp"

namespace felis {
namespace {

std::shared_ptr<const ControlBasis> paper_spline() {
  return std::make_shared<CubicSplineBasis>(2.5, 5, true);
}

TEST(PaperReplay, ReproducesModelFigures) {
  const FlipProblem problem(ModelParams{}, ProblemSettings{}, paper_spline());
  const Evaluation e = problem.evaluate(paper_printed_optimum());
  ASSERT_TRUE(e.feasible());
  EXPECT_NEAR(e.energy, 34.672, 5e-4);
  EXPECT_NEAR(e.cost, 1847.30, 5e-2);
  State expected;
  expected << 2.441, -7.497, -5.544, -0.033, 3.038, 0.069, 1.002, -2.211, -1.159;
  for (int i = 0; i < kStateDim; ++i) {
    EXPECT_NEAR(e.final_state[i], expected[i], 5e-4) << kStateNames[i];
  }
  EXPECT_EQ(e.terminal_error, e.final_state - paper_target_state());
}

TEST(PaperReplay, PrintedTargetGivesADifferentCost) {
  ProblemSettings printed;
  printed.target = paper_printed_target_state();
  const FlipProblem intended(ModelParams{}, ProblemSettings{}, paper_spline());
  const FlipProblem as_printed(ModelParams{}, printed, paper_spline());
  const double j_intended = intended.fitness(paper_printed_optimum());
  const double j_printed = as_printed.fitness(paper_printed_optimum());
  // Moving π from χ2 to χ1 adds 194.85·(Δ²) for both components: far worse for the replay.
  EXPECT_GT(j_printed, j_intended + 1000.0);
}

TEST(Fitness, FastPathEqualsFullEvaluationBitForBit) {
  const FlipProblem problem(ModelParams{}, ProblemSettings{}, paper_spline());
  Eigen::VectorXd z = paper_printed_optimum();
  for (int trial = 0; trial < 5; ++trial) {
    z = z * 0.9 + Eigen::VectorXd::Constant(12, 0.1 * trial);
    EXPECT_EQ(problem.fitness(z), problem.evaluate(z).cost);
  }
}

TEST(Fitness, EnergyTermIsTheClosedFormAndPenaltyScales) {
  ProblemSettings no_penalty;
  no_penalty.penalty = 0.0;
  const FlipProblem problem(ModelParams{}, no_penalty, paper_spline());
  EXPECT_DOUBLE_EQ(problem.fitness(paper_printed_optimum()),
                   paper_spline()->energy(paper_printed_optimum()));
}

TEST(Fitness, InfeasibleCandidateIsLargeFiniteAndGraded) {
  const FlipProblem problem(ModelParams{}, ProblemSettings{}, paper_spline());
  const Eigen::VectorXd wild = Eigen::VectorXd::Constant(12, 80.0);
  const Evaluation e = problem.evaluate(wild);
  ASSERT_FALSE(e.feasible());
  EXPECT_TRUE(std::isfinite(e.cost));
  EXPECT_GE(e.cost, kInfeasibleCost);
  EXPECT_EQ(problem.fitness(wild), e.cost);
  // Non-finite coefficients: still a finite cost, never NaN.
  Eigen::VectorXd nan = paper_printed_optimum();
  nan[3] = std::nan("");
  EXPECT_TRUE(std::isfinite(problem.fitness(nan)));
  EXPECT_GE(problem.fitness(nan), kInfeasibleCost);
}

// The worst case the session allows (targets 16 turns away, τ = 1e6) makes a feasible J of
// order 1e10 and more: it must still rank below every infeasible candidate (issue 16).
ProblemSettings far_target() {
  ProblemSettings settings;
  settings.penalty = 1e6;
  for (int i = 0; i < 6; ++i) settings.target[i] = i == kBend ? 0.5 : 32.0 * kPi;
  return settings;
}

TEST(Fitness, FeasibleRanksBelowEveryInfeasibleCandidate) {
  const FlipProblem problem(ModelParams{}, far_target(), paper_spline());
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(12);  // no torque: x stays at x0, feasible
  const Evaluation e = problem.evaluate(still);
  ASSERT_TRUE(e.feasible());
  ASSERT_GT(e.energy + 1e6 * e.terminal_error.squaredNorm(), 1e10);  // the unranked J
  EXPECT_LT(e.cost, kInfeasibleCost);
  EXPECT_EQ(problem.fitness(still), e.cost);
  const Evaluation wild = problem.evaluate(Eigen::VectorXd::Constant(12, 80.0));
  ASSERT_FALSE(wild.feasible());
  EXPECT_LT(e.cost, wild.cost);
}

TEST(Fitness, RankedCostIsIncreasingAndBelowTheInfeasibleFloor) {
  EXPECT_EQ(ranked_feasible_cost(64.81), 64.81);
  EXPECT_EQ(ranked_feasible_cost(kLargeFeasibleCost), kLargeFeasibleCost);
  double previous = kLargeFeasibleCost;
  for (double j : {1.0000001e9, 1e10, 1e16, 1e100, 1e300, std::numeric_limits<double>::max()}) {
    const double ranked = ranked_feasible_cost(j);
    EXPECT_GE(ranked, previous) << j;
    EXPECT_LT(ranked, kInfeasibleCost) << j;
    previous = ranked;
  }
  EXPECT_GT(ranked_feasible_cost(1e16), ranked_feasible_cost(1e15));
  EXPECT_LT(ranked_feasible_cost(std::numeric_limits<double>::infinity()), kInfeasibleCost);
  EXPECT_LT(ranked_feasible_cost(std::nan("")), kInfeasibleCost);
  // The slope is the derivative of the map (the polish's gradient).
  const double j = 3e9;
  const double h = 1e3;
  EXPECT_NEAR(ranked_feasible_slope(j),
              (ranked_feasible_cost(j + h) - ranked_feasible_cost(j - h)) / (2 * h), 1e-6);
  EXPECT_EQ(ranked_feasible_slope(100.0), 1.0);
}

TEST(Pso, KeepsAFeasibleBestWhenFeasibleCostsExceedTheInfeasibleConstant) {
  const FlipProblem problem(ModelParams{}, far_target(), paper_spline());
  PsoSettings settings;
  settings.particles = 20;
  settings.threads = 1;
  const Pso pso(settings);
  Swarm swarm = pso.initialize(problem, Eigen::VectorXd::Zero(12));
  pso.run(problem, swarm, 30);
  EXPECT_LT(swarm.global_best_cost, kInfeasibleCost);
  EXPECT_TRUE(problem.evaluate(swarm.global_best).feasible());
}

TEST(Fitness, Dopri5IntegratorGivesNearlyTheSameCost) {
  ProblemSettings settings;
  settings.integrator = Integrator::kDopri5;
  const FlipProblem dopri(ModelParams{}, settings, paper_spline());
  const FlipProblem rk4(ModelParams{}, ProblemSettings{}, paper_spline());
  const double a = dopri.fitness(paper_printed_optimum());
  const double b = rk4.fitness(paper_printed_optimum());
  EXPECT_NE(a, b);
  EXPECT_NEAR(a, b, 1e-2 * b);  // RK4 at h = 0.05 is accurate to well under a percent here
}

TEST(Problem, RejectsBadSettingsByName) {
  ProblemSettings s;
  s.initial[kBend] = 4.0;
  EXPECT_THROW(FlipProblem(ModelParams{}, s, paper_spline()), std::invalid_argument);
  s = ProblemSettings{};
  s.penalty = -1;
  EXPECT_THROW(FlipProblem(ModelParams{}, s, paper_spline()), std::invalid_argument);
  s = ProblemSettings{};
  s.dt = 0.07;
  EXPECT_THROW(FlipProblem(ModelParams{}, s, paper_spline()), std::invalid_argument);
  s = ProblemSettings{};
  EXPECT_THROW(FlipProblem(ModelParams{}, s, std::make_shared<CubicSplineBasis>(3.0, 5, true)),
               std::invalid_argument);
}

}  // namespace
}  // namespace felis

namespace felis {
namespace {

TEST(FitnessBatch, EveryLaneWidthGivesTheScalarBits) {
  const FlipProblem problem(ModelParams{}, ProblemSettings{},
                            std::make_shared<CubicSplineBasis>(2.5, 5, true));
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> value(-12, 12);
  const int count = 11;  // not a multiple of 2 or 4: exercises the padded lanes
  Eigen::MatrixXd decisions(problem.dimension(), count);
  for (int c = 0; c < count; ++c)
    for (int j = 0; j < problem.dimension(); ++j) decisions(j, c) = value(rng);
  decisions.col(3) = paper_printed_optimum();
  decisions.col(5).setConstant(80.0);  // leaves the domain early
  decisions(2, 7) = std::nan("");
  FlipProblem::Workspace work = problem.make_workspace();
  std::vector<int> widths = {2};
  if (FlipProblem::widest_lane_width() == 4) widths.push_back(4);
  int infeasible = 0;
  for (const int width : widths) {
    Eigen::VectorXd costs(count);
    problem.fitness_batch(decisions.data(), count, costs.data(), work, width);
    for (int c = 0; c < count; ++c) {
      const double scalar = problem.fitness(Eigen::VectorXd(decisions.col(c)));
      EXPECT_EQ(costs[c], scalar) << "width " << width << " candidate " << c;
      if (width == 2 && scalar >= kInfeasibleCost) ++infeasible;
    }
  }
  EXPECT_GE(infeasible, 2);  // the batch covered the infeasible path, too
  EXPECT_THROW(problem.fitness_batch(decisions.data(), count, nullptr, work, 3),
               std::invalid_argument);
}

}  // namespace
}  // namespace felis

namespace felis {
namespace {

TEST(Limits, SizesThatWouldExhaustMemoryAreRefusedWithTheLimit) {
  try {
    CubicSplineBasis(2.5, 1'000'000, true);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1000"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FourierBasis(2.5, 100'000), std::invalid_argument);
  EXPECT_THROW(rk4_step_count(1e3, 1e-6), std::invalid_argument);
  ProblemSettings fine;
  fine.dt = 2.5 / 50'000;  // 100 001 stage times × 299 coefficients: over the table limit
  EXPECT_THROW(FlipProblem(ModelParams{}, fine, std::make_shared<CubicSplineBasis>(2.5, 300, true)),
               std::invalid_argument);
  PsoSettings huge;
  huge.particles = 100'000;  // × 903 dimensions: over the swarm limit
  const FlipProblem big(ModelParams{}, ProblemSettings{},
                        std::make_shared<CubicSplineBasis>(2.5, 300, false));
  EXPECT_THROW((void)Pso(huge).initialize(big), std::invalid_argument);
}

}  // namespace
}  // namespace felis
