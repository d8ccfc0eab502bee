// A Felis session: everything needed to reproduce a planning run (model, problem, controls,
// optimiser settings) and its result, with the JSON format "felis-session" that stores it.
// Links the engine and nlohmann_json; knows nothing of screens.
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
//                  "polish": {...}},
//    "result":    {"J", "energy", "terminal_error": [9], "xT": [9], "feasible", "iterations",
//                  "evaluations", "seconds", "history": [...], "swarm": {...}, "polish": {...}},
//    "ui":        {...}}
// Missing keys take their defaults (Table I); unknown keys, wrong types or lengths, non-finite
// numbers, out-of-range values and repeated keys are errors naming their JSON path. Angles of x0
// and xf may be written "7pi/12", "-2pi", "5*pi/6"; they are written back as numbers. Doubles are
// written in their shortest form that reads back bit for bit; the seed is a 64-bit integer.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "felis/controls.hpp"
#include "felis/io/error.hpp"
#include "felis/io/files.hpp"
#include "felis/model.hpp"
#include "felis/problem.hpp"
#include "felis/pso.hpp"

namespace felis {

// Insertion-ordered JSON, so a written session reads in a stable, human order.
using Json = nlohmann::ordered_json;

// The version this build writes; older versions are migrated on load, newer ones are rejected.
inline constexpr int kSessionFormatVersion = 1;
inline constexpr const char* kSessionFormatName = "felis-session";

// The control parametrisation and its current coefficients.
struct ControlsConfig {
  BasisKind basis = BasisKind::kSpline;
  int intervals = 5;      // N, spline only: N + 1 uniform knots
  bool zero_ends = true;  // spline only: first and last knot values fixed at 0 (the paper)
  int harmonics = 2;      // K, Fourier only
  // Per input u1, u2, u3. Spline: all N + 1 knot values ζ_0..ζ_N, fixed ends included, as the
  // paper prints ζ1..ζ3. Fourier: [a_0, a_1, b_1, …, a_K, b_K].
  std::array<std::vector<double>, kInputDim> coefficients;

  // Number of values per input the current basis expects (N + 1 or 2K + 1).
  [[nodiscard]] int values_per_input() const;
};

struct OptimizerConfig {
  // "pso", "polish" or "pso+polish" (the methods known to this build: optimizer_methods()).
  std::string method = "pso";
  int iterations = 500;     // iterations one `felis optimize` runs (continuing a swarm: more)
  bool warm_start = false;  // particle 0 starts at the session's current controls
  PsoSettings pso;
  // Settings of the gradient-based polish: kept verbatim (null when absent).
  Json polish;
};

// What the last optimisation produced: the evaluation of the best controls and the run's state.
struct RunResult {
  double cost = 0.0;                     // J
  double energy = 0.0;                   // ∫u·u dt
  State terminal_error = State::Zero();  // x(T) − x_f
  State final_state = State::Zero();     // x(T)
  bool feasible = true;
  std::vector<double> history;  // best J after the initialisation and after each iteration
  int iterations = 0;           // iterations completed in total
  std::int64_t evaluations = 0;
  double seconds = 0.0;        // wall time of all runs that led here [s]
  std::optional<Swarm> swarm;  // the PSO's state, to continue the run exactly
  // The polish runs' state (felis/polish_session.hpp), to continue them exactly (null when absent).
  Json polish;

  // J, energy, x(T), the terminal error and feasibility from an evaluation of the best controls;
  // the run's history, counts, time and state are left for the caller.
  [[nodiscard]] static RunResult from_evaluation(const Evaluation& best) {
    RunResult r;
    r.cost = best.cost;
    r.energy = best.energy;
    r.terminal_error = best.terminal_error;
    r.final_state = best.final_state;
    r.feasible = best.feasible();
    return r;
  }
};

struct Session {
  std::string description;
  ModelParams model;
  ProblemSettings problem;
  ControlsConfig controls;
  OptimizerConfig optimizer;
  std::optional<RunResult> result;
  Json ui;  // the workbench's view settings, kept verbatim (null when absent)

  // A session with Table I's settings and all-zero controls (the defaults of every parameter).
  Session();
};

// The optimiser methods this build understands; parse/validation of "optimizer.method" uses this.
const std::vector<std::string>& optimizer_methods();

// Parses an angle: a JSON-style number or an expression "7pi/12", "-2pi", "pi", "5*pi/6",
// "0.5π". Returns nullopt when the text is not one of these.
std::optional<double> parse_angle(std::string_view text);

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
// A session file: its JSON, or a PNG carrying it (session_text), read with io::kMaxSessionBytes
// as the cap on the file and on the session inflated from a PNG.
Session load_session(const std::filesystem::path& path);

// The session's JSON a file's bytes hold: the bytes themselves, or, for a PNG (told by its
// signature, not its name), the text of its "felis-session" iTXt chunk (felis/io/png_text.hpp),
// inflated at most to io::kMaxSessionBytes. Throws SessionError(source_name, "", …) for a PNG
// that carries no session, is truncated or damaged, or holds a session over the cap.
std::string session_text(std::string file_bytes, const std::string& source_name);

// Pretty JSON (2-space indent, newline at the end). Doubles are written in their shortest
// representation that reads back bit for bit.
std::string dump_session(const Session& session);
Json session_to_json(const Session& session);

// Writes the session through the one safe writer (felis/io/files.hpp): a temporary file in the
// same folder, fsync, rename over path — never over a link, a device, a FIFO, a folder or one of
// `inputs`. On any failure the old file is untouched, the temporary file removed, and a
// SessionError thrown. Reads cap a session at io::kMaxSessionBytes.
void save_session_atomic(const Session& session, const std::filesystem::path& path,
                         const io::Inputs& inputs = {});
// What save_session_atomic refuses beyond the safe writer's rules, for a check before a long run:
// a PNG at path (a picture opened as a session is never replaced by its JSON). Throws
// SessionError(path, "", "cannot write: …").
void check_session_output(const std::filesystem::path& path);
void write_file_atomic(const std::filesystem::path& path, std::string_view content,
                       const io::Inputs& inputs = {});

// The cross-field checks of a session (T/dt an integer, coefficient counts, initial box, swarm
// fit, …). parse_session runs them; call again after editing a session in code.
void validate_session(const Session& session, const std::string& source_name = {});

// The engine objects a session describes. Throw SessionError when the settings are invalid.
std::shared_ptr<const ControlBasis> make_basis(const Session& session);
FlipProblem make_problem(const Session& session);
Pso make_pso(const Session& session);

// The free coefficients of the session's controls as the problem's decision vector (spline: knot
// values without the fixed ends), and back.
Eigen::VectorXd decision_vector(const Session& session);
void set_decision_vector(Session& session, const Eigen::VectorXd& decision);

// Changes the basis or its size and carries the controls over: a spline is resampled at the new
// knots (ends zeroed when fixed), Fourier coefficients are truncated or padded with zeros, a
// change of basis kind starts from zero controls.
void reshape_controls(Session& session, BasisKind basis, int intervals, bool zero_ends,
                      int harmonics);

// True when the model, problem and controls are Table I's (with either target), i.e. when the
// paper's J = 64.81 is the number to compare with.
bool is_table_one(const Session& session);
inline constexpr double kPaperCost = 64.81;

}  // namespace felis
