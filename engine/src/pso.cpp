// Particle swarm optimisation, paper eqs. (10)–(11), deterministic for any thread count.
#include "felis/pso.hpp"
#include "felis/checks.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

namespace felis {

namespace {

// Streams of the counter-based generator: one per use, so no two draws share counters.
enum Stream : std::uint64_t { kInitPosition = 1, kInitVelocity = 2, kCognitive = 3, kSocial = 4 };

std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

// A swarm keeps four D × M matrices: refuse sizes that would need gigabytes.
void check_swarm_size(int dimension, int particles) {
  const double values = static_cast<double>(dimension) * particles;
  require(values <= kMaxSwarmValues,
          "a swarm of " + std::to_string(particles) + " particles in " + std::to_string(dimension) +
              " dimensions holds " + format_number(values) +
              " values per matrix, more than the limit of " + format_number(kMaxSwarmValues));
}

namespace {

// A velocity component past kCoefficientLimit is held at it; NaN (∞ − ∞, possible only with
// huge coefficients ω, c1, c2 outside the parameter table's ranges) becomes 0. Never changes a
// velocity within the limit, so a convergent run is untouched.
double held_velocity(double v) {
  if (std::abs(v) <= kCoefficientLimit) return v;
  return std::isnan(v) ? 0.0 : std::copysign(kCoefficientLimit, v);
}

// Candidates one thread evaluates between two looks at the stop flag: one AVX batch for RK4, one
// candidate for the adaptive integrator (whose single evaluation can take long).
int stop_batch(const FlipProblem& problem) {
  return problem.settings().integrator == Integrator::kRk4 ? 4 : 1;
}

}  // namespace

bool in_stability_region(const PsoSettings& s) {
  const double omega = s.inertia;
  const double pull = s.cognitive + s.social;
  return omega < 1.0 && pull < 24.0 * (1.0 - omega * omega) / (7.0 - 5.0 * omega);
}

double counter_uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c,
                       std::uint64_t d) {
  constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;
  std::uint64_t z = mix64(seed + kGolden);
  z = mix64(z ^ (a + 1 * kGolden));
  z = mix64(z ^ (b + 2 * kGolden));
  z = mix64(z ^ (c + 3 * kGolden));
  z = mix64(z ^ (d + 4 * kGolden));
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

void validate(const PsoSettings& s) {
  require(s.particles >= 1, "particles must be >= 1, got " + std::to_string(s.particles));
  require(s.particles <= 100000, "particles must be <= 100000, got " + std::to_string(s.particles));
  require_finite_nonnegative(s.inertia, "inertia (omega)");
  require_finite_nonnegative(s.cognitive, "cognitive (c1)");
  require_finite_nonnegative(s.social, "social (c2)");
  require(std::isfinite(s.init_low) && std::isfinite(s.init_high) && s.init_low < s.init_high,
          "initial box must have finite init_low < init_high, got [" + format_number(s.init_low) +
              ", " + format_number(s.init_high) + "]");
  require(std::abs(s.init_low) <= kCoefficientLimit && std::abs(s.init_high) <= kCoefficientLimit,
          "initial box must lie within +-" + format_number(kCoefficientLimit) + ", got [" +
              format_number(s.init_low) + ", " + format_number(s.init_high) + "]");
  require_finite_nonnegative(s.initial_velocity, "initial_velocity");
  if (s.bound_low || s.bound_high) {
    require(s.bound_low.has_value() && s.bound_high.has_value(),
            "bounds need both bound_low and bound_high");
    require(
        std::isfinite(*s.bound_low) && std::isfinite(*s.bound_high) && *s.bound_low < *s.bound_high,
        "bounds must have finite bound_low < bound_high, got [" + format_number(*s.bound_low) +
            ", " + format_number(*s.bound_high) + "]");
  }
  if (s.max_velocity) {
    require(std::isfinite(*s.max_velocity) && *s.max_velocity > 0.0,
            "max_velocity must be a finite number > 0, got " + format_number(*s.max_velocity));
  }
  require(s.threads >= 0 && s.threads <= 1024,
          "threads must be in [0, 1024] (0: all cores), got " + std::to_string(s.threads));
}

bool Swarm::operator==(const Swarm& o) const {
  return iteration == o.iteration && seed == o.seed && positions == o.positions &&
         velocities == o.velocities && costs == o.costs && best_positions == o.best_positions &&
         best_costs == o.best_costs && global_best == o.global_best &&
         global_best_cost == o.global_best_cost && history == o.history &&
         evaluations == o.evaluations;
}

Pso::Pso(const PsoSettings& settings) : settings_(settings) {
  validate(settings_);
  pool_ = std::make_shared<ThreadPool>(settings_.threads);
}

void Pso::check_size(const FlipProblem& problem) const {
  check_swarm_size(problem.dimension(), settings_.particles);
}

void Pso::check_compatible(const FlipProblem& problem, const Swarm& swarm) const {
  const int d = problem.dimension();
  check_swarm_size(d, settings_.particles);
  const int m = swarm.particles();
  require(!swarm.empty(), "the swarm is empty: initialise it first");
  require(swarm.dimension() == d, "the swarm has dimension " + std::to_string(swarm.dimension()) +
                                      ", the problem needs " + std::to_string(d));
  require(m == settings_.particles, "the swarm has " + std::to_string(m) +
                                        " particles, the settings ask for " +
                                        std::to_string(settings_.particles));
  require(swarm.velocities.rows() == d && swarm.velocities.cols() == m &&
              swarm.best_positions.rows() == d && swarm.best_positions.cols() == m &&
              swarm.costs.size() == m && swarm.best_costs.size() == m &&
              swarm.global_best.size() == d,
          "the swarm's arrays do not agree in size");
  require(swarm.iteration >= 0, "the swarm's iteration is negative");
}

bool Pso::evaluate(const FlipProblem& problem, const Eigen::MatrixXd& positions,
                   Eigen::VectorXd& costs, const std::atomic<bool>* stop) const {
  // Each thread takes one contiguous, even-sized share of the swarm through the SIMD batch path,
  // in batches of stop_batch() candidates (each lane gives the same bits in any batch).
  const auto m = static_cast<int>(positions.cols());
  const auto d = static_cast<int>(positions.rows());
  const int threads = threads_within_scratch(std::max(1, std::min(pool_->size(), (m + 1) / 2)),
                                             problem.workspace_bytes());
  const int share = ((m + threads - 1) / threads + 1) / 2 * 2;
  const int batch = stop_batch(problem);
  std::atomic<bool> stopped{false};
  pool_->parallel_for(threads, [&](int t) {
    const int first = std::min(m, t * share);
    const int count = std::min(m, first + share) - first;
    if (count == 0) return;
    FlipProblem::Workspace work = problem.make_workspace();
    for (int done = 0; done < count; done += batch) {
      if (stop && stop->load(std::memory_order_relaxed)) {
        stopped.store(true, std::memory_order_relaxed);
        return;
      }
      const int begin = first + done;
      problem.fitness_batch(positions.data() + static_cast<long>(begin) * d,
                            std::min(batch, count - done), costs.data() + begin, work);
    }
  });
  return !stopped.load(std::memory_order_relaxed);
}

Swarm Pso::initialize(const FlipProblem& problem, const std::optional<Eigen::VectorXd>& warm_start,
                      const std::atomic<bool>* stop) const {
  const int d = problem.dimension();
  const int m = settings_.particles;
  check_swarm_size(d, m);
  Swarm swarm;
  swarm.seed = settings_.seed;
  swarm.positions.resize(d, m);
  swarm.velocities.resize(d, m);
  swarm.costs.resize(m);
  const double width = settings_.init_high - settings_.init_low;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < d; ++j) {
      const double r = counter_uniform(swarm.seed, kInitPosition, 0, i, j);
      const double v = counter_uniform(swarm.seed, kInitVelocity, 0, i, j);
      swarm.positions(j, i) = settings_.init_low + width * r;
      swarm.velocities(j, i) = held_velocity((2.0 * v - 1.0) * settings_.initial_velocity * width);
    }
  }
  if (warm_start) {
    require(warm_start->size() == d, "warm start has " + std::to_string(warm_start->size()) +
                                         " values, the problem needs " + std::to_string(d));
    swarm.positions.col(0) = *warm_start;
  }
  if (settings_.bound_low) {
    swarm.positions =
        swarm.positions.cwiseMax(*settings_.bound_low).cwiseMin(*settings_.bound_high);
  }
  swarm.positions = swarm.positions.cwiseMax(-kCoefficientLimit).cwiseMin(kCoefficientLimit);
  if (!evaluate(problem, swarm.positions, swarm.costs, stop)) return Swarm{};
  swarm.evaluations += m;
  swarm.best_positions = swarm.positions;
  swarm.best_costs = swarm.costs;
  Eigen::Index best = 0;
  swarm.best_costs.minCoeff(&best);  // first index among equals
  swarm.global_best = swarm.best_positions.col(best);
  swarm.global_best_cost = swarm.best_costs[best];
  swarm.history.assign(1, swarm.global_best_cost);
  return swarm;
}

bool Pso::step(const FlipProblem& problem, Swarm& swarm, const std::atomic<bool>* stop) const {
  check_compatible(problem, swarm);
  if (stop && stop->load(std::memory_order_relaxed)) return false;
  const int d = swarm.dimension();
  const int m = swarm.particles();
  const auto iteration = static_cast<std::uint64_t>(swarm.iteration + 1);
  // The new positions and velocities are kept apart until every particle is evaluated, so that a
  // stop leaves the swarm as it was.
  Eigen::MatrixXd positions(d, m);
  Eigen::MatrixXd velocities(d, m);
  // Eqs. (10)–(11), with the global best of the previous iteration (synchronous update).
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < d; ++j) {
      const double r1 = counter_uniform(swarm.seed, kCognitive, iteration, i, j);
      const double r2 = counter_uniform(swarm.seed, kSocial, iteration, i, j);
      const double x = swarm.positions(j, i);
      double v = settings_.inertia * swarm.velocities(j, i) +
                 settings_.cognitive * r1 * (swarm.best_positions(j, i) - x) +
                 settings_.social * r2 * (swarm.global_best[j] - x);
      if (settings_.max_velocity)
        v = std::clamp(v, -*settings_.max_velocity, *settings_.max_velocity);
      v = held_velocity(v);
      double x_new = x + v;
      if (settings_.bound_low) {
        if (x_new < *settings_.bound_low || x_new > *settings_.bound_high) {
          x_new = std::clamp(x_new, *settings_.bound_low, *settings_.bound_high);
          v = 0.0;
        }
      }
      // The hard limit acts as a bound: the particle stops there.
      if (std::abs(x_new) > kCoefficientLimit) {
        x_new = std::clamp(x_new, -kCoefficientLimit, kCoefficientLimit);
        v = 0.0;
      }
      velocities(j, i) = v;
      positions(j, i) = x_new;
    }
  }
  Eigen::VectorXd costs(m);
  if (!evaluate(problem, positions, costs, stop)) return false;
  swarm.positions = std::move(positions);
  swarm.velocities = std::move(velocities);
  swarm.costs = std::move(costs);
  swarm.evaluations += m;
  for (int i = 0; i < m; ++i) {
    if (swarm.costs[i] < swarm.best_costs[i]) {
      swarm.best_costs[i] = swarm.costs[i];
      swarm.best_positions.col(i) = swarm.positions.col(i);
    }
  }
  for (int i = 0; i < m; ++i) {
    if (swarm.best_costs[i] < swarm.global_best_cost) {
      swarm.global_best_cost = swarm.best_costs[i];
      swarm.global_best = swarm.best_positions.col(i);
    }
  }
  swarm.iteration += 1;
  swarm.history.push_back(swarm.global_best_cost);
  return true;
}

void Pso::run(const FlipProblem& problem, Swarm& swarm, int iterations) const {
  require(iterations >= 0, "iterations must be >= 0, got " + std::to_string(iterations));
  for (int k = 0; k < iterations; ++k) step(problem, swarm);
}

}  // namespace felis
