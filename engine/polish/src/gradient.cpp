// Forward sensitivities of the RK4 discretisation: each stage's slope k_i = f(x_i, u_i) is
// differentiated by forward-mode AD (a fixed-size AutoDiffScalar over the 9 states and 3 inputs),
// and ∂x/∂c is carried through the same RK4 combination as the state itself.
#include "felis/gradient.hpp"

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/AutoDiff>

namespace felis {

namespace {

constexpr int kRhsArguments = kStateDim + kInputDim;
using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, kRhsArguments, 1>>;
using StateJacobian = Eigen::Matrix<double, kStateDim, kStateDim>;  // ∂f/∂x
using InputJacobian = Eigen::Matrix<double, kStateDim, kInputDim>;  // ∂f/∂u

// f(x, u) and its Jacobians ∂f/∂x, ∂f/∂u at one point. The value comes from the double
// instantiation, the very arithmetic of fitness(), so J and x(T) here equal fitness()'s bit for
// bit whatever sin/cos the double path uses; AD supplies only the derivatives.
void rhs_with_jacobians(const ModelParams& p, const double* x, const double* u, State& f,
                        StateJacobian& fx, InputJacobian& fu) {
  tksm_rhs(p, x, u, f.data());
  Dual xd[kStateDim];
  Dual ud[kInputDim];
  Dual fd[kStateDim];
  for (int i = 0; i < kStateDim; ++i) xd[i] = Dual(x[i], kRhsArguments, i);
  for (int j = 0; j < kInputDim; ++j) ud[j] = Dual(u[j], kRhsArguments, kStateDim + j);
  tksm_rhs(p, xd, ud, fd);
  for (int r = 0; r < kStateDim; ++r) {
    fx.row(r) = fd[r].derivatives().head<kStateDim>().transpose();
    fu.row(r) = fd[r].derivatives().tail<kInputDim>().transpose();
  }
}

// The same domain test as FlipProblem::fitness, after each full step.
bool outside_domain(const State& x) {
  return !x.allFinite() || x[kBend] <= 0.0 || x[kBend] >= kPi || std::abs(x[kEuler3]) >= kPi / 2;
}

DomainViolation violation_at(const State& x, double time) {
  if (auto v = check_domain(x, time)) return *v;
  return DomainViolation{DomainBound::kNonFinite, time, -1, 0.0};
}

}  // namespace

SensitivityWorkspace make_sensitivity_workspace(const FlipProblem& problem) {
  if (problem.settings().integrator != Integrator::kRk4) {
    throw std::invalid_argument(
        std::string("exact gradients are those of the RK4 discretisation, but the problem's "
                    "integrator is ") +
        to_string(problem.settings().integrator) + ": set integrator to rk4 to polish");
  }
  const int d = problem.dimension();
  SensitivityWorkspace work;
  work.stage_inputs.resize(kInputDim, 2 * problem.steps() + 1);
  work.sensitivity.resize(kStateDim, d);
  work.stage.resize(kStateDim, d);
  work.slope.resize(kStateDim, d);
  work.slope_sum.resize(kStateDim, d);
  return work;
}

TerminalSensitivity terminal_jacobian(const FlipProblem& problem, const double* decision,
                                      TerminalJacobian& jacobian, SensitivityWorkspace& work) {
  const int n = problem.basis().coefficients_per_input();
  const int d = problem.dimension();
  const int steps = problem.steps();
  if (work.sensitivity.cols() != d || work.stage_inputs.cols() != 2 * steps + 1) {
    work = make_sensitivity_workspace(problem);
  }
  const Eigen::Map<const Eigen::MatrixXd> coefficients(decision, n, kInputDim);
  const Eigen::MatrixXd& weights = problem.stage_weights();  // n × stages
  work.stage_inputs.noalias() = coefficients.transpose() * weights;

  const ModelParams& model = problem.model();
  const double h = problem.settings().duration / steps;
  State x = problem.settings().initial;
  work.sensitivity.setZero();  // x0 does not depend on the controls

  State k1, k2, k3, k4, stage;
  StateJacobian fx;
  InputJacobian fu;
  // slope = ∂f/∂x · stage + ∂f/∂u · ∂u/∂c, where ∂u_m/∂c is the stage's weights in input m's block.
  const auto stage_slope = [&](int stage_index) {
    work.slope.noalias() = fx * work.stage;
    const auto w = weights.col(stage_index);
    for (int m = 0; m < kInputDim; ++m) {
      work.slope.middleCols(m * n, n).noalias() += fu.col(m) * w.transpose();
    }
  };

  TerminalSensitivity result;
  for (int k = 0; k < steps; ++k) {
    const double* u = work.stage_inputs.col(2 * k).data();

    rhs_with_jacobians(model, x.data(), u, k1, fx, fu);
    work.stage = work.sensitivity;
    stage_slope(2 * k);
    work.slope_sum = work.slope;

    stage = x + (0.5 * h) * k1;
    rhs_with_jacobians(model, stage.data(), u + kInputDim, k2, fx, fu);
    work.stage = work.sensitivity + (0.5 * h) * work.slope;
    stage_slope(2 * k + 1);
    work.slope_sum += 2.0 * work.slope;

    stage = x + (0.5 * h) * k2;
    rhs_with_jacobians(model, stage.data(), u + kInputDim, k3, fx, fu);
    work.stage = work.sensitivity + (0.5 * h) * work.slope;
    stage_slope(2 * k + 1);
    work.slope_sum += 2.0 * work.slope;

    stage = x + h * k3;
    rhs_with_jacobians(model, stage.data(), u + 2 * kInputDim, k4, fx, fu);
    work.stage = work.sensitivity + h * work.slope;
    stage_slope(2 * k + 2);
    work.slope_sum += work.slope;

    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    work.sensitivity += (h / 6.0) * work.slope_sum;
    if (outside_domain(x)) {
      result.final_state = x;
      result.violation = violation_at(x, (k + 1) * h);
      return result;
    }
  }
  result.final_state = x;
  if (!work.sensitivity.allFinite()) {
    result.violation = violation_at(x, problem.settings().duration);
    return result;
  }
  jacobian = work.sensitivity;
  return result;
}

void energy_gradient(const ControlBasis& basis, const double* decision, double* gradient) {
  const int n = basis.coefficients_per_input();
  const Eigen::Map<const Eigen::MatrixXd> coefficients(decision, n, kInputDim);
  Eigen::Map<Eigen::MatrixXd> out(gradient, n, kInputDim);
  out.noalias() = 2.0 * basis.gram() * coefficients;
}

CostGradient cost_gradient(const FlipProblem& problem, const double* decision, double* gradient,
                           SensitivityWorkspace& work, TerminalJacobian& jacobian) {
  CostGradient result;
  const TerminalSensitivity run = terminal_jacobian(problem, decision, jacobian, work);
  result.final_state = run.final_state;
  const int d = problem.dimension();
  const Eigen::Map<const Eigen::VectorXd> c(decision, d);
  if (!run.feasible()) {
    result.violation = run.violation;
    result.energy = problem.basis().energy(c);
    result.cost = problem.fitness(c);
    return result;
  }
  // ∂(cᵀGc)/∂c = 2Gc, so the energy is half of c·∂E/∂c: no second product with G needed.
  energy_gradient(problem.basis(), decision, gradient);
  Eigen::Map<Eigen::VectorXd> g(gradient, d);
  result.energy = 0.5 * c.dot(g);
  const State error = run.final_state - problem.settings().target;
  const double tau = problem.settings().penalty;
  g.noalias() += (2.0 * tau) * jacobian.transpose() * error;
  result.cost = result.energy + tau * error.squaredNorm();
  if (!std::isfinite(result.cost) || !g.allFinite()) {
    result.violation = violation_at(run.final_state, problem.settings().duration);
    result.cost = problem.fitness(c);
  }
  return result;
}

CostDerivatives cost_derivatives(const FlipProblem& problem, const Eigen::VectorXd& decision) {
  if (decision.size() != problem.dimension()) {
    throw std::invalid_argument("decision vector has " + std::to_string(decision.size()) +
                                " values, the problem needs " +
                                std::to_string(problem.dimension()));
  }
  SensitivityWorkspace work = make_sensitivity_workspace(problem);
  CostDerivatives out;
  Eigen::VectorXd gradient(problem.dimension());
  TerminalJacobian jacobian(kStateDim, problem.dimension());
  out.value = cost_gradient(problem, decision.data(), gradient.data(), work, jacobian);
  if (out.value.feasible()) {
    out.gradient = std::move(gradient);
    out.jacobian = std::move(jacobian);
  }
  return out;
}

}  // namespace felis
