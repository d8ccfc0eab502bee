// The two sessions the kill-during-save trial alternates between: large enough (a stored swarm of
// many particles) that a save takes long enough for a kill to land inside it.
#pragma once

#include <string>

#include "felis/session/session.hpp"

namespace felis::reliability {

// variant 0 and 1 differ in every swarm value and in the description, so a file mixing the two is
// told from either.
inline Session trial_session(int variant) {
  Session session;
  session.description = variant == 0 ? "kill-during-save trial: the old version"
                                     : "kill-during-save trial: the new version";
  session.optimizer.pso.particles = 400;
  session.optimizer.pso.seed = 7;
  const FlipProblem problem = make_problem(session);
  const Pso pso = make_pso(session);
  Swarm swarm = pso.initialize(problem);
  for (int k = 0; k < variant + 1; ++k) pso.step(problem, swarm);
  RunResult result;
  result.cost = swarm.global_best_cost;
  result.history = swarm.history;
  result.iterations = swarm.iteration;
  result.evaluations = swarm.evaluations;
  result.swarm = std::move(swarm);
  session.result = std::move(result);
  return session;
}

}  // namespace felis::reliability
