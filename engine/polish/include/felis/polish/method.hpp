// The optimisation methods behind one small driver that the CLI and the workbench both call:
// "pso" (paper Sec. IV), "polish" (gradient-based, from the current controls) and "pso+polish"
// (PSO until its iterations end or the swarm stagnates, then the polish of the swarm's global best
// and of further distinct personal bests, keeping the best); "mlsl" (NLopt's MLSL with the
// exact-gradient L-BFGS, mlsl.hpp). The whole run is plain data (MethodState) advanced one unit of
// work at a time, so a saved state continues exactly and the thread count never changes a result.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "felis/polish/mlsl.hpp"
#include "felis/polish/polish.hpp"
#include "felis/problem.hpp"
#include "felis/pso.hpp"

namespace felis {

enum class Method { kPso, kPolish, kPsoPolish, kMlsl };
inline constexpr std::array<const char*, 4> kMethodNames = {"pso", "polish", "pso+polish", "mlsl"};
const char* to_string(Method method);
// One of kMethodNames; throws std::invalid_argument listing them otherwise.
Method parse_method(const std::string& name);
[[nodiscard]] inline bool uses_pso(Method m) {
  return m == Method::kPso || m == Method::kPsoPolish;
}
[[nodiscard]] inline bool uses_polish(Method m) {
  return m == Method::kPolish || m == Method::kPsoPolish;
}

// The stagnation hand-over's defaults (MethodSettings, swarm_stagnated), chosen by measurement on
// seeds 1–60 of the paper preset (bench/handover_bench.cpp, README).
inline constexpr int kDefaultHandoverWindow = 10;
inline constexpr double kDefaultHandoverRel = 0.1;
inline constexpr int kDefaultHandoverMin = 50;

struct MethodSettings {
  Method method = Method::kPsoPolish;
  PsoSettings pso;        // pso, pso+polish; pso.threads also sets the polish's threads
  PolishSettings polish;  // polish, pso+polish
  // pso+polish: polish the global best and up to candidates − 1 further personal bests, each at
  // least distinct_distance (Euclidean, in decision space) from every start already chosen.
  int candidates = 2;
  double distinct_distance = 0.5;
  // pso+polish: the stagnation hand-over (swarm_stagnated), window 0 turns it off.
  int handover_window = kDefaultHandoverWindow;
  double handover_rel = kDefaultHandoverRel;
  int handover_min = kDefaultHandoverMin;
  MlslSettings mlsl;  // mlsl; its box is mlsl_box(pso)
  bool operator==(const MethodSettings&) const = default;
};

// The stagnation hand-over of pso+polish: after iteration k ≥ min_iterations the PSO phase ends,
// and the polish takes over, once the swarm's global best J has improved by at most rel (relative)
// over the last `window` iterations: history[k − window] − history[k] <= rel·|history[k]|. A window
// of 0 never fires (the PSO phase runs every planned iteration). A pure function of the swarm's
// history, so deterministic, independent of the thread count, and the same for a resumed run.
[[nodiscard]] bool swarm_stagnated(const Swarm& swarm, int window, double rel,
                                   int min_iterations = 0);

// Throws std::invalid_argument naming the setting.
void validate(const MethodSettings& settings);

// mlsl's search box: the PSO's bound_low/bound_high where set, else its init box.
MlslBox mlsl_box(const PsoSettings& pso);

// The whole state of a run, plain data.
struct MethodState {
  Method method = Method::kPso;
  Swarm swarm;                        // pso, pso+polish; empty for polish
  int pso_target = 0;                 // the PSO phase runs until swarm.iteration reaches this
  std::vector<PolishState> polishes;  // polish: one; pso+polish: one per candidate start
  int polish_round_target = 0;        // each polish steps until converged or this many rounds
  int polished_at =
      -1;  // pso+polish: the swarm iteration the candidates were taken at (−1: not yet)
  // pso+polish: when the stagnation hand-over fires, pso_target becomes that iteration, so the
  // stored state says the PSO phase ended there.
  MlslState mlsl;  // mlsl; empty for the others

  [[nodiscard]] bool empty() const { return swarm.empty() && polishes.empty() && mlsl.empty(); }
  bool operator==(const MethodState&) const = default;
};

// The best point a state holds: the lowest J over the polishes (first wins ties) and the swarm's
// global best. source is the polish's index, or −1 for the swarm. Throws when the state is empty.
struct MethodBest {
  Eigen::VectorXd decision;
  double cost = 0.0;
  int source = -1;
};
MethodBest best_of(const MethodState& state);

// Every objective evaluation the state's run made: the swarm's, the polishes' and mlsl's.
[[nodiscard]] std::int64_t total_evaluations(const MethodState& state);

// Plans a run: `iterations` more PSO iterations (pso, pso+polish; a new swarm is initialised, with
// `start` as particle 0 when given) and a polish of up to polish.max_rounds more rounds per start
// (polish starts from `start`, which it then requires, or continues its stored point; pso+polish
// re-selects its starts after the PSO phase, or continues them when iterations is 0).
// A state made by another method is discarded, except that pso and pso+polish share the swarm.
// With iterations = 0 and no start, a run that was stopped before its plan was done (e.g. by
// Ctrl-C) keeps that plan, so it finishes exactly as the uninterrupted run would have.
// Throws std::invalid_argument on a misfit (also when a polish is planned on a problem it cannot
// polish, before any PSO work). Returns false, leaving the state as it was, when `stop` was raised
// while a new swarm was being initialised.
bool begin_run(const FlipProblem& problem, const MethodSettings& settings, MethodState& state,
               int iterations, const std::optional<Eigen::VectorXd>& start,
               const std::atomic<bool>* stop = nullptr);

// True while the state's plan has work left (PSO iterations, the choice of starts, polish rounds).
[[nodiscard]] bool has_work_left(const MethodState& state);

// Advances runs of one set of settings, keeping its worker threads from one unit to the next.
class MethodDriver {
 public:
  explicit MethodDriver(const MethodSettings& settings);  // validates; starts the workers

  [[nodiscard]] const MethodSettings& settings() const { return settings_; }
  [[nodiscard]] const Pso& pso() const { return pso_; }

  // One unit of work (one PSO iteration, the choice of the polish starts, or one round of every
  // unfinished polish, these in parallel). Returns false, doing nothing, when the run is complete,
  // or when `stop` was raised before the unit ended: the unit is then discarded whole (the state
  // is as it was), so a stopped run continues exactly.
  bool advance(const FlipProblem& problem, MethodState& state,
               const std::atomic<bool>* stop = nullptr) const;

 private:
  MethodSettings settings_;
  Pso pso_;
  Polish polish_;
};

// MethodDriver(settings).advance(problem, state): one unit with workers started for it alone.
bool advance(const FlipProblem& problem, const MethodSettings& settings, MethodState& state);

// The best J after the polish's start and each of its rounds, over every polish of the state
// (a polish that stopped earlier keeps its last value): the curve the convergence plot draws after
// the PSO's iterations. Empty when nothing was polished, or when the polish minimises the energy
// (kConstrained: its rounds hold energies, not J).
std::vector<double> polish_cost_history(const MethodState& state, PolishAlgorithm algorithm);

// begin_run, then advance until complete, calling progress (when set) after every unit.
void run_method(const FlipProblem& problem, const MethodSettings& settings, MethodState& state,
                int iterations, const std::optional<Eigen::VectorXd>& start,
                const std::function<void(const MethodState&)>& progress = {});

// The pso+polish starts from a swarm: the global best, then personal bests in order of cost
// (ties by particle index) that lie at least distinct_distance from every start chosen before.
std::vector<Eigen::VectorXd> polish_starts(const Swarm& swarm, int candidates,
                                           double distinct_distance);

}  // namespace felis
