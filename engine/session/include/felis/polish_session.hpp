// The optimisation methods in a session: MethodSettings from "optimizer" (method, pso, and the
// free-form "optimizer.polish" object), and the run's MethodState to and from "result" (the swarm
// and "result.polish"), so that pso+polish and polish resume from a saved session like the PSO.
#pragma once

#include <string>

#include "felis/method.hpp"
#include "felis/session.hpp"

namespace felis {

// "optimizer.polish" keys and their defaults (PolishSettings and MethodSettings):
//   algorithm "lbfgs" | "slsqp", max_evaluations, max_rounds, ftol_rel, xtol_rel, converged_rel,
//   memory, constraint_tol, candidates, distinct_distance.
// Throws SessionError naming the JSON path (e.g. "/optimizer/polish/max_rounds") and what was
// expected; an unknown key is an error too. A null object means all defaults.
MethodSettings method_settings(const Session& session, const std::string& source_name = {});
// The "optimizer.polish" object for these settings (every key, for a self-describing session).
Json polish_settings_json(const MethodSettings& settings);

// The run a session holds: its swarm (result.swarm) and its polish (result.polish). Empty when the
// session has no result. Throws SessionError when result.polish is malformed.
MethodState method_state(const Session& session, const std::string& source_name = {});
// Stores a run in the session: controls = the best point, result = its evaluation, the swarm and
// the polish state. `seconds` is added to the result's wall time so far.
void store_method_state(Session& session, const FlipProblem& problem, const MethodState& state,
                        double seconds);

// Checks optimizer.polish and result.polish of a session (validate_session calls this).
void validate_polish(const Session& session, const std::string& source_name);

Json polish_state_json(const PolishState& state);
PolishState read_polish_state(const Json& node, const std::string& path,
                              const std::string& source_name);

}  // namespace felis
