// A problem on which the optimiser's work takes minutes, for tests of what stops it (Ctrl-C, the
// workbench's Stop): dopri5 at tolerances near round-off over T = 1000 s, with controls small
// enough that the cat stays in the domain, so that one evaluation takes a sizeable fraction of a
// second and a swarm of 400 needs minutes for one iteration or its initialisation. Shared by the
// reliability and the workbench tests.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "felis/pso.hpp"
#include "felis/session/session.hpp"

namespace felis::test {

// As `--set` values (key=value).
inline const std::vector<std::string> kSlowProblemSettings = {
    "problem.integrator=dopri5",     "problem.T=1000",
    "problem.dopri5.rtol=1e-16",     "problem.dopri5.atol=1e-20",
    "optimizer.pso.init_low=-0.001", "optimizer.pso.init_high=0.001",
    "optimizer.warm_start=false",    "optimizer.pso.particles=400"};

// A swarm at `iteration` for a session's PSO settings and `dimension` coefficients, made without
// running it: positions within ±1e-3, and made-up costs (the PSO only compares them). Continuing it
// costs one whole iteration of the problem.
inline Swarm made_up_swarm(const Session& session, int dimension, int iteration) {
  const int m = session.optimizer.pso.particles;
  Swarm swarm;
  swarm.iteration = iteration;
  swarm.seed = session.optimizer.pso.seed;
  swarm.positions.resize(dimension, m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < dimension; ++j) {
      swarm.positions(j, i) = 1e-3 * (2.0 * counter_uniform(7, 0, 0, i, j) - 1.0);
    }
  }
  swarm.velocities = 0.1 * swarm.positions;
  swarm.best_positions = swarm.positions;
  swarm.costs = Eigen::VectorXd::LinSpaced(m, 1e4, 2e4);
  swarm.best_costs = swarm.costs;
  swarm.global_best = swarm.positions.col(0);
  swarm.global_best_cost = swarm.costs[0];
  swarm.history.assign(static_cast<std::size_t>(iteration) + 1, swarm.global_best_cost);
  swarm.evaluations = static_cast<long>(iteration + 1) * m;
  return swarm;
}

}  // namespace felis::test
