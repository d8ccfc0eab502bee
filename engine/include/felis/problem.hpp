// The flip as an optimisation problem (paper eq. 9): J(ζ) = ∫u·u dt + τ‖x(T) − x_f‖², with the
// controls given by a ControlBasis and x(T) from the integrator. fitness() is the optimiser's hot
// path: RK4 with inputs precomputed at every stage time, no allocation.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "felis/controls.hpp"
#include "felis/integrate.hpp"
#include "felis/model.hpp"

namespace felis {

// The paper's Table I: x0 = [7π/12, 0…], intended target x_f = [5π/6, −2π, −2π, 0, π, 0, 0, 0, 0].
State paper_initial_state();
State paper_target_state();          // the intended target (MODEL.md, inconsistency 1)
State paper_printed_target_state();  // as printed in Table I: π on χ1
// The paper's printed optimum ζ1, ζ2, ζ3 (Sec. V.A) without their fixed zero ends: the 12 free
// values of the spline with N = 5 and zero ends (MODEL.md, inconsistency 2).
Eigen::VectorXd paper_printed_optimum();

struct ProblemSettings {
  double duration = 2.5;  // T [s]
  double dt = 0.05;       // ΔT, the RK4 step [s]
  State initial = paper_initial_state();
  State target = paper_target_state();
  double penalty = 194.85;  // τ
  Integrator integrator = Integrator::kRk4;
  Dopri5Settings dopri5;
};

// Throws std::invalid_argument naming the field (duration, dt, initial[3], penalty, …).
void validate(const ProblemSettings& settings);

// A candidate that leaves the domain costs kInfeasibleCost·(2 − t_v/T) + min(energy,
// kInfeasibleCost): finite, at least kInfeasibleCost, and smaller the later the violation happens.
inline constexpr double kInfeasibleCost = 1e10;

// The cost of a feasible candidate, ranked below every infeasible one by construction. J = energy
// + τ‖x(T) − x_f‖² has no a-priori bound (the terminal error grows with the torques, which the
// PSO does not bound), so a J above kLargeFeasibleCost is compressed, strictly increasing, into
// [kLargeFeasibleCost, kInfeasibleCost):
//   ranked(J) = J                                   for J ≤ S = kLargeFeasibleCost,
//   ranked(J) = S + (kInfeasibleCost − S)(1 − S/J)   for J > S, below kInfeasibleCost for every
//               finite J, and +∞ (an overflow) or NaN is ranked just below kInfeasibleCost.
// An infeasible cost is ≥ kInfeasibleCost (t_v ≤ T, the energy part ≥ 0), so it ranks above every
// feasible one, whatever the penalty, the target or the torques. Costs up to 1e9 (the paper's
// 64.81, every preset) are J exactly.
inline constexpr double kLargeFeasibleCost = 1e9;
double ranked_feasible_cost(double cost);
// d ranked / dJ, for the polish's gradient: 1 up to kLargeFeasibleCost, then (K − S)·S/J².
double ranked_feasible_slope(double cost);

// Largest table of inputs at the stage times (coefficients per input × (2·steps + 1)): 160 MB.
inline constexpr double kMaxStageTable = 2e7;

struct Evaluation {
  double cost = 0.0;                     // J
  double energy = 0.0;                   // ∫u·u dt
  State final_state = State::Zero();     // x(T), or the last state before a violation
  State terminal_error = State::Zero();  // x(T) − x_f
  std::optional<DomainViolation> violation;
  bool step_underflow = false;
  [[nodiscard]] bool feasible() const { return !violation && !step_underflow; }
};

// [landing] "Landed", the one definition every reader uses (the workbench's and the dashboard's
// verdict, the colours of their terminal table, `felis simulate`, the README): the motion is
// feasible and every one of the nine components of x(T) − x_f — the error the cost's
// τ‖x(T) − x_f‖² penalises, unwrapped as the cost takes it (θ must turn by −2π, χ2 must reach +π:
// χ2 = −π or 3π is as far off as the cost says) — is below kLandingTolerance. All nine, because
// the cost weighs them alike (angles in rad, rates in rad/s) and a pose reached with the joints
// still turning, or a twist half a turn short, is not the target: a verdict on fewer components
// could say LANDED beside a component the table marks off target. 0.15 (8.6° for an angle) sits
// above the largest error of the Table I optimum (0.068 rad on ψ, J = 34.48) and far below what
// a wrong half turn leaves (π).
inline constexpr double kLandingTolerance = 0.15;
// Below this a component is on target (the table's green); from it to kLandingTolerance it is
// near (amber); from kLandingTolerance on it is off (red) and the motion has not landed.
inline constexpr double kOnTargetTolerance = 0.05;

enum class TerminalGrade { kOnTarget, kNear, kOff };
// The grade of one component of x(T) − x_f by |error| (not finite: off).
TerminalGrade grade_terminal_error(double error);

struct Landing {
  bool landed = false;     // feasible, and every component below kLandingTolerance
  int worst = 0;           // the component with the largest |x(T) − x_f| (the first of equals)
  double worst_error = 0;  // its x(T) − x_f, signed
};
Landing landing(const Evaluation& evaluation);
// The verdict in words (radians, the states' short names; "errors" are the components of
// x(T) − x_f), as `felis simulate` prints it: "LANDED: all errors < 0.15 (largest: psi -0.0682)",
// "NOT LANDED: chi2 off by -6.166 (>= 0.15)", "NOT LANDED: the motion is infeasible".
std::string landing_text(const Landing& landing, const Evaluation& evaluation);

class FlipProblem {
 public:
  // Scratch space for fitness(); one per thread.
  struct Workspace {
    Eigen::MatrixXd stage_inputs;     // 3 × (2·steps + 1), one candidate
    std::vector<double> lane_inputs;  // the same for up to kMaxLanes candidates, interleaved
  };
  static constexpr int kMaxLanes = 4;
  // What one Workspace holds for this problem's steps (both tables, in bytes).
  [[nodiscard]] std::size_t workspace_bytes() const;

  FlipProblem(const ModelParams& model, const ProblemSettings& settings,
              std::shared_ptr<const ControlBasis> basis);

  [[nodiscard]] int dimension() const { return basis_->dimension(); }
  [[nodiscard]] const ModelParams& model() const { return model_; }
  [[nodiscard]] const ProblemSettings& settings() const { return settings_; }
  [[nodiscard]] const ControlBasis& basis() const { return *basis_; }
  [[nodiscard]] std::shared_ptr<const ControlBasis> basis_ptr() const { return basis_; }
  [[nodiscard]] int steps() const { return steps_; }

  [[nodiscard]] Workspace make_workspace() const;

  // J for a decision vector of size dimension(); kInfeasibleCost-graded when the domain is left.
  [[nodiscard]] double fitness(const double* decision, Workspace& work) const;
  [[nodiscard]] double fitness(const Eigen::VectorXd& decision) const;

  // J for `count` decision vectors stored one after another (dimension() × count, column-major),
  // into costs[0 … count−1]. Runs 4 (AVX) or 2 (SSE2) candidates per SIMD lane set; each cost is
  // bit for bit what fitness() gives for that column. lane_width 0 picks the widest the CPU has;
  // 2 forces SSE2 and 4 AVX (std::invalid_argument when the CPU lacks it).
  void fitness_batch(const double* decisions, int count, double* costs, Workspace& work,
                     int lane_width = 0) const;
  [[nodiscard]] static int widest_lane_width();

  // The full report: J, energy, x(T), error per component, violation.
  [[nodiscard]] Evaluation evaluate(const Eigen::VectorXd& decision) const;

  // Samples of the motion for plots and CSV, with the problem's integrator unless one is given;
  // Samples::kEnds keeps x(0) and the last state only (what evaluate() needs).
  [[nodiscard]] Trajectory simulate(const Eigen::VectorXd& decision,
                                    std::optional<Integrator> integrator = std::nullopt,
                                    Samples keep = Samples::kEvery) const;

  // u at the RK4 stage times t = j·dt/2, j = 0 … 2·steps: row j = W.row(j) · C.
  [[nodiscard]] const Eigen::MatrixXd& stage_weights() const { return stage_weights_; }

 private:
  // Fills lane `lane` of work.lane_inputs (width lanes) and returns the candidate's energy.
  double prepare_lane(const double* decision, int lane, int width, Workspace& work) const;
  [[nodiscard]] double lane_cost(double energy, int failed_after_step, const State& x_end) const;
  [[nodiscard]] Evaluation finish(double energy, const State& x_end,
                                  const std::optional<DomainViolation>& violation,
                                  bool underflow) const;

  ModelParams model_;
  ProblemSettings settings_;
  std::shared_ptr<const ControlBasis> basis_;
  int steps_ = 0;
  Eigen::MatrixXd stage_weights_;  // (2·steps + 1) × coefficients_per_input
};

}  // namespace felis
