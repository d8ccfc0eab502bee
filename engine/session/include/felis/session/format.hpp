// The "felis-session" JSON format: validated reading, stable writing, migrations, and the one
// JSON parser every Felis file is read with.
//
// The format, version 1 (`felis parameters` lists every scalar key with its range and unit):
//   {"format": "felis-session", "version": 1, "description": "...",
//    "model":     {"I1", "nu", "lambda"},
//    "problem":   {"T", "dt", "x0": [9], "xf": [9], "penalty", "integrator": "rk4" | "dopri5",
//                  "dopri5": {"rtol", "atol", "max_steps"}},
//    "controls":  {"basis": "spline" | "fourier", "intervals", "zero_ends", "harmonics",
//                  "knots": [[N+1] × 3] (spline, fixed zero ends included)
//                  | "coefficients": [[a0, a1, b1, …, aK, bK] × 3] (fourier)},
//    "optimizer": {"method", "iterations", "warm_start",
//                  "pso": {"particles", "inertia", "cognitive", "social", "init_low",
//                          "init_high", "initial_velocity", "bound_low", "bound_high",
//                          "max_velocity", "seed", "threads"},
//                  "polish": {"algorithm", "max_evaluations", "max_rounds", "ftol_rel",
//                             "xtol_rel", "converged_rel", "memory", "constraint_tol",
//                             "candidates", "distinct_distance", "handover_window",
//                             "handover_rel", "handover_min"}},
//    "result":    {"J", "energy", "terminal_error": [9], "xT": [9], "feasible",
//                  "run_best": {"at_controls", "J", "energy", "terminal_error": [9], "xT": [9],
//                               "feasible", "knots" | "coefficients": [[…] × 3]},
//                  "iterations", "evaluations", "seconds", "history": [...], "swarm": {...},
//                  "polish": {"method", "pso_target", "round_target", "polished_at",
//                             "runs": [{...}]}, "mlsl": {...}},
//    "ui":        {...}}
// result's J, energy, terminal_error, xT and feasible are the evaluation of the file's own
// controls under its own model and problem, always (refresh_result, session.hpp): the writer makes
// them so from the controls, whatever the caller held, and the reader makes them again, keeping a
// claim that was not true in result.stale_on_load (`felis validate` reports it; the file loads).
// run_best is the stored run's best point (swarm, polish or mlsl: what Continue goes on from)
// with its own controls and their evaluation under the same settings; at_controls says whether the
// controls are that point (false: knots edited after the run). It is written whenever the result
// holds a run, and may be absent in files written before it (2026-12-22, the same version 1: a
// key only added, read when present, recomputed either way).
// Missing keys take their defaults (Table I); unknown keys, wrong types or lengths, non-finite
// numbers, out-of-range values and repeated keys are errors naming their JSON path. Angles of x0
// and xf may be written "7pi/12", "-2pi", "5*pi/6"; they are written back as numbers. Doubles are
// written in their shortest form that reads back bit for bit; the seed is a 64-bit integer.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "felis/session/session.hpp"

namespace felis {

// Insertion-ordered JSON, so a written session reads in a stable, human order.
using Json = nlohmann::ordered_json;

// The version this build writes; older versions are migrated on load, newer ones are rejected.
inline constexpr int kSessionFormatVersion = 1;
inline constexpr const char* kSessionFormatName = "felis-session";

// Deepest nesting of arrays and objects in any JSON Felis reads. A session nests 5 deep
// (/result/swarm/positions/i/k) and the workbench's "ui" object a few levels; 64 leaves room
// while every recursive walk of a document (dump, copy, compare, search) stays far from the end of
// the stack, where 100000 levels crashed.
inline constexpr int kMaxJsonDepth = 64;

// A key as one token of a JSON pointer (RFC 6901): '~' becomes "~0" and '/' becomes "~1".
std::string json_pointer_token(std::string_view key);

// Parses JSON text as every Felis file is read. Throws SessionError(source_name, path, message):
// invalid JSON with its line and column, nesting deeper than kMaxJsonDepth with the line and
// column where it goes deeper, a number beyond a double's range with its JSON path when the rest
// parses, a key repeated in an object with its path.
Json parse_json(std::string_view text, const std::string& source_name);

// Reads and validates a session. Every error is a SessionError with the JSON path; invalid JSON
// reports line and column. source_name names the text in messages (usually the file name).
Session parse_session(std::string_view text, std::string source_name);

// Pretty JSON (2-space indent, newline at the end). Doubles are written in their shortest
// representation that reads back bit for bit.
std::string dump_session(const Session& session);
Json session_to_json(const Session& session);

// The session's "ui" object (an empty object when it has none), and back: the viewers' settings.
Json session_ui(const Session& session);
void set_session_ui(Session& session, const Json& ui);

}  // namespace felis
