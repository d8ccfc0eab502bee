// RK4's order of convergence, agreement with Dormand–Prince, and the step-count rule.
#include <gtest/gtest.h>

#include <cmath>

#include "felis/integrate.hpp"
#include "felis/problem.hpp"

namespace felis {
namespace {

const ModelParams kPaper{};

Input smooth_input(double t) {
  return Input(2 * std::sin(2.1 * t), -1.5 * std::cos(1.3 * t) + 1, std::sin(3.7 * t + 0.4));
}

TEST(Rk4, FourthOrderAsTheStepHalves) {
  const State x0 = paper_initial_state();
  const Trajectory reference =
      integrate_dopri5(kPaper, x0, 2.5, Dopri5Settings{1e-13, 1e-14}, smooth_input);
  ASSERT_TRUE(reference.completed());
  double previous = 0.0;
  for (const double dt : {0.05, 0.025, 0.0125, 0.00625}) {
    const Trajectory traj = integrate_rk4(kPaper, x0, 2.5, dt, smooth_input);
    ASSERT_TRUE(traj.completed());
    const double error = (traj.final_state() - reference.final_state()).norm();
    if (previous > 0.0) {
      const double order = std::log2(previous / error);
      EXPECT_NEAR(order, 4.0, 0.25) << "dt " << dt;
    }
    previous = error;
  }
}

TEST(Rk4, SmallStepAgreesWithDormandPrince) {
  const State x0 = paper_initial_state();
  const Trajectory rk4 = integrate_rk4(kPaper, x0, 2.5, 0.001, smooth_input);
  const Trajectory dopri = integrate_dopri5(kPaper, x0, 2.5, Dopri5Settings{}, smooth_input);
  ASSERT_TRUE(rk4.completed() && dopri.completed());
  EXPECT_LT((rk4.final_state() - dopri.final_state()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_DOUBLE_EQ(dopri.time.back(), 2.5);
}

TEST(Rk4, StepCountMustBeWhole) {
  EXPECT_EQ(rk4_step_count(2.5, 0.05), 50);
  EXPECT_EQ(rk4_step_count(1.0, 0.1), 10);
  EXPECT_THROW(rk4_step_count(2.5, 0.3), std::invalid_argument);
  EXPECT_THROW(rk4_step_count(2.5, 0.0), std::invalid_argument);
  EXPECT_THROW(rk4_step_count(-1.0, 0.05), std::invalid_argument);
  EXPECT_THROW(rk4_step_count(0.05, 2.5), std::invalid_argument);  // dt > T
  try {
    rk4_step_count(2.5, 0.3);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.3"), std::string::npos);
  }
}

TEST(Integrators, StopAtTheDomainAndSayWhen) {
  // A strong constant bending torque straightens the robot (ψ → π) well before T.
  const InputFunction push = [](double) { return Input(40.0, 0.0, 0.0); };
  const Trajectory rk4 = integrate_rk4(kPaper, paper_initial_state(), 2.5, 0.05, push);
  ASSERT_TRUE(rk4.violation.has_value());
  EXPECT_EQ(rk4.violation->bound, DomainBound::kBendAtPi);
  EXPECT_GT(rk4.violation->time, 0.0);
  EXPECT_LT(rk4.violation->time, 2.5);
  const Trajectory dopri =
      integrate_dopri5(kPaper, paper_initial_state(), 2.5, Dopri5Settings{}, push);
  ASSERT_FALSE(dopri.completed());
}

// A run's memory is bounded by its step limit: dopri5 refuses max_steps beyond kMaxDopri5Steps
// (1e9 was accepted, and T = 1000 s at rtol 1e-14 then stored gigabytes of samples), and a run cut
// short by max_steps stores at most max_steps + 1 samples.
TEST(Dopri5, MaxStepsIsBoundedAndBoundsTheSamples) {
  Dopri5Settings huge{1e-14, 1e-14};
  huge.max_steps = 1'000'000'000;
  EXPECT_THROW(integrate_dopri5(kPaper, paper_initial_state(), 2.5, huge, smooth_input),
               std::invalid_argument);
  huge.max_steps = 0;
  EXPECT_THROW(integrate_dopri5(kPaper, paper_initial_state(), 2.5, huge, smooth_input),
               std::invalid_argument);
  Dopri5Settings short_run{1e-14, 1e-14};
  short_run.max_steps = 50;
  const Trajectory cut =
      integrate_dopri5(kPaper, paper_initial_state(), 2.5, short_run, smooth_input);
  EXPECT_TRUE(cut.step_underflow);
  EXPECT_LE(cut.time.size(), 51u);
  EXPECT_LT(cut.time.back(), 2.5);
}

// Samples::kEnds keeps x(0) and the last state only, and ends exactly where kEvery does: a cost
// needs no more, whatever the run's length.
TEST(Integrators, KeepingTheEndsGivesTheSameEnd) {
  const InputFunction push = [](double) { return Input(40.0, 0.0, 0.0); };
  for (const InputFunction& u : {InputFunction(smooth_input), push}) {
    const Trajectory rk4 = integrate_rk4(kPaper, paper_initial_state(), 2.5, 0.001, u);
    const Trajectory rk4_ends =
        integrate_rk4(kPaper, paper_initial_state(), 2.5, 0.001, u, Samples::kEnds);
    ASSERT_EQ(rk4_ends.time.size(), 2u);
    EXPECT_EQ(rk4_ends.states.front(), rk4.states.front());
    EXPECT_EQ(rk4_ends.final_state(), rk4.final_state());
    EXPECT_EQ(rk4_ends.time.back(), rk4.time.back());
    EXPECT_EQ(rk4_ends.violation.has_value(), rk4.violation.has_value());
    const Trajectory dopri =
        integrate_dopri5(kPaper, paper_initial_state(), 2.5, Dopri5Settings{}, u);
    const Trajectory dopri_ends =
        integrate_dopri5(kPaper, paper_initial_state(), 2.5, Dopri5Settings{}, u, Samples::kEnds);
    ASSERT_GT(dopri.time.size(), 2u);
    ASSERT_EQ(dopri_ends.time.size(), 2u);
    EXPECT_EQ(dopri_ends.final_state(), dopri.final_state());
    EXPECT_EQ(dopri_ends.inputs.back(), dopri.inputs.back());
    EXPECT_EQ(dopri_ends.time.back(), dopri.time.back());
    EXPECT_EQ(dopri_ends.rejected_steps, dopri.rejected_steps);
    EXPECT_EQ(dopri_ends.completed(), dopri.completed());
  }
}

TEST(Integrators, ParseNames) {
  EXPECT_EQ(parse_integrator("rk4"), Integrator::kRk4);
  EXPECT_EQ(parse_integrator("dopri5"), Integrator::kDopri5);
  EXPECT_THROW(parse_integrator("euler"), std::invalid_argument);
}

}  // namespace
}  // namespace felis
