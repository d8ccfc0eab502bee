// Particle swarm optimisation (paper Sec. IV, eqs. 10–11) as an algorithm that advances a swarm of
// plain data one iteration at a time. Deterministic by construction: the random numbers of an
// iteration are a pure function of (seed, iteration, particle, dimension), drawn before the
// evaluations, which run in parallel and are reduced in particle order. So the thread count never
// changes a result, run(n) equals n steps, and a saved and restored swarm continues exactly.
// A stop flag (e.g. raised by Ctrl-C in the CLI) is looked at between evaluations; an iteration it
// cuts short is discarded whole, so a stopped run still continues exactly.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "felis/problem.hpp"
#include "felis/thread_pool.hpp"

namespace felis {

// Largest particles × dimension accepted (each of the swarm's four matrices: 80 MB).
inline constexpr double kMaxSwarmValues = 1e7;
// Throws std::invalid_argument when a swarm of this size exceeds kMaxSwarmValues (Pso's
// initialise and step check it; a session's validation calls it so that what loads can run).
void check_swarm_size(int dimension, int particles);

// Hard limit on every position and velocity component (N·m). A million times the widest box the
// parameter table allows (±1e6), so a convergent run never meets it and stays bit-identical; a
// swarm that diverges (settings outside the stability region, e.g. ω > 1) is held here instead of
// overflowing to ∞ and NaN, so its session still loads and continues.
inline constexpr double kCoefficientLimit = 1e12;

struct PsoSettings {
  int particles = 20;        // M
  double inertia = 0.729;    // ω
  double cognitive = 1.494;  // c1
  double social = 1.494;     // c2
  double init_low = -8.0;    // initial box for every coefficient
  double init_high = 8.0;
  // Initial velocities are uniform in ±initial_velocity·(init_high − init_low). The paper gives
  // none; over seeds 1–20 of Table I, 0.1 reached a median J of 102 after 500 iterations, against
  // 158 for pagmo's 0.5 and 152 for zero.
  double initial_velocity = 0.1;
  // Optional hard bounds on positions (a particle is clamped and that velocity component zeroed)
  // and an optional clamp |V| ≤ max_velocity per component. Both off by default, as the paper.
  std::optional<double> bound_low;
  std::optional<double> bound_high;
  std::optional<double> max_velocity;
  std::uint64_t seed = 1;
  int threads = 0;  // 0: all cores

  bool operator==(const PsoSettings&) const = default;
};

// Throws std::invalid_argument naming the setting ("particles must be ≥ 1, got 0").
void validate(const PsoSettings& settings);

// True when ω, c1 and c2 lie in the region where the PSO's positions have a bounded mean and
// variance (order-1 and order-2 stability under stagnation; Poli 2009, Cleghorn and Engelbrecht
// 2014): ω < 1 and c1 + c2 < 24(1 − ω²)/(7 − 5ω). Table I's ω = 0.729, c1 = c2 = 1.494 is inside
// (2.988 < 3.35); outside, the swarm can diverge until kCoefficientLimit holds it.
[[nodiscard]] bool in_stability_region(const PsoSettings& settings);

// The whole state of a run. Column i of each matrix is particle i.
// The most iterations a swarm, and so a session, holds: its history is two numbers an iteration
// (≈ 40 MB written at the limit), which keeps every session within what a load reads (64 MiB).
inline constexpr int kMaxIterations = 1'000'000;

struct Swarm {
  int iteration = 0;               // completed iterations after the initial evaluation
  std::uint64_t seed = 1;          // the counter-based generator's key; with iteration, its state
  Eigen::MatrixXd positions;       // D × M
  Eigen::MatrixXd velocities;      // D × M
  Eigen::VectorXd costs;           // M, J at the current positions
  Eigen::MatrixXd best_positions;  // D × M, personal bests P_i
  Eigen::VectorXd best_costs;      // M
  Eigen::VectorXd global_best;     // D, P_g
  double global_best_cost = 0.0;
  std::vector<double> history;  // global best J after the initial evaluation and each iteration
  std::int64_t evaluations = 0;

  [[nodiscard]] bool empty() const { return positions.size() == 0; }
  [[nodiscard]] int particles() const { return static_cast<int>(positions.cols()); }
  [[nodiscard]] int dimension() const { return static_cast<int>(positions.rows()); }
  bool operator==(const Swarm& other) const;
};

// Uniform double in [0, 1) from a key and four counters (splitmix64 finaliser over the words).
// Used instead of std distributions, whose output is not specified across standard libraries.
double counter_uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c,
                       std::uint64_t d);

class Pso {
 public:
  explicit Pso(const PsoSettings& settings);  // validates; starts settings.threads − 1 workers

  [[nodiscard]] const PsoSettings& settings() const { return settings_; }

  // Random positions in the initial box and random velocities, evaluated: iteration 0.
  // With a warm start, particle 0 starts at that decision vector (e.g. the current knots).
  // Returns an empty swarm when `stop` was raised before every particle was evaluated.
  [[nodiscard]] Swarm initialize(const FlipProblem& problem,
                                 const std::optional<Eigen::VectorXd>& warm_start = {},
                                 const std::atomic<bool>* stop = nullptr) const;

  // One iteration of eqs. (10)–(11) and the personal/global best updates. Returns false, leaving
  // the swarm as it was, when `stop` was raised before every particle was evaluated (it is looked
  // at between batches of at most four evaluations on each thread).
  bool step(const FlipProblem& problem, Swarm& swarm,
            const std::atomic<bool>* stop = nullptr) const;
  // Exactly n calls of step().
  void run(const FlipProblem& problem, Swarm& swarm, int iterations) const;

  // Throws std::invalid_argument when the swarm does not fit the problem and these settings.
  void check_compatible(const FlipProblem& problem, const Swarm& swarm) const;
  // Throws std::invalid_argument when a swarm of these settings on this problem would hold more
  // than kMaxSwarmValues values per matrix (initialize and check_compatible check it too).
  void check_size(const FlipProblem& problem) const;

  // The workers this PSO evaluates on (settings.threads in all), for other work between steps.
  [[nodiscard]] ThreadPool& pool() const { return *pool_; }

 private:
  // J at each column of positions into costs; false when stopped before all were evaluated.
  bool evaluate(const FlipProblem& problem, const Eigen::MatrixXd& positions,
                Eigen::VectorXd& costs, const std::atomic<bool>* stop) const;

  PsoSettings settings_;
  std::shared_ptr<ThreadPool> pool_;  // shared by copies of this Pso
};

}  // namespace felis
