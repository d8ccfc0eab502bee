// "mlsl": NLopt's multi-level single-linkage global search (G_MLSL_LDS: Sobol low-discrepancy
// samples over a box, local searches from the promising ones) with NLopt's L-BFGS on the exact
// gradient of J (gradient.hpp) as its local optimiser. Chosen over CRS2, ISRES, StoGO and DIRECT
// by bench/global_bench (README). Like the PSO and the polish it advances plain data (MlslState)
// one unit at a time: a unit is one whole NLopt MLSL run of max_evaluations evaluations, in
// coordinates permuted and reflected by a map drawn from (seed, unit), so each unit samples the
// box anew; it starts from the best point so far (and runs MLSL again, in a new frame, when a
// local search failed and ended NLopt's run early). A unit runs on one thread and is deterministic,
// so a saved state continues exactly and the thread count never changes a result.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "felis/problem.hpp"

namespace felis {

struct MlslSettings {
  // Per unit: J evaluations of one MLSL run, local searches included (NLopt may pass it by one).
  int max_evaluations = 500;
  int samples = 0;                  // Sobol samples per MLSL iteration; 0: NLopt's default (4)
  int local_max_evaluations = 300;  // per local search
  double local_ftol_rel = 1e-12;    // the local L-BFGS's relative tolerance on J
  double local_xtol_rel = 1e-10;    // the local L-BFGS's relative tolerance on the decision vector
  int memory = 30;                  // the local L-BFGS's stored corrections
  // Units `felis optimize` runs when --iterations is not given (optimizer.iterations is the PSO's).
  int units = 2;
  bool operator==(const MlslSettings&) const = default;
};

// Throws std::invalid_argument naming the setting.
void validate(const MlslSettings& settings);

// The search box [low, high]^D (the PSO's bound_low/bound_high when set, else its init box).
struct MlslBox {
  double low = -8.0;
  double high = 8.0;
};

struct MlslState {
  std::uint64_t seed = 1;
  int units = 0;          // completed MLSL runs
  int unit_target = 0;    // the plan: run until units reaches this
  Eigen::VectorXd point;  // the best feasible point seen (or the start)
  double cost = 0.0;      // J at point
  bool feasible = false;
  std::int64_t evaluations = 0;           // J evaluations, gradient ones included
  std::int64_t gradient_evaluations = 0;  // of them, J with ∂J/∂c (the local searches)
  std::string status;                     // NLopt's result of the last unit
  std::vector<double> history;            // J at the start and after each unit

  [[nodiscard]] bool empty() const { return point.size() == 0; }
  bool operator==(const MlslState&) const = default;
};

// A new state at `start` (evaluated): the seed is kept for every unit. Throws for a non-RK4
// problem or a start of the wrong size.
MlslState mlsl_initialize(const FlipProblem& problem, const Eigen::VectorXd& start,
                          std::uint64_t seed);
// Throws std::invalid_argument when the state does not fit the problem.
void mlsl_check_compatible(const FlipProblem& problem, const MlslState& state);
// One unit: one MLSL run. Returns false, leaving the state as it was, when `stop` was raised during
// it (nlopt_force_stop ends the run; the unit is discarded whole).
bool mlsl_step(const FlipProblem& problem, const MlslSettings& settings, const MlslBox& box,
               MlslState& state, const std::atomic<bool>* stop = nullptr);

}  // namespace felis
