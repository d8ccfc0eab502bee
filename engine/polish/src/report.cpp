// The report of a method's run (felis/polish/report.hpp).
#include "felis/polish/report.hpp"

namespace felis {

MethodReport method_report(const MethodState& state, const MethodSettings& settings) {
  MethodReport report;
  report.method = settings.method;
  report.algorithm = settings.polish.algorithm;
  if (!state.swarm.empty()) {
    report.pso_cost = state.swarm.global_best_cost;
    report.pso_iterations = state.swarm.iteration;
  }
  if (state.empty()) return report;
  if (!state.mlsl.empty()) {
    const MlslState& m = state.mlsl;
    report.mlsl = MethodReport::Mlsl{m.units,       m.history.front(),      m.cost,
                                     m.evaluations, m.gradient_evaluations, m.status};
  }
  const int best = best_of(state).source;
  for (std::size_t k = 0; k < state.polishes.size(); ++k) {
    const PolishState& p = state.polishes[k];
    MethodReport::Start start;
    start.from = state.method == Method::kPolish ? "the controls"
                 : k == 0                        ? "the global best"
                                                 : "a personal best";
    start.objective = settings.polish.algorithm == PolishAlgorithm::kLbfgs ? "J" : "energy";
    start.start_objective = p.history.empty() ? p.objective : p.history.front();
    start.final_objective = p.objective;
    start.cost = p.cost;
    start.energy = p.energy;
    start.constraint_violation = p.constraint_violation;
    start.rounds = p.rounds;
    start.evaluations = p.evaluations;
    start.status = p.status;
    start.best = static_cast<int>(k) == best;
    report.starts.push_back(std::move(start));
  }
  return report;
}

}  // namespace felis
