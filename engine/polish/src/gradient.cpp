// Forward sensitivities of the RK4 discretisation: each stage's slope k_i = f(x_i, u_i) is
// differentiated (hand-written Jacobians of f, checked against AD in the tests), and ∂x/∂c is
// carried through the same RK4 combination as the state itself; and the adjoint (reverse) pass
// of the same steps for ∂J/∂c alone, which sweeps a 9-vector back through the transposed Jacobians.
#include "felis/polish/gradient.hpp"

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/AutoDiff>

namespace felis {

namespace {

// The state equation depends on six of the nine states only: ψ, χ1, χ3 and the three rates
// (θ1, θ2, χ2 are cyclic: MODEL.md's f1…f9 never read them), and its first three rows are the
// rates themselves. So the sensitivity product needs only the 6 × 6 block of ∂f/∂x in rows
// χ1 … φ̇2, and the inputs enter rows ψ̇, φ̇1, φ̇2 only.
constexpr int kActiveStates = 6;
constexpr std::array<int, kActiveStates> kActive = {kBend,     kEuler1,        kEuler3,
                                                    kBendRate, kMeanTwistRate, kDiffTwistRate};
constexpr int kCoupledRows = 6;  // rows χ1, χ2, χ3, ψ̇, φ̇1, φ̇2 of f
constexpr int kFirstCoupledRow = kEuler1;
using ActiveJacobian = Eigen::Matrix<double, kCoupledRows, kActiveStates>;  // ∂f_{3..8}/∂x_active
using InputJacobian = Eigen::Matrix<double, kCoupledRows, kInputDim>;       // ∂f_{3..8}/∂u

// ∂f/∂x (active columns) and ∂f/∂u of MODEL.md's f1…f9, differentiated by hand: the optimiser's
// hot path, several times cheaper than AD. Primes are d/dψ, with s' = c/2 and c' = −s/2.
// tests/polish checks every entry against forward-mode AD of tksm_rhs itself.
void coupled_jacobians(const ModelParams& p, const double* x, const double* u, ActiveJacobian& fx,
                       InputJacobian& fu) {
  const double nu = p.inertia_ratio;
  const double lambda = p.mass_ratio;
  const double i1 = p.inertia;
  // The engine's deterministic sin/cos, so a polish reproduces bit for bit on any x86-64 too.
  double s = 0.0, c = 0.0, sin1 = 0.0, cos1 = 0.0, sin3 = 0.0, cos3 = 0.0;
  deterministic_sincos(0.5 * x[kBend], &s, &c);
  deterministic_sincos(x[kEuler1], &sin1, &cos1);
  deterministic_sincos(x[kEuler3], &sin3, &cos3);
  const double s2 = s * s, c2 = c * c, sc = s * c;
  const double a = c2 + nu * s2, b = (1.0 + lambda) * s2 + nu * c2;  // A, B
  const double a_prime = (nu - 1.0) * sc, b_prime = (1.0 + lambda - nu) * sc;
  const double sec3 = 1.0 / cos3;
  const double tan3 = sin3 * sec3;
  const double bend_rate = x[kBendRate], phi1 = x[kMeanTwistRate], phi2 = x[kDiffTwistRate];

  // front = s φ̇1 / A, rear = c φ̇2 / B and mix = front cos χ1 − rear sin χ1 (MODEL.md's "a").
  const double front = s * phi1 / a, rear = c * phi2 / b;
  const double front_psi = phi1 * (0.5 * c / a - s * a_prime / (a * a));
  const double rear_psi = phi2 * (-0.5 * s / b - c * b_prime / (b * b));
  const double mix = front * cos1 - rear * sin1;
  // ∂mix/∂(ψ, χ1, φ̇1, φ̇2)
  const double mix_psi = front_psi * cos1 - rear_psi * sin1;
  const double mix_chi1 = -front * sin1 - rear * cos1;
  const double mix_phi1 = s / a * cos1, mix_phi2 = -c / b * sin1;

  enum Column { kPsi, kChi1, kChi3, kPsiDot, kPhi1Dot, kPhi2Dot };
  fx.setZero();
  fu.setZero();
  // Row χ1: f1 = ν tan χ3 · mix.
  fx(0, kPsi) = nu * tan3 * mix_psi;
  fx(0, kChi1) = nu * tan3 * mix_chi1;
  fx(0, kChi3) = nu * sec3 * sec3 * mix;
  fx(0, kPhi1Dot) = nu * tan3 * mix_phi1;
  fx(0, kPhi2Dot) = nu * tan3 * mix_phi2;
  // Row χ2: f2 = −ν mix / cos χ3.
  fx(1, kPsi) = -nu * sec3 * mix_psi;
  fx(1, kChi1) = -nu * sec3 * mix_chi1;
  fx(1, kChi3) = -nu * mix * tan3 * sec3;
  fx(1, kPhi1Dot) = -nu * sec3 * mix_phi1;
  fx(1, kPhi2Dot) = -nu * sec3 * mix_phi2;
  // Row χ3: f3 = −ν (front sin χ1 + rear cos χ1).
  fx(2, kPsi) = -nu * (front_psi * sin1 + rear_psi * cos1);
  fx(2, kChi1) = -nu * mix;
  fx(2, kPhi1Dot) = -nu * s / a * sin1;
  fx(2, kPhi2Dot) = -nu * c / b * cos1;

  // Row ψ̇: f4 + f7 u1, f4 = g · Q with g = 2sc / L, L = 1 + λc², Q = λ/4 ψ̇² − ν²φ̇1²/A² +
  // (1+λ)ν²φ̇2²/B².
  const double l = 1.0 + lambda * c2;
  const double g = 2.0 * sc / l;
  const double g_prime = ((c2 - s2) * l + 2.0 * lambda * sc * sc) / (l * l);
  const double q = lambda / 4.0 * bend_rate * bend_rate - nu * nu / (a * a) * phi1 * phi1 +
                   (1.0 + lambda) * nu * nu / (b * b) * phi2 * phi2;
  const double q_prime = 2.0 * nu * nu * a_prime / (a * a * a) * phi1 * phi1 -
                         2.0 * (1.0 + lambda) * nu * nu * b_prime / (b * b * b) * phi2 * phi2;
  const double f7 = 2.0 / (i1 * l);
  const double f7_prime = 2.0 * lambda * sc / (i1 * l * l);
  fx(3, kPsi) = g_prime * q + g * q_prime + f7_prime * u[0];
  fx(3, kPsiDot) = g * lambda / 2.0 * bend_rate;
  fx(3, kPhi1Dot) = -2.0 * g * nu * nu / (a * a) * phi1;
  fx(3, kPhi2Dot) = 2.0 * g * (1.0 + lambda) * nu * nu / (b * b) * phi2;
  fu(3, 0) = f7;

  // Row φ̇1: f5 + f8 (u2 + u3), f5 = ν r5 ψ̇ φ̇1 with r5 = s / (A c).
  const double r5 = s / (a * c);
  const double r5_prime = (0.5 * a - sc * a_prime) / ((a * c) * (a * c));
  const double f8 = a / (2.0 * nu * i1 * c2);
  const double f8_prime = (a_prime * c2 + a * sc) / (2.0 * nu * i1 * c2 * c2);
  fx(4, kPsi) = nu * r5_prime * bend_rate * phi1 + f8_prime * (u[1] + u[2]);
  fx(4, kPsiDot) = nu * r5 * phi1;
  fx(4, kPhi1Dot) = nu * r5 * bend_rate;
  fu(4, 1) = f8;
  fu(4, 2) = f8;

  // Row φ̇2: f6 + f9 (u2 − u3), f6 = −ν r6 ψ̇ φ̇2 with r6 = c / (B s).
  const double r6 = c / (b * s);
  const double r6_prime = (-0.5 * b - sc * b_prime) / ((b * s) * (b * s));
  const double f9 = b / (2.0 * nu * i1 * (1.0 + lambda) * s2);
  const double f9_prime = (b_prime * s2 - b * sc) / (2.0 * nu * i1 * (1.0 + lambda) * s2 * s2);
  fx(5, kPsi) = -nu * r6_prime * bend_rate * phi2 + f9_prime * (u[1] - u[2]);
  fx(5, kPsiDot) = -nu * r6 * phi2;
  fx(5, kPhi2Dot) = -nu * r6 * bend_rate;
  fu(5, 1) = f9;
  fu(5, 2) = -f9;
}

// f(x, u) and its Jacobians at one point. The value comes from the double instantiation of
// tksm_rhs, the very arithmetic of fitness(), so J and x(T) here equal fitness()'s.
void rhs_with_jacobians(const ModelParams& p, const double* x, const double* u, State& f,
                        ActiveJacobian& fx, InputJacobian& fu) {
  tksm_rhs(p, x, u, f.data());
  coupled_jacobians(p, x, u, fx, fu);
}

}  // namespace

void tksm_jacobians(const ModelParams& p, const State& x, const Input& u, StateMatrix& fx,
                    InputMatrix& fu) {
  ActiveJacobian active;
  InputJacobian inputs;
  coupled_jacobians(p, x.data(), u.data(), active, inputs);
  fx.setZero();
  fu.setZero();
  fx(kBend, kBendRate) = 1.0;
  fx(kTwistFront, kMeanTwistRate) = 1.0;
  fx(kTwistFront, kDiffTwistRate) = 1.0;
  fx(kTwistRear, kMeanTwistRate) = 1.0;
  fx(kTwistRear, kDiffTwistRate) = -1.0;
  for (int a = 0; a < kActiveStates; ++a) {
    fx.block<kCoupledRows, 1>(kFirstCoupledRow, kActive[a]) = active.col(a);
  }
  fu.middleRows<kCoupledRows>(kFirstCoupledRow) = inputs;
}

namespace {

// The same domain test as FlipProblem::fitness, after each full step.
bool outside_domain(const State& x) {
  return !x.allFinite() || x[kBend] <= 0.0 || x[kBend] >= kPi || std::abs(x[kEuler3]) >= kPi / 2;
}

DomainViolation violation_at(const State& x, double time) {
  if (auto v = check_domain(x, time)) return *v;
  return DomainViolation{DomainBound::kNonFinite, time, -1, 0.0};
}

}  // namespace

std::size_t sensitivity_workspace_bytes(const FlipProblem& problem) {
  const auto d = static_cast<std::size_t>(problem.dimension());
  const auto steps = static_cast<std::size_t>(problem.steps());
  return ((2 * steps + 1) * 2 * kInputDim + 4 * steps * kStateDim + 4 * kStateDim * d) *
         sizeof(double);
}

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
  work.stage_states.resize(kStateDim, 4 * problem.steps());
  work.input_adjoint.resize(kInputDim, 2 * problem.steps() + 1);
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
  ActiveJacobian fx;
  InputJacobian fu;
  // ∂f/∂x in rows χ1 … φ̇2, zero in the cyclic columns θ1, θ2, χ2: a 6 × 9 product, no gather.
  Eigen::Matrix<double, kCoupledRows, kStateDim> coupled_fx =
      Eigen::Matrix<double, kCoupledRows, kStateDim>::Zero();
  // slope = ∂f/∂x · stage + ∂f/∂u · ∂u/∂c, where ∂u_m/∂c is the stage's weights in input m's block.
  // Rows ψ, θ1, θ2 of f are ψ̇, φ̇1 + φ̇2, φ̇1 − φ̇2; the other six use the active block.
  const auto stage_slope = [&](int stage_index) {
    for (int a = 0; a < kActiveStates; ++a) coupled_fx.col(kActive[a]) = fx.col(a);
    work.slope.row(kBend) = work.stage.row(kBendRate);
    work.slope.row(kTwistFront) = work.stage.row(kMeanTwistRate) + work.stage.row(kDiffTwistRate);
    work.slope.row(kTwistRear) = work.stage.row(kMeanTwistRate) - work.stage.row(kDiffTwistRate);
    auto coupled = work.slope.middleRows<kCoupledRows>(kFirstCoupledRow);
    coupled.noalias() = coupled_fx.lazyProduct(work.stage);
    const auto w = weights.col(stage_index);
    for (int m = 0; m < kInputDim; ++m) {
      coupled.middleCols(m * n, n).noalias() += fu.col(m).lazyProduct(w.transpose());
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

namespace {

// J and its gradient from a run's x(T): 2Gc plus the terminal part `add_terminal(error, g)` adds
// (2τ·∂x(T)/∂cᵀ·e, by either pass), then the ranking of fitness() by the chain rule.
template <typename AddTerminal>
CostGradient finish_cost_gradient(const FlipProblem& problem, const double* decision,
                                  double* gradient, const TerminalSensitivity& run,
                                  AddTerminal&& add_terminal) {
  CostGradient result;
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
  add_terminal(error, g);
  // The same ranked J as fitness(), and its gradient by the chain rule.
  const double cost = result.energy + tau * error.squaredNorm();
  result.cost = ranked_feasible_cost(cost);
  g *= ranked_feasible_slope(cost);
  if (!std::isfinite(cost) || !g.allFinite()) {
    result.violation = violation_at(run.final_state, problem.settings().duration);
    result.cost = problem.fitness(c);
  }
  return result;
}

// x(T) by the RK4 steps of fitness() (the arithmetic of terminal_jacobian without ∂x/∂c), keeping
// the state of every stage: columns 4k … 4k + 3 of work.stage_states are x_k, x_k + h/2·k1,
// x_k + h/2·k2 and x_k + h·k3.
TerminalSensitivity forward_stage_states(const FlipProblem& problem, const double* decision,
                                         SensitivityWorkspace& work) {
  const int n = problem.basis().coefficients_per_input();
  const int steps = problem.steps();
  if (work.stage_states.cols() != 4 * steps || work.stage_inputs.cols() != 2 * steps + 1 ||
      work.sensitivity.cols() != problem.dimension()) {
    work = make_sensitivity_workspace(problem);
  }
  const Eigen::Map<const Eigen::MatrixXd> coefficients(decision, n, kInputDim);
  work.stage_inputs.noalias() = coefficients.transpose() * problem.stage_weights();
  const ModelParams& model = problem.model();
  const double h = problem.settings().duration / steps;
  State x = problem.settings().initial;
  State k1, k2, k3, k4, stage;
  TerminalSensitivity result;
  for (int k = 0; k < steps; ++k) {
    const double* u = work.stage_inputs.col(2 * k).data();
    work.stage_states.col(4 * k) = x;
    tksm_rhs(model, x.data(), u, k1.data());
    stage = x + (0.5 * h) * k1;
    work.stage_states.col(4 * k + 1) = stage;
    tksm_rhs(model, stage.data(), u + kInputDim, k2.data());
    stage = x + (0.5 * h) * k2;
    work.stage_states.col(4 * k + 2) = stage;
    tksm_rhs(model, stage.data(), u + kInputDim, k3.data());
    stage = x + h * k3;
    work.stage_states.col(4 * k + 3) = stage;
    tksm_rhs(model, stage.data(), u + 2 * kInputDim, k4.data());
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if (outside_domain(x)) {
      result.final_state = x;
      result.violation = violation_at(x, (k + 1) * h);
      return result;
    }
  }
  result.final_state = x;
  return result;
}

}  // namespace

CostGradient cost_gradient(const FlipProblem& problem, const double* decision, double* gradient,
                           SensitivityWorkspace& work, TerminalJacobian& jacobian) {
  const TerminalSensitivity run = terminal_jacobian(problem, decision, jacobian, work);
  const double tau = problem.settings().penalty;
  return finish_cost_gradient(problem, decision, gradient, run,
                              [&](const State& error, Eigen::Map<Eigen::VectorXd>& g) {
                                g.noalias() += (2.0 * tau) * jacobian.transpose() * error;
                              });
}

CostGradient cost_gradient_adjoint(const FlipProblem& problem, const double* decision,
                                   double* gradient, SensitivityWorkspace& work) {
  const TerminalSensitivity run = forward_stage_states(problem, decision, work);
  const auto add_terminal = [&](const State& error, Eigen::Map<Eigen::VectorXd>& g) {
    const ModelParams& model = problem.model();
    const int steps = problem.steps();
    const double h = problem.settings().duration / steps;
    ActiveJacobian fx;
    InputJacobian fu;
    work.input_adjoint.setZero();
    // The adjoint of one slope k = f(s, u): given μ = ∂L/∂k, returns ∂L/∂s and adds ∂L/∂u = fuᵀμ
    // at the stage's input column. Rows ψ, θ1, θ2 of f are ψ̇, φ̇1 + φ̇2, φ̇1 − φ̇2.
    const auto pull = [&](int state_column, int input_column, const State& mu) -> State {
      coupled_jacobians(model, work.stage_states.col(state_column).data(),
                        work.stage_inputs.col(input_column).data(), fx, fu);
      const Eigen::Matrix<double, kCoupledRows, 1> coupled =
          mu.segment<kCoupledRows>(kFirstCoupledRow);
      const Eigen::Matrix<double, kActiveStates, 1> active = fx.transpose() * coupled;
      State out = State::Zero();
      for (int a = 0; a < kActiveStates; ++a) out[kActive[a]] = active[a];
      out[kBendRate] += mu[kBend];
      out[kMeanTwistRate] += mu[kTwistFront] + mu[kTwistRear];
      out[kDiffTwistRate] += mu[kTwistFront] - mu[kTwistRear];
      work.input_adjoint.col(input_column).noalias() += fu.transpose() * coupled;
      return out;
    };
    // λ = ∂(τ‖x(T) − x_f‖²)/∂x_k, swept from x(T) back to x_0 through each step's four stages.
    State lambda = (2.0 * problem.settings().penalty) * error;
    for (int k = steps - 1; k >= 0; --k) {
      const State s4 = pull(4 * k + 3, 2 * k + 2, (h / 6.0) * lambda);
      const State s3 = pull(4 * k + 2, 2 * k + 1, (h / 3.0) * lambda + h * s4);
      const State s2 = pull(4 * k + 1, 2 * k + 1, (h / 3.0) * lambda + (0.5 * h) * s3);
      const State s1 = pull(4 * k, 2 * k, (h / 6.0) * lambda + (0.5 * h) * s2);
      lambda += s4 + s3 + s2 + s1;
    }
    // u at stage j is Cᵀw_j, so ∂L/∂C = W·(∂L/∂U)ᵀ, one n × 3 block per input.
    const int n = problem.basis().coefficients_per_input();
    Eigen::Map<Eigen::MatrixXd> blocks(g.data(), n, kInputDim);
    blocks.noalias() += problem.stage_weights() * work.input_adjoint.transpose();
  };
  return finish_cost_gradient(problem, decision, gradient, run, add_terminal);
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
