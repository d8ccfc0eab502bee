// Exact gradients of the discretised problem against central finite differences (spline with and
// without fixed ends, Fourier), the x(T) Jacobian, agreement with fitness(), infeasible points.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <memory>
#include <unsupported/Eigen/AutoDiff>

#include "felis/polish/gradient.hpp"
#include "felis/pso.hpp"

namespace felis {
namespace {

FlipProblem make_problem(std::shared_ptr<const ControlBasis> basis, double duration = 2.5) {
  ProblemSettings settings;
  settings.duration = duration;
  return FlipProblem(ModelParams{}, settings, std::move(basis));
}

// Deterministic random decision vector, uniform in ±scale.
Eigen::VectorXd random_point(int dimension, std::uint64_t index, double scale) {
  Eigen::VectorXd c(dimension);
  for (int j = 0; j < dimension; ++j) {
    c[j] = scale * (2.0 * counter_uniform(77, index, static_cast<std::uint64_t>(j), 0, 0) - 1.0);
  }
  return c;
}

// Central differences with a step relative to the coefficient's size; Richardson-extrapolated
// (h and h/2) so the truncation error is O(h⁴) and the comparison measures the gradient, not FD.
Eigen::VectorXd finite_difference_gradient(const FlipProblem& problem, const Eigen::VectorXd& c) {
  Eigen::VectorXd g(c.size());
  for (int j = 0; j < c.size(); ++j) {
    const double h = 1e-4 * std::max(1.0, std::abs(c[j]));
    const auto central = [&](double step) {
      Eigen::VectorXd plus = c, minus = c;
      plus[j] += step;
      minus[j] -= step;
      return (problem.fitness(plus) - problem.fitness(minus)) / (2.0 * step);
    };
    g[j] = (4.0 * central(0.5 * h) - central(h)) / 3.0;
  }
  return g;
}

TerminalJacobian finite_difference_jacobian(const FlipProblem& problem, const Eigen::VectorXd& c) {
  TerminalJacobian jac(kStateDim, c.size());
  for (int j = 0; j < c.size(); ++j) {
    const double h = 1e-4 * std::max(1.0, std::abs(c[j]));
    const auto central = [&](double step) -> State {
      Eigen::VectorXd plus = c, minus = c;
      plus[j] += step;
      minus[j] -= step;
      return (problem.evaluate(plus).final_state - problem.evaluate(minus).final_state) /
             (2.0 * step);
    };
    jac.col(j) = (4.0 * central(0.5 * h) - central(h)) / 3.0;
  }
  return jac;
}

// The adjoint pass against the forward sensitivities at the same point: J, the energy and x(T)
// bit for bit (the same RK4 arithmetic), the gradient to round-off (the same sums in another
// order; the forward one is checked against finite differences above).
void check_adjoint_at(const FlipProblem& problem, const Eigen::VectorXd& c, int trial) {
  SensitivityWorkspace work = make_sensitivity_workspace(problem);
  const CostDerivatives forward = cost_derivatives(problem, c);
  Eigen::VectorXd adjoint = Eigen::VectorXd::Constant(c.size(), 7.0);
  const CostGradient r = cost_gradient_adjoint(problem, c.data(), adjoint.data(), work);
  ASSERT_EQ(r.feasible(), forward.value.feasible()) << "trial " << trial;
  EXPECT_EQ(r.cost, forward.value.cost) << "trial " << trial;
  EXPECT_EQ(r.final_state, forward.value.final_state) << "trial " << trial;
  if (!r.feasible()) {
    EXPECT_EQ(adjoint, Eigen::VectorXd::Constant(c.size(), 7.0));  // left untouched
    return;
  }
  EXPECT_EQ(r.energy, forward.value.energy) << "trial " << trial;
  const double scale = forward.gradient.norm();
  EXPECT_LE((adjoint - forward.gradient).norm(), 1e-11 * scale)
      << "trial " << trial << "\nadjoint " << adjoint.transpose() << "\nforward "
      << forward.gradient.transpose();
  // Entry by entry too, so a wrong small entry cannot hide behind a large one.
  for (int j = 0; j < c.size(); ++j) {
    EXPECT_NEAR(adjoint[j], forward.gradient[j], 1e-11 * scale) << "trial " << trial << ", " << j;
  }
}

// Checks gradient and Jacobian on `count` random feasible points; returns how many were feasible.
int check_against_finite_differences(const FlipProblem& problem, double scale, int count) {
  int feasible = 0;
  for (int trial = 0; trial < count; ++trial) {
    const Eigen::VectorXd c =
        random_point(problem.dimension(), static_cast<std::uint64_t>(trial), scale);
    const CostDerivatives exact = cost_derivatives(problem, c);
    if (!exact.value.feasible()) continue;
    ++feasible;
    const Eigen::VectorXd fd = finite_difference_gradient(problem, c);
    const double gradient_error = (exact.gradient - fd).norm() / exact.gradient.norm();
    EXPECT_LE(gradient_error, 1e-6) << "trial " << trial << "\nexact " << exact.gradient.transpose()
                                    << "\nfd    " << fd.transpose();
    const TerminalJacobian fd_jac = finite_difference_jacobian(problem, c);
    const double jacobian_error = (exact.jacobian - fd_jac).norm() / exact.jacobian.norm();
    EXPECT_LE(jacobian_error, 1e-6) << "trial " << trial;
    // Column by column too, so a wrong small column cannot hide behind a large one.
    for (int j = 0; j < c.size(); ++j) {
      const double column_scale = std::max(exact.jacobian.col(j).norm(), 1e-3);
      EXPECT_LE((exact.jacobian.col(j) - fd_jac.col(j)).norm() / column_scale, 1e-6)
          << "trial " << trial << ", column " << j;
    }
  }
  return feasible;
}

// The closed-form ∂f/∂x, ∂f/∂u against forward-mode AD of tksm_rhs itself, entry by entry.
TEST(Gradient, HandWrittenModelJacobiansMatchAutomaticDifferentiation) {
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, kStateDim + kInputDim, 1>>;
  const ModelParams model;
  for (int trial = 0; trial < 50; ++trial) {
    State x;
    Input u;
    for (int i = 0; i < kStateDim; ++i) {
      x[i] = 4.0 * counter_uniform(11, trial, i, 0, 0) - 2.0;
    }
    x[kBend] = 0.05 + 3.0 * counter_uniform(11, trial, 20, 0, 0);           // inside (0, π)
    x[kEuler3] = 1.5 * (2.0 * counter_uniform(11, trial, 21, 0, 0) - 1.0);  // inside ±π/2
    for (int j = 0; j < kInputDim; ++j)
      u[j] = 10.0 * counter_uniform(11, trial, 30 + j, 0, 0) - 5.0;
    Dual xd[kStateDim], ud[kInputDim], fd[kStateDim];
    for (int i = 0; i < kStateDim; ++i) xd[i] = Dual(x[i], kStateDim + kInputDim, i);
    for (int j = 0; j < kInputDim; ++j) ud[j] = Dual(u[j], kStateDim + kInputDim, kStateDim + j);
    tksm_rhs(model, xd, ud, fd);
    StateMatrix fx;
    InputMatrix fu;
    tksm_jacobians(model, x, u, fx, fu);
    for (int r = 0; r < kStateDim; ++r) {
      const double scale = std::max(1.0, fd[r].derivatives().cwiseAbs().maxCoeff());
      for (int i = 0; i < kStateDim; ++i) {
        EXPECT_NEAR(fx(r, i), fd[r].derivatives()[i], 1e-12 * scale)
            << "d f[" << kStateNames[r] << "] / d " << kStateNames[i] << ", trial " << trial;
      }
      for (int j = 0; j < kInputDim; ++j) {
        EXPECT_NEAR(fu(r, j), fd[r].derivatives()[kStateDim + j], 1e-12 * scale)
            << "d f[" << kStateNames[r] << "] / d " << kInputNames[j] << ", trial " << trial;
      }
    }
  }
}

TEST(Gradient, SplineWithZeroEndsMatchesFiniteDifferences) {
  const FlipProblem problem = make_problem(std::make_shared<CubicSplineBasis>(2.5, 5, true));
  EXPECT_GE(check_against_finite_differences(problem, 3.0, 8), 5);
}

TEST(Gradient, SplineWithFreeEndsMatchesFiniteDifferences) {
  const FlipProblem problem = make_problem(std::make_shared<CubicSplineBasis>(2.5, 7, false));
  EXPECT_GE(check_against_finite_differences(problem, 2.0, 6), 3);
}

TEST(Gradient, FourierMatchesFiniteDifferences) {
  const FlipProblem problem = make_problem(std::make_shared<FourierBasis>(5.0, 2), 5.0);
  EXPECT_GE(check_against_finite_differences(problem, 1.0, 6), 3);
}

TEST(Gradient, AdjointPassEqualsTheForwardSensitivities) {
  const std::vector<std::pair<FlipProblem, double>> cases = {
      {make_problem(std::make_shared<CubicSplineBasis>(2.5, 5, true)), 3.0},
      {make_problem(std::make_shared<CubicSplineBasis>(2.5, 7, false)), 2.0},
      {make_problem(std::make_shared<FourierBasis>(5.0, 2), 5.0), 1.0}};
  int feasible = 0;
  for (const auto& [problem, scale] : cases) {
    for (int trial = 0; trial < 6; ++trial) {
      const Eigen::VectorXd c =
          random_point(problem.dimension(), 200 + static_cast<std::uint64_t>(trial), scale);
      check_adjoint_at(problem, c, trial);
      feasible += problem.evaluate(c).feasible() ? 1 : 0;
    }
  }
  EXPECT_GE(feasible, 9);  // most points are feasible: the comparison is not vacuous
  // And at an infeasible point: the same violation, no gradient.
  const FlipProblem problem = make_problem(std::make_shared<CubicSplineBasis>(2.5, 5, true));
  Eigen::VectorXd c = Eigen::VectorXd::Zero(problem.dimension());
  c.head(4).setConstant(60.0);
  check_adjoint_at(problem, c, -1);
}

TEST(Gradient, CostAndFinalStateAgreeWithFitnessAndEvaluate) {
  const FlipProblem problem = make_problem(std::make_shared<CubicSplineBasis>(2.5, 5, true));
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd c = random_point(problem.dimension(), 100 + trial, 3.0);
    const CostDerivatives d = cost_derivatives(problem, c);
    const Evaluation e = problem.evaluate(c);
    ASSERT_EQ(d.value.feasible(), e.feasible());
    EXPECT_NEAR(d.value.cost, problem.fitness(c), 1e-12 * std::abs(e.cost));
    EXPECT_NEAR(d.value.energy, e.energy, 1e-12 * std::max(1.0, e.energy));
    EXPECT_EQ(d.value.final_state, e.final_state);  // the same RK4 arithmetic, bit for bit
  }
}

TEST(Gradient, EnergyGradientIsTwiceGramTimesCoefficients) {
  const CubicSplineBasis basis(2.5, 5, true);
  const Eigen::VectorXd c = random_point(basis.dimension(), 5, 4.0);
  Eigen::VectorXd g(c.size());
  energy_gradient(basis, c.data(), g.data());
  for (int j = 0; j < c.size(); ++j) {
    const double h = 1e-3;
    Eigen::VectorXd plus = c, minus = c;
    plus[j] += h;
    minus[j] -= h;
    // The energy is quadratic: a central difference is exact up to round-off.
    EXPECT_NEAR(g[j], (basis.energy(plus) - basis.energy(minus)) / (2.0 * h), 1e-8);
  }
}

TEST(Gradient, InfeasiblePointIsReportedWithoutGradient) {
  const FlipProblem problem = make_problem(std::make_shared<CubicSplineBasis>(2.5, 5, true));
  Eigen::VectorXd c = Eigen::VectorXd::Zero(problem.dimension());
  c.head(4).setConstant(60.0);  // a huge bending torque straightens the robot: ψ reaches π
  const Evaluation e = problem.evaluate(c);
  ASSERT_FALSE(e.feasible());
  SensitivityWorkspace work = make_sensitivity_workspace(problem);
  Eigen::VectorXd gradient = Eigen::VectorXd::Constant(problem.dimension(), 7.0);
  TerminalJacobian jacobian(kStateDim, problem.dimension());
  const CostGradient r = cost_gradient(problem, c.data(), gradient.data(), work, jacobian);
  EXPECT_FALSE(r.feasible());
  ASSERT_TRUE(r.violation.has_value());
  EXPECT_EQ(r.violation->bound, e.violation->bound);
  EXPECT_DOUBLE_EQ(r.violation->time, e.violation->time);
  EXPECT_EQ(r.cost, problem.fitness(c));
  EXPECT_GE(r.cost, kInfeasibleCost);
  EXPECT_EQ(gradient, Eigen::VectorXd::Constant(problem.dimension(), 7.0));
  EXPECT_TRUE(cost_derivatives(problem, c).gradient.size() == 0);
}

TEST(Gradient, RejectsNonRk4ProblemsAndWrongSizes) {
  ProblemSettings settings;
  settings.integrator = Integrator::kDopri5;
  const FlipProblem adaptive(ModelParams{}, settings,
                             std::make_shared<CubicSplineBasis>(2.5, 5, true));
  EXPECT_THROW(make_sensitivity_workspace(adaptive), std::invalid_argument);
  const FlipProblem problem = make_problem(std::make_shared<CubicSplineBasis>(2.5, 5, true));
  EXPECT_THROW(cost_derivatives(problem, Eigen::VectorXd::Zero(5)), std::invalid_argument);
}

}  // namespace
}  // namespace felis
