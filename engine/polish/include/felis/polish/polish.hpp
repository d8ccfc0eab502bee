// The gradient-based polish (NLopt, with the exact gradients of gradient.hpp): L-BFGS on the
// paper's soft-penalty cost J, or SLSQP on the hard-constraint problem "minimise ∫u·u dt subject to
// x(T) = x_f". Like the PSO it advances plain data (PolishState) by steps: one step is one NLopt
// run (a "round") from the state's current point, so run(n) equals n steps and a saved state
// continues exactly. NLopt's algorithms used here are deterministic.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "felis/problem.hpp"

namespace felis {

enum class PolishAlgorithm {
  kLbfgs,       // "lbfgs": minimise J (eq. 9) with NLopt's LD_LBFGS
  kConstrained  // "slsqp": minimise the energy s.t. x(T) = x_f (9 equalities), NLopt's LD_SLSQP
};
const char* to_string(PolishAlgorithm algorithm);
// "lbfgs" / "slsqp" (also "constrained", and NLopt's "LD_LBFGS" / "LD_SLSQP"); throws
// std::invalid_argument naming the accepted names.
PolishAlgorithm parse_polish_algorithm(const std::string& name);

struct PolishSettings {
  PolishAlgorithm algorithm = PolishAlgorithm::kLbfgs;
  int max_evaluations = 300;  // per round: objective (and gradient) evaluations of one NLopt run
  int max_rounds = 6;         // run_to_convergence() stops after this many rounds
  double ftol_rel = 1e-12;    // NLopt's relative tolerance on the objective, within a round
  double xtol_rel = 1e-10;    // NLopt's relative tolerance on the decision vector, within a round
  // A round that lowers the objective by less than this (relative) marks the state converged.
  double converged_rel = 1e-10;
  // L-BFGS: stored corrections. At least D makes it a full quasi-Newton method: on the paper
  // preset (D = 12) 30 needs ~120 evaluations where 12 needs ~330.
  int memory = 30;
  double constraint_tol = 1e-10;  // SLSQP: tolerance on each |x_i(T) − x_f,i|
  bool operator==(const PolishSettings&) const = default;
};

// Throws std::invalid_argument naming the setting ("max_evaluations must be >= 1, got 0").
void validate(const PolishSettings& settings);

// The whole state of a polish, plain data.
struct PolishState {
  Eigen::VectorXd point;              // the current decision vector
  double objective = 0.0;             // at point: J (lbfgs) or the energy (slsqp)
  double cost = 0.0;                  // J at point (eq. 9, the soft-penalty cost), both algorithms
  double energy = 0.0;                // ∫u·u dt at point
  double constraint_violation = 0.0;  // max_i |x_i(T) − x_f,i| at point
  bool feasible = false;              // point stays inside the model's domain
  int rounds = 0;                     // completed NLopt runs
  std::int64_t evaluations = 0;       // simulations with sensitivities, over all rounds
  bool converged = false;             // the last round improved by less than converged_rel
  std::string status;                 // NLopt's result of the last round, e.g. "ftol_rel reached"
  std::vector<double> history;        // objective at the start and after each round

  [[nodiscard]] bool empty() const { return point.size() == 0; }
  bool operator==(const PolishState&) const = default;
};

class Polish {
 public:
  explicit Polish(const PolishSettings& settings);  // validates

  [[nodiscard]] const PolishSettings& settings() const { return settings_; }

  // Evaluates the starting point: round 0. Throws std::invalid_argument when the problem is not
  // RK4 (the gradients are exact for the RK4 discretisation) or the start has the wrong size.
  [[nodiscard]] PolishState initialize(const FlipProblem& problem,
                                       const Eigen::VectorXd& start) const;

  // One round: one NLopt run of at most max_evaluations from state.point. Never raises the
  // objective of a feasible point (lbfgs), and never leaves the domain. Returns false, leaving the
  // state as it was, when `stop` was raised during the round (it is looked at before every
  // evaluation, and ends the NLopt run with nlopt_force_stop).
  bool step(const FlipProblem& problem, PolishState& state,
            const std::atomic<bool>* stop = nullptr) const;
  // Exactly n calls of step().
  void run(const FlipProblem& problem, PolishState& state, int rounds) const;
  // Steps until converged or max_rounds rounds in total; returns the number of steps taken.
  int run_to_convergence(const FlipProblem& problem, PolishState& state) const;

  // Throws std::invalid_argument when the state does not fit the problem.
  void check_compatible(const FlipProblem& problem, const PolishState& state) const;

 private:
  void refresh(const FlipProblem& problem, PolishState& state) const;

  PolishSettings settings_;
};

}  // namespace felis
