// `felis optimize` for the methods of the polish library ("polish", "pso+polish"): runs or
// continues the session's MethodState and stores it back, with a report of every polish start.
#pragma once

#include <optional>
#include <string>

#include "cli_support.hpp"
#include "context.hpp"
#include "felis/session/format.hpp"

namespace felis::app {

// Runs `iterations` more PSO iterations (pso+polish) and the polish, continuing the session's
// stored run when it has one. `threads` overrides optimizer.pso.threads (never changes a result).
// A signal (interrupt) discards the unit of work in progress, an iteration or a polish round
// (exit code 128 + the signal); the saved session then finishes the run exactly with
// --iterations 0. Returns the text report of the polish starts, or nothing when the signal came
// while a new swarm was initialised (the session is then unchanged: nothing to save).
std::optional<std::string> run_method_optimize(Session& session, const std::string& session_path,
                                               int iterations, std::optional<int> threads,
                                               const InterruptGuard& interrupt, Context& context);

// A one-line warning on stderr when ω, c1, c2 lie outside the PSO's stability region (the swarm
// may diverge until the hard limit holds it), or "".
std::string pso_stability_warning(const PsoSettings& settings);

// The polish part of `felis optimize --json`: method, PSO J, and each start's objective (J or the
// energy), J, energy, constraint violation, rounds, evaluations and status.
Json method_summary_json(const Session& session);

}  // namespace felis::app
