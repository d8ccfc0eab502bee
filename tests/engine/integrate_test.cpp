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

TEST(Integrators, ParseNames) {
  EXPECT_EQ(parse_integrator("rk4"), Integrator::kRk4);
  EXPECT_EQ(parse_integrator("dopri5"), Integrator::kDopri5);
  EXPECT_THROW(parse_integrator("euler"), std::invalid_argument);
}

}  // namespace
}  // namespace felis
