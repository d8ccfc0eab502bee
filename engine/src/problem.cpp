// The cost J(ζ) of paper eq. (9) and its evaluation: the fast RK4 path for the optimiser and the
// general path (any integrator, full trajectory) for reports, plots and CSV.
#include "felis/problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace felis {

State paper_initial_state() {
  State x = State::Zero();
  x[kBend] = 7.0 * kPi / 12.0;
  return x;
}

State paper_target_state() {
  State x = State::Zero();
  x[kBend] = 5.0 * kPi / 6.0;
  x[kTwistFront] = -2.0 * kPi;
  x[kTwistRear] = -2.0 * kPi;
  x[kEuler2] = kPi;
  return x;
}

State paper_printed_target_state() {
  State x = paper_target_state();
  x[kEuler2] = 0.0;
  x[kEuler1] = kPi;
  return x;
}

void validate(const ProblemSettings& s) {
  rk4_step_count(s.duration, s.dt);  // throws for T ≤ 0, dt ≤ 0, non-integer T/dt
  if (!std::isfinite(s.penalty) || s.penalty < 0.0) {
    throw std::invalid_argument("penalty tau must be a finite number >= 0, got " +
                                std::to_string(s.penalty));
  }
  for (int i = 0; i < kStateDim; ++i) {
    if (!std::isfinite(s.target[i])) {
      throw std::invalid_argument("target[" + std::to_string(i) + "] (" + kStateNames[i] +
                                  ") must be finite");
    }
  }
  if (auto v = check_domain(s.initial, 0.0)) {
    throw std::invalid_argument("initial state is outside the model's domain: " + v->message());
  }
}

FlipProblem::FlipProblem(const ModelParams& model, const ProblemSettings& settings,
                         std::shared_ptr<const ControlBasis> basis)
    : model_(model), settings_(settings), basis_(std::move(basis)) {
  validate(model_);
  validate(settings_);
  if (!basis_) throw std::invalid_argument("no control basis given");
  if (std::abs(basis_->duration() - settings_.duration) > 1e-12 * settings_.duration) {
    throw std::invalid_argument("the controls' duration differs from the problem's T");
  }
  steps_ = rk4_step_count(settings_.duration, settings_.dt);
  const int stages = 2 * steps_ + 1;
  const int n = basis_->coefficients_per_input();
  const double h = settings_.duration / steps_;
  stage_weights_.resize(n, stages);
  for (int j = 0; j < stages; ++j) basis_->weights(0.5 * h * j, stage_weights_.col(j).data());
}

FlipProblem::Workspace FlipProblem::make_workspace() const {
  Workspace work;
  work.stage_inputs.resize(kInputDim, 2 * steps_ + 1);
  return work;
}

namespace {

// Grades an infeasible candidate: finite, above every feasible cost, lower when it fails later.
double infeasible_cost(double energy, double violation_time, double duration) {
  const double energy_part = std::isfinite(energy) ? std::min(energy, kInfeasibleCost) : 0.0;
  return kInfeasibleCost * (2.0 - violation_time / duration) + energy_part;
}

}  // namespace

double FlipProblem::fitness(const double* decision, Workspace& work) const {
  const int n = basis_->coefficients_per_input();
  const Eigen::Map<const Eigen::MatrixXd> coefficients(decision, n, kInputDim);
  const double energy = (coefficients.transpose() * basis_->gram() * coefficients).trace();
  if (settings_.integrator != Integrator::kRk4) {
    const Evaluation e = evaluate(Eigen::Map<const Eigen::VectorXd>(decision, dimension()));
    return e.cost;
  }
  if (work.stage_inputs.cols() != 2 * steps_ + 1) work = make_workspace();
  work.stage_inputs.noalias() = coefficients.transpose() * stage_weights_;

  const double h = settings_.duration / steps_;
  State x = settings_.initial;
  for (int k = 0; k < steps_; ++k) {
    const double* u = work.stage_inputs.col(2 * k).data();
    State k1, k2, k3, k4, stage;
    tksm_rhs(model_, x.data(), u, k1.data());
    stage = x + (0.5 * h) * k1;
    tksm_rhs(model_, stage.data(), u + kInputDim, k2.data());
    stage = x + (0.5 * h) * k2;
    tksm_rhs(model_, stage.data(), u + kInputDim, k3.data());
    stage = x + h * k3;
    tksm_rhs(model_, stage.data(), u + 2 * kInputDim, k4.data());
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const bool finite = x.allFinite();
    if (!finite || x[kBend] <= 0.0 || x[kBend] >= kPi || std::abs(x[kEuler3]) >= kPi / 2) {
      return infeasible_cost(energy, (k + 1) * h, settings_.duration);
    }
  }
  if (!std::isfinite(energy)) return infeasible_cost(energy, 0.0, settings_.duration);
  return energy + settings_.penalty * (x - settings_.target).squaredNorm();
}

double FlipProblem::fitness(const Eigen::VectorXd& decision) const {
  if (decision.size() != dimension()) {
    throw std::invalid_argument("decision vector has " + std::to_string(decision.size()) +
                                " values, the problem needs " + std::to_string(dimension()));
  }
  Workspace work = make_workspace();
  return fitness(decision.data(), work);
}

Evaluation FlipProblem::finish(double energy, const State& x_end,
                               const std::optional<DomainViolation>& violation,
                               bool underflow) const {
  Evaluation e;
  e.energy = energy;
  e.final_state = x_end;
  e.terminal_error = x_end - settings_.target;
  e.violation = violation;
  e.step_underflow = underflow;
  if (violation) {
    e.cost = infeasible_cost(energy, violation->time, settings_.duration);
  } else if (underflow || !std::isfinite(energy)) {
    e.cost = infeasible_cost(energy, 0.0, settings_.duration);
  } else {
    e.cost = energy + settings_.penalty * e.terminal_error.squaredNorm();
  }
  return e;
}

Trajectory FlipProblem::simulate(const Eigen::VectorXd& decision,
                                 std::optional<Integrator> integrator) const {
  if (decision.size() != dimension()) {
    throw std::invalid_argument("decision vector has " + std::to_string(decision.size()) +
                                " values, the problem needs " + std::to_string(dimension()));
  }
  const Integrator method = integrator.value_or(settings_.integrator);
  const InputFunction u = [&](double t) { return basis_->evaluate(decision, t); };
  if (method == Integrator::kRk4) {
    // Inputs from the same stage table as fitness(), so simulate() and fitness() agree exactly.
    const int n = basis_->coefficients_per_input();
    const Eigen::Map<const Eigen::MatrixXd> coefficients(decision.data(), n, kInputDim);
    const Eigen::MatrixXd stage_inputs = coefficients.transpose() * stage_weights_;
    const double h = settings_.duration / steps_;
    const InputFunction table = [&](double t) -> Input {
      const long j = std::lround(t / (0.5 * h));
      return stage_inputs.col(std::clamp<long>(j, 0, 2 * steps_));
    };
    return integrate_rk4(model_, settings_.initial, settings_.duration, h, table);
  }
  return integrate_dopri5(model_, settings_.initial, settings_.duration, settings_.dopri5, u);
}

Evaluation FlipProblem::evaluate(const Eigen::VectorXd& decision) const {
  const Trajectory trajectory = simulate(decision);
  return finish(basis_->energy(decision), trajectory.final_state(), trajectory.violation,
                trajectory.step_underflow);
}

}  // namespace felis
