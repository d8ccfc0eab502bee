// `felis optimize` for the methods of the polish library ("polish", "pso+polish"): runs or
// continues the session's MethodState and stores it back, with a report of every polish start.
#pragma once

#include <optional>
#include <string>

#include "context.hpp"
#include "felis/session.hpp"

namespace felis::app {

// Runs `iterations` more PSO iterations (pso+polish) and the polish, continuing the session's
// stored run when it has one. `threads` overrides optimizer.pso.threads (never changes a result).
// Ctrl-C stops after the current unit of work (exit code 128 + the signal); the saved session then
// finishes the run exactly with --iterations 0. Returns the text report of the polish starts.
std::string run_method_optimize(Session& session, const std::string& session_path, int iterations,
                                std::optional<int> threads, Context& context);

// The polish part of `felis optimize --json`: method, PSO J, and each start's objective (J or the
// energy), J, energy, constraint violation, rounds, evaluations and status.
Json method_summary_json(const Session& session);

}  // namespace felis::app
