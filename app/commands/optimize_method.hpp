// `felis optimize`'s one run path: every method (pso, polish, pso+polish) goes through the method
// driver of felis_polish, continues the session's stored run, stores it back, and is reported
// through one MethodReport.
#pragma once

#include <optional>
#include <string>

#include "cli_support.hpp"
#include "context.hpp"
#include "felis/polish/report.hpp"
#include "felis/session/format.hpp"

namespace felis::app {

// What one `felis optimize` run did.
struct OptimizeRun {
  int iterations = 0;  // PSO iterations done now (fewer than asked when interrupted)
  MethodReport report;
};

// Runs `iterations` more PSO iterations (pso, pso+polish) and the polish (polish, pso+polish),
// continuing the session's stored run when it has one. `threads` overrides optimizer.pso.threads
// (never changes a result). A signal (interrupt) discards the unit of work in progress, an
// iteration or a polish round (exit code 128 + the signal); the saved session then continues
// exactly. Returns nothing when the signal came while a new swarm was initialised (the session is
// then unchanged: nothing to save).
std::optional<OptimizeRun> run_method_optimize(Session& session, const std::string& session_path,
                                               int iterations, std::optional<int> threads,
                                               const InterruptGuard& interrupt, Context& context);

// A one-line warning on stderr when ω, c1, c2 lie outside the PSO's stability region (the swarm
// may diverge until the hard limit holds it), or "".
std::string pso_stability_warning(const PsoSettings& settings);

// The report as text lines (the PSO's best and each polish start), and as the "method" object of
// `felis optimize --json`.
std::string report_text(const MethodReport& report);
Json report_json(const MethodReport& report);

}  // namespace felis::app
