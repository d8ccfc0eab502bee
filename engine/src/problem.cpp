// The cost J(ζ) of paper eq. (9) and its evaluation: the fast RK4 path for the optimiser and the
// general path (any integrator, full trajectory) for reports, plots and CSV.
#include "felis/problem.hpp"

#include "rk4_lanes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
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

Eigen::VectorXd paper_printed_optimum() {
  Eigen::VectorXd z(12);
  z << 1.8478, 2.0056, 6.3784, 2.2741,   // ζ1 (u1)
      -2.0944, 0.2825, -1.0456, 1.1589,  // ζ2 (u2)
      -2.3531, -0.4120, 2.3566, 1.1113;  // ζ3 (u3)
  return z;
}

TerminalGrade grade_terminal_error(double error) {
  const double size = std::abs(error);
  if (size < kOnTargetTolerance) return TerminalGrade::kOnTarget;
  if (size < kLandingTolerance) return TerminalGrade::kNear;
  return TerminalGrade::kOff;  // NaN too: no comparison holds
}

Landing landing(const Evaluation& evaluation) {
  Landing out;
  double largest = -1.0;
  bool all_within = true;
  for (int i = 0; i < kStateDim; ++i) {
    const double error = evaluation.terminal_error[i];
    if (grade_terminal_error(error) == TerminalGrade::kOff) all_within = false;
    // A non-finite error is the largest of all.
    const double size =
        std::isnan(error) ? std::numeric_limits<double>::infinity() : std::abs(error);
    if (size > largest) {
      largest = size;
      out.worst = i;
      out.worst_error = error;
    }
  }
  out.landed = evaluation.feasible() && all_within;
  return out;
}

std::string landing_text(const Landing& landing, const Evaluation& evaluation) {
  char text[160];
  if (!evaluation.feasible()) return "NOT LANDED: the motion is infeasible";
  if (landing.landed) {
    std::snprintf(text, sizeof text, "LANDED: all errors < %g (largest: %s %.3g)",
                  kLandingTolerance, kStateNames[landing.worst], landing.worst_error);
  } else {
    std::snprintf(text, sizeof text, "NOT LANDED: %s off by %.4g (>= %g)",
                  kStateNames[landing.worst], landing.worst_error, kLandingTolerance);
  }
  return text;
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
  if (static_cast<double>(n) * stages > kMaxStageTable) {
    throw std::invalid_argument("the input table would hold " + std::to_string(n) +
                                " coefficients × " + std::to_string(stages) +
                                " stage times, more than the limit of " +
                                std::to_string(static_cast<long>(kMaxStageTable)) +
                                " values: use fewer knots or a larger dt");
  }
  const double h = settings_.duration / steps_;
  stage_weights_.resize(n, stages);
  for (int j = 0; j < stages; ++j) basis_->weights(0.5 * h * j, stage_weights_.col(j).data());
}

FlipProblem::Workspace FlipProblem::make_workspace() const {
  Workspace work;
  work.stage_inputs.resize(kInputDim, 2 * steps_ + 1);
  work.lane_inputs.resize(static_cast<std::size_t>(2 * steps_ + 1) * kInputDim * kMaxLanes);
  return work;
}

std::size_t FlipProblem::workspace_bytes() const {
  return static_cast<std::size_t>(2 * steps_ + 1) * kInputDim * (1 + kMaxLanes) * sizeof(double);
}

namespace detail {
void rk4_lanes_scalar(const LaneBatch& batch, double* final_states, int* failed_after_step) {
  rk4_lanes_impl<double, 1>(batch, final_states, failed_after_step);
}
}  // namespace detail

namespace {

// Grades an infeasible candidate: finite, above every feasible cost, lower when it fails later.
double infeasible_cost(double energy, double violation_time, double duration) {
  const double energy_part = std::isfinite(energy) ? std::min(energy, kInfeasibleCost) : 0.0;
  return kInfeasibleCost * (2.0 - violation_time / duration) + energy_part;
}

}  // namespace

double ranked_feasible_cost(double cost) {
  constexpr double kLimit = kLargeFeasibleCost;
  const double below_infeasible = std::nextafter(kInfeasibleCost, 0.0);
  if (std::isnan(cost)) return below_infeasible;
  if (cost <= kLimit) return cost;
  return std::min(kLimit + (kInfeasibleCost - kLimit) * (1.0 - kLimit / cost), below_infeasible);
}

double ranked_feasible_slope(double cost) {
  constexpr double kLimit = kLargeFeasibleCost;
  if (!(cost > kLimit)) return 1.0;
  return (kInfeasibleCost - kLimit) * (kLimit / cost) / cost;
}

double FlipProblem::prepare_lane(const double* decision, int lane, int width,
                                 Workspace& work) const {
  const int n = basis_->coefficients_per_input();
  const Eigen::Map<const Eigen::MatrixXd> coefficients(decision, n, kInputDim);
  const int stages = 2 * steps_ + 1;
  work.stage_inputs.noalias() = coefficients.transpose() * stage_weights_;
  const std::size_t needed = static_cast<std::size_t>(stages) * kInputDim * width;
  if (work.lane_inputs.size() < needed) work.lane_inputs.resize(needed);
  for (int j = 0; j < stages; ++j) {
    for (int i = 0; i < kInputDim; ++i) {
      work.lane_inputs[(static_cast<std::size_t>(j) * kInputDim + i) * width + lane] =
          work.stage_inputs(i, j);
    }
  }
  return (coefficients.transpose() * basis_->gram() * coefficients).trace();
}

double FlipProblem::lane_cost(double energy, int failed_after_step, const State& x_end) const {
  const double h = settings_.duration / steps_;
  if (failed_after_step >= 0) {
    return infeasible_cost(energy, (failed_after_step + 1) * h, settings_.duration);
  }
  if (!std::isfinite(energy)) return infeasible_cost(energy, 0.0, settings_.duration);
  return ranked_feasible_cost(energy +
                              settings_.penalty * (x_end - settings_.target).squaredNorm());
}

double FlipProblem::fitness(const double* decision, Workspace& work) const {
  if (settings_.integrator != Integrator::kRk4) {
    return evaluate(Eigen::Map<const Eigen::VectorXd>(decision, dimension())).cost;
  }
  if (work.stage_inputs.cols() != 2 * steps_ + 1) work = make_workspace();
  const double energy = prepare_lane(decision, 0, 1, work);
  const detail::LaneBatch batch{&model_, settings_.initial.data(), settings_.duration / steps_,
                                steps_, work.lane_inputs.data()};
  State x_end;
  int failed = -1;
  detail::rk4_lanes_scalar(batch, x_end.data(), &failed);
  return lane_cost(energy, failed, x_end);
}

int FlipProblem::widest_lane_width() {
  return __builtin_cpu_supports("avx") ? 4 : 2;
}

void FlipProblem::fitness_batch(const double* decisions, int count, double* costs, Workspace& work,
                                int lane_width) const {
  const int d = dimension();
  if (settings_.integrator != Integrator::kRk4) {
    for (int c = 0; c < count; ++c) costs[c] = fitness(decisions + static_cast<long>(c) * d, work);
    return;
  }
  if (work.stage_inputs.cols() != 2 * steps_ + 1) work = make_workspace();
  const int widest = lane_width == 0 ? widest_lane_width() : lane_width;
  if (widest != 2 && widest != 4) throw std::invalid_argument("lane width must be 0, 2 or 4");
  if (widest == 4 && widest_lane_width() < 4) throw std::invalid_argument("this CPU has no AVX");
  const double h = settings_.duration / steps_;
  double energies[kMaxLanes];
  double finals[kStateDim * kMaxLanes];
  int failed[kMaxLanes];
  // Full AVX batches first, then SSE2 for the rest: each lane gives the same bits in either.
  for (int first = 0; first < count;) {
    const int width = count - first >= 4 && widest == 4 ? 4 : 2;
    const int lanes = std::min(width, count - first);
    // An unused lane repeats the first candidate; its result is dropped.
    for (int l = 0; l < width; ++l) {
      const int c = first + (l < lanes ? l : 0);
      energies[l] = prepare_lane(decisions + static_cast<long>(c) * d, l, width, work);
    }
    const detail::LaneBatch batch{&model_, settings_.initial.data(), h, steps_,
                                  work.lane_inputs.data()};
    if (width == 4) {
      detail::rk4_lanes_avx(batch, finals, failed);
    } else {
      detail::rk4_lanes_sse2(batch, finals, failed);
    }
    for (int l = 0; l < lanes; ++l) {
      State x_end;
      for (int i = 0; i < kStateDim; ++i) x_end[i] = finals[i * width + l];
      costs[first + l] = lane_cost(energies[l], failed[l], x_end);
    }
    first += lanes;
  }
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
    e.cost = ranked_feasible_cost(energy + settings_.penalty * e.terminal_error.squaredNorm());
  }
  return e;
}

Trajectory FlipProblem::simulate(const Eigen::VectorXd& decision,
                                 std::optional<Integrator> integrator, Samples keep) const {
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
    return integrate_rk4(model_, settings_.initial, settings_.duration, h, table, keep);
  }
  return integrate_dopri5(model_, settings_.initial, settings_.duration, settings_.dopri5, u, keep);
}

Evaluation FlipProblem::evaluate(const Eigen::VectorXd& decision) const {
  // Only x(T) counts: a dopri5 candidate in the swarm stores two samples, not up to a million.
  const Trajectory trajectory = simulate(decision, std::nullopt, Samples::kEnds);
  return finish(basis_->energy(decision), trajectory.final_state(), trajectory.violation,
                trajectory.step_underflow);
}

}  // namespace felis
