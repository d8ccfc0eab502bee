// Exact derivatives of the discretised flip problem: forward sensitivities of the classical RK4
// scheme that FlipProblem::fitness runs (inputs at the stage times), the Jacobian of x(T) with
// respect to the decision vector, and the gradient of J = cᵀGc + τ‖x(T) − x_f‖² (paper eq. 9).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>

#include "felis/model.hpp"
#include "felis/problem.hpp"

namespace felis {

using StateMatrix = Eigen::Matrix<double, kStateDim, kStateDim>;
using InputMatrix = Eigen::Matrix<double, kStateDim, kInputDim>;

// The Jacobians ∂f/∂x (9 × 9) and ∂f/∂u (9 × 3) of the state equation at (x, u), in closed form.
// Valid inside the domain (0 < ψ < π, |χ3| < π/2).
void tksm_jacobians(const ModelParams& p, const State& x, const Input& u, StateMatrix& fx,
                    InputMatrix& fu);

// ∂x(T)/∂c: 9 rows (the state), one column per decision variable.
using TerminalJacobian = Eigen::Matrix<double, kStateDim, Eigen::Dynamic>;

// Scratch space of the sensitivity propagation, sized once for a problem; one per thread. With it
// the hot path allocates nothing.
struct SensitivityWorkspace {
  Eigen::MatrixXd stage_inputs;   // 3 × (2·steps + 1): u at the RK4 stage times
  TerminalJacobian sensitivity;   // ∂x_k/∂c at the current step
  TerminalJacobian stage;         // ∂(stage state)/∂c
  TerminalJacobian slope;         // ∂k_i/∂c of the current stage
  TerminalJacobian slope_sum;     // ∂(k1 + 2k2 + 2k3 + k4)/∂c
  Eigen::MatrixXd stage_states;   // 9 × 4·steps: the state at each RK4 stage (adjoint pass)
  Eigen::MatrixXd input_adjoint;  // 3 × (2·steps + 1): ∂J/∂u at the stage times (adjoint pass)
};

// The discretised problem's value and first derivatives at one decision vector.
struct TerminalSensitivity {
  State final_state = State::Zero();         // x(T), or the last state inside the domain
  std::optional<DomainViolation> violation;  // set when the RK4 run left the domain (no Jacobian)
  [[nodiscard]] bool feasible() const { return !violation; }
};

// Sizes the workspace for the problem. Throws std::invalid_argument when the problem's integrator
// is not RK4: the exact gradient is that of the fixed-step discretisation FlipProblem::fitness
// uses.
SensitivityWorkspace make_sensitivity_workspace(const FlipProblem& problem);
// What make_sensitivity_workspace(problem) holds, in bytes (it grows with the steps).
std::size_t sensitivity_workspace_bytes(const FlipProblem& problem);

// Runs the problem's RK4 from its initial state with the controls of `decision`
// (problem.dimension() values) and propagates ∂x/∂c alongside; on success `jacobian` (9 × D) holds
// ∂x(T)/∂c. Stops at the first step that leaves the domain (the same test as fitness) and reports
// it.
TerminalSensitivity terminal_jacobian(const FlipProblem& problem, const double* decision,
                                      TerminalJacobian& jacobian, SensitivityWorkspace& work);

// J and ∂J/∂c (D values written to `gradient`) for the RK4 problem. J equals fitness() to
// round-off. At an infeasible point the return value is fitness()'s graded infeasible cost,
// `violation` is set and `gradient` is left untouched: there is no gradient there.
struct CostGradient {
  double cost = 0.0;    // J
  double energy = 0.0;  // ∫u·u dt, closed form
  State final_state = State::Zero();
  std::optional<DomainViolation> violation;
  [[nodiscard]] bool feasible() const { return !violation; }
};
CostGradient cost_gradient(const FlipProblem& problem, const double* decision, double* gradient,
                           SensitivityWorkspace& work, TerminalJacobian& jacobian);

// The same J and ∂J/∂c by the adjoint (reverse) pass of the RK4 steps: one forward run keeping
// the stage states, then one backward sweep of a 9-vector through the transposed stage Jacobians.
// The value (J, energy, x(T)) is bit for bit cost_gradient's; the gradient equals it to round-off
// (another order of the same sums) at about a third of its cost on the paper preset. No x(T)
// Jacobian: the L-BFGS polish needs none.
CostGradient cost_gradient_adjoint(const FlipProblem& problem, const double* decision,
                                   double* gradient, SensitivityWorkspace& work);

// Convenience forms that allocate (tests, reports): the gradient and the Jacobian as values.
struct CostDerivatives {
  CostGradient value;
  Eigen::VectorXd gradient;   // D; empty when infeasible
  TerminalJacobian jacobian;  // 9 × D; empty when infeasible
};
CostDerivatives cost_derivatives(const FlipProblem& problem, const Eigen::VectorXd& decision);

// ∂(cᵀGc summed over the inputs)/∂c = 2 G c per input, written to `gradient` (D values).
void energy_gradient(const ControlBasis& basis, const double* decision, double* gradient);

}  // namespace felis
