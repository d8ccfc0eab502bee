// The method driver: PSO, polish and pso+polish as one plan-then-advance loop over plain data.
#include "felis/polish/method.hpp"
#include "felis/checks.hpp"
#include "felis/polish/gradient.hpp"
#include "felis/thread_pool.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace felis {

namespace {

bool unfinished(const PolishState& p, int round_target) {
  return !p.converged && p.rounds < round_target;
}

// Work left in a run's plan: PSO iterations, the choice of the polish starts, or polish rounds.
bool pending(const MethodState& state) {
  if (uses_pso(state.method) && !state.swarm.empty() && state.swarm.iteration < state.pso_target) {
    return true;
  }
  if (state.method == Method::kPsoPolish && !state.swarm.empty() && state.polished_at < 0) {
    return true;
  }
  if (state.method == Method::kMlsl) {
    return !state.mlsl.empty() && state.mlsl.units < state.mlsl.unit_target;
  }
  return std::any_of(state.polishes.begin(), state.polishes.end(), [&](const PolishState& p) {
    return unfinished(p, state.polish_round_target);
  });
}

bool stop_raised(const std::atomic<bool>* stop) {
  return stop && stop->load(std::memory_order_relaxed);
}

}  // namespace

bool has_work_left(const MethodState& state) {
  return pending(state);
}

const char* to_string(Method method) {
  return kMethodNames[static_cast<std::size_t>(method)];
}

Method parse_method(const std::string& name) {
  for (std::size_t i = 0; i < kMethodNames.size(); ++i) {
    if (name == kMethodNames[i]) return static_cast<Method>(i);
  }
  throw std::invalid_argument("unknown method '" + name + "': use pso, polish, pso+polish or mlsl");
}

void validate(const MethodSettings& s) {
  validate(s.pso);
  validate(s.polish);
  validate(s.mlsl);
  require(s.candidates >= 1 && s.candidates <= 10000,
          "candidates must be in [1, 10000], got " + std::to_string(s.candidates));
  require(std::isfinite(s.distinct_distance) && s.distinct_distance >= 0.0,
          "distinct_distance must be a finite number >= 0");
  require(s.handover_window >= 0 && s.handover_window <= kMaxIterations,
          "handover_window must be in [0, " + std::to_string(kMaxIterations) + "], got " +
              std::to_string(s.handover_window));
  require_finite_nonnegative(s.handover_rel, "handover_rel");
  require(s.handover_min >= 0 && s.handover_min <= kMaxIterations,
          "handover_min must be in [0, " + std::to_string(kMaxIterations) + "], got " +
              std::to_string(s.handover_min));
}

bool swarm_stagnated(const Swarm& swarm, int window, double rel, int min_iterations) {
  if (window <= 0 || swarm.iteration < std::max(window, min_iterations) ||
      swarm.history.size() != static_cast<std::size_t>(swarm.iteration) + 1) {
    return false;
  }
  const double now = swarm.history[static_cast<std::size_t>(swarm.iteration)];
  const double before = swarm.history[static_cast<std::size_t>(swarm.iteration - window)];
  return before - now <= rel * std::abs(now);
}

MlslBox mlsl_box(const PsoSettings& pso) {
  return {pso.bound_low.value_or(pso.init_low), pso.bound_high.value_or(pso.init_high)};
}

MethodBest best_of(const MethodState& state) {
  require(!state.empty(), "the run holds no point yet");
  MethodBest best;
  if (!state.mlsl.empty()) return {state.mlsl.point, state.mlsl.cost, -1};
  if (!state.swarm.empty()) {
    best.decision = state.swarm.global_best;
    best.cost = state.swarm.global_best_cost;
    best.source = -1;
  }
  for (std::size_t k = 0; k < state.polishes.size(); ++k) {
    const PolishState& p = state.polishes[k];
    const bool better = p.feasible && (best.decision.size() == 0 || p.cost < best.cost);
    if (better || (best.decision.size() == 0 && k == 0)) {
      best.decision = p.point;
      best.cost = p.cost;
      best.source = static_cast<int>(k);
    }
  }
  return best;
}

std::int64_t total_evaluations(const MethodState& state) {
  std::int64_t total = state.swarm.evaluations + state.mlsl.evaluations;
  for (const PolishState& p : state.polishes) total += p.evaluations;
  return total;
}

std::vector<Eigen::VectorXd> polish_starts(const Swarm& swarm, int candidates,
                                           double distinct_distance) {
  require(!swarm.empty(), "the swarm is empty: initialise it first");
  std::vector<Eigen::VectorXd> starts = {swarm.global_best};
  std::vector<int> order(static_cast<std::size_t>(swarm.particles()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return swarm.best_costs[a] < swarm.best_costs[b]; });
  for (int i : order) {
    if (static_cast<int>(starts.size()) >= candidates) break;
    const Eigen::VectorXd& p = swarm.best_positions.col(i);
    const bool distinct = std::all_of(starts.begin(), starts.end(), [&](const Eigen::VectorXd& s) {
      return (s - p).norm() >= distinct_distance;
    });
    if (distinct && swarm.best_costs[i] < kInfeasibleCost) starts.push_back(p);
  }
  return starts;
}

bool begin_run(const FlipProblem& problem, const MethodSettings& settings, MethodState& state,
               int iterations, const std::optional<Eigen::VectorXd>& start,
               const std::atomic<bool>* stop) {
  validate(settings);
  require(iterations >= 0, "iterations must be >= 0, got " + std::to_string(iterations));
  require(static_cast<long long>(state.swarm.iteration) + iterations <= kMaxIterations,
          "the run would reach " +
              std::to_string(static_cast<long long>(state.swarm.iteration) + iterations) +
              " iterations, more than the " + std::to_string(kMaxIterations) + " a session keeps");
  // A problem the polish cannot take is refused now, not after the PSO phase has run.
  if (uses_polish(settings.method)) (void)make_sensitivity_workspace(problem);
  if (iterations == 0 && !start && !state.empty() && state.method == settings.method &&
      pending(state)) {
    return true;  // an interrupted run: finish its plan exactly, as if it had never stopped
  }
  if (settings.method == Method::kMlsl) {
    const MlslBox box = mlsl_box(settings.pso);
    require(box.low < box.high, "the mlsl search box [" + format_number(box.low) + ", " +
                                    format_number(box.high) +
                                    "] (optimizer.pso bound_low/high or init_low/high) is empty");
    if (start || state.method != Method::kMlsl || state.mlsl.empty()) {
      // A new run: from the given start, else the box's centre; units drawn from the PSO's seed.
      MlslState mlsl = mlsl_initialize(
          problem,
          start ? *start
                : Eigen::VectorXd::Constant(problem.dimension(), 0.5 * (box.low + box.high)),
          settings.pso.seed);
      state = MethodState{};
      state.mlsl = std::move(mlsl);
    }
    mlsl_check_compatible(problem, state.mlsl);
    state.method = Method::kMlsl;
    require(
        static_cast<long long>(state.mlsl.units) + iterations <= kMaxIterations,
        "the mlsl run would pass the " + std::to_string(kMaxIterations) + " units a session keeps");
    state.mlsl.unit_target = state.mlsl.units + iterations;
    return true;
  }
  const Pso pso(settings.pso);
  // A new swarm is initialised before the state changes, so that a stop during it changes nothing.
  const bool swarm_carries =
      !state.swarm.empty() &&
      (state.method == settings.method || (uses_pso(state.method) && uses_pso(settings.method)));
  Swarm new_swarm;
  if (uses_pso(settings.method) && !swarm_carries) {
    new_swarm = pso.initialize(problem, start, stop);
    if (new_swarm.empty()) return false;
  }
  if (!state.empty() && state.method != settings.method) {
    if (uses_pso(state.method) && uses_pso(settings.method)) {
      // pso <-> pso+polish: the swarm carries over, the polish starts are chosen anew.
      state.polishes.clear();
      state.polished_at = -1;
      state.polish_round_target = 0;
    } else {
      state = MethodState{};
    }
  }
  state.method = settings.method;
  const Polish polish(settings.polish);

  if (uses_pso(settings.method)) {
    if (state.swarm.empty()) {
      state.swarm = std::move(new_swarm);
      state.pso_target = 0;
      state.polishes.clear();
      state.polished_at = -1;
    } else {
      pso.check_compatible(problem, state.swarm);
    }
    state.pso_target = state.swarm.iteration + iterations;
  }

  if (settings.method == Method::kPolish) {
    if (start || state.polishes.empty()) {
      require(start.has_value(), "the polish needs a starting point (the current controls)");
      state.polishes = {polish.initialize(problem, *start)};
      state.polish_round_target = 0;
    }
  } else if (settings.method == Method::kPsoPolish && iterations > 0) {
    state.polishes.clear();  // new starts are chosen when the PSO phase ends
    state.polished_at = -1;
    state.polish_round_target = 0;
  }
  if (uses_polish(settings.method)) {
    int rounds = 0;
    for (PolishState& p : state.polishes) {
      polish.check_compatible(problem, p);
      rounds = std::max(rounds, p.rounds);
      p.converged = false;  // a new run polishes again: a converged point ends its round at once
    }
    state.polish_round_target = rounds + settings.polish.max_rounds;
  }
  return true;
}

MethodDriver::MethodDriver(const MethodSettings& settings)
    : settings_(settings), pso_(settings.pso), polish_(settings.polish) {
  validate(settings_);
}

bool MethodDriver::advance(const FlipProblem& problem, MethodState& state,
                           const std::atomic<bool>* stop) const {
  if (state.method == Method::kMlsl) {
    if (!pending(state)) return false;
    return mlsl_step(problem, settings_.mlsl, mlsl_box(settings_.pso), state.mlsl, stop);
  }
  if (uses_pso(state.method) && state.swarm.iteration < state.pso_target) {
    if (!pso_.step(problem, state.swarm, stop)) return false;
    if (state.method == Method::kPsoPolish &&
        swarm_stagnated(state.swarm, settings_.handover_window, settings_.handover_rel,
                        settings_.handover_min)) {
      state.pso_target = state.swarm.iteration;  // the hand-over: the PSO phase ends here
    }
    return true;
  }
  if (state.method == Method::kPsoPolish && state.polished_at < 0) {
    std::vector<PolishState> polishes;
    for (const Eigen::VectorXd& s :
         polish_starts(state.swarm, settings_.candidates, settings_.distinct_distance)) {
      if (stop_raised(stop)) return false;
      polishes.push_back(polish_.initialize(problem, s));
    }
    state.polishes = std::move(polishes);
    state.polished_at = state.swarm.iteration;
    return true;
  }
  if (!uses_polish(state.method)) return false;
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < state.polishes.size(); ++k) {
    if (unfinished(state.polishes[k], state.polish_round_target)) pending.push_back(k);
  }
  if (pending.empty()) return false;
  // Each polish is independent and deterministic: the thread that runs it cannot matter. The
  // rounds run on copies, kept only when every one of them ended.
  std::vector<PolishState> next;
  next.reserve(pending.size());
  for (std::size_t k : pending) next.push_back(state.polishes[k]);
  std::vector<std::string> errors(pending.size());
  std::vector<char> ended(pending.size(), 0);
  // At most as many at once as their scratch fits in kMaxScratchBytes (each thread takes every
  // lanes-th unit).
  const int units = static_cast<int>(pending.size());
  const int lanes = threads_within_scratch(std::min(units, pso_.pool().size()),
                                           sensitivity_workspace_bytes(problem));
  pso_.pool().parallel_for(lanes, [&](int lane) {
    for (int i = lane; i < units; i += lanes) {
      const auto k = static_cast<std::size_t>(i);
      try {
        ended[k] = polish_.step(problem, next[k], stop) ? 1 : 0;
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
    }
  });
  for (const std::string& e : errors) {
    if (!e.empty()) throw std::invalid_argument(e);
  }
  if (std::find(ended.begin(), ended.end(), 0) != ended.end()) return false;
  for (std::size_t k = 0; k < pending.size(); ++k) state.polishes[pending[k]] = std::move(next[k]);
  return true;
}

std::vector<double> polish_cost_history(const MethodState& state, PolishAlgorithm algorithm) {
  if (algorithm != PolishAlgorithm::kLbfgs) return {};
  std::size_t rounds = 0;
  for (const PolishState& p : state.polishes) rounds = std::max(rounds, p.history.size());
  std::vector<double> best(rounds, std::numeric_limits<double>::infinity());
  for (const PolishState& p : state.polishes) {
    for (std::size_t r = 0; r < rounds && !p.history.empty(); ++r) {
      best[r] = std::min(best[r], p.history[std::min(r, p.history.size() - 1)]);
    }
  }
  return best;
}

bool advance(const FlipProblem& problem, const MethodSettings& settings, MethodState& state) {
  return MethodDriver(settings).advance(problem, state);
}

void run_method(const FlipProblem& problem, const MethodSettings& settings, MethodState& state,
                int iterations, const std::optional<Eigen::VectorXd>& start,
                const std::function<void(const MethodState&)>& progress) {
  begin_run(problem, settings, state, iterations, start);
  const MethodDriver driver(settings);
  while (driver.advance(problem, state)) {
    if (progress) progress(state);
  }
}

}  // namespace felis
