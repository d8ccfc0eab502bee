// What a run of a method holds, as one report: the PSO's best and each polish start with where it
// began, what it minimised and how it ended. The CLI's text summary, `optimize --json` and the
// workbench's Run tab all read it, so the three never disagree.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "felis/polish/method.hpp"

namespace felis {

struct MethodReport {
  struct Start {
    std::string from;       // "the controls", "the global best" or "a personal best"
    std::string objective;  // what the polish minimised: "J" (lbfgs) or "energy" (slsqp)
    double start_objective = 0.0;
    double final_objective = 0.0;
    double cost = 0.0;  // J at the polished point
    double energy = 0.0;
    double constraint_violation = 0.0;  // max_i |x_i(T) − x_f,i|
    int rounds = 0;
    std::int64_t evaluations = 0;
    std::string status;  // NLopt's result of the last round
    bool best = false;   // the run's best point is this start's
  };
  Method method = Method::kPso;
  PolishAlgorithm algorithm = PolishAlgorithm::kLbfgs;
  std::optional<double> pso_cost;  // the swarm's global best J, when the run has a swarm
  int pso_iterations = 0;
  std::vector<Start> starts;
  struct Mlsl {
    int units = 0;
    double start_cost = 0.0;  // J at the run's start
    double cost = 0.0;        // the best J found
    std::int64_t evaluations = 0;
    std::int64_t gradient_evaluations = 0;
    std::string status;  // NLopt's result of the last unit
  };
  std::optional<Mlsl> mlsl;  // mlsl's run
};

// The report of a run made with these settings (an empty state gives an empty report).
MethodReport method_report(const MethodState& state, const MethodSettings& settings);

}  // namespace felis
