// A Felis session as a value: everything needed to reproduce a planning run (model, problem,
// controls, optimiser settings) and its result, and the engine objects it describes. No JSON: the
// parameter table (parameters.hpp) sits above this, the "felis-session" format (format.hpp) above
// that, and file I/O (files.hpp) on top.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "felis/controls.hpp"
#include "felis/io/error.hpp"
#include "felis/model.hpp"
#include "felis/polish/method.hpp"
#include "felis/problem.hpp"
#include "felis/pso.hpp"

namespace felis {

// The control parametrisation and its current coefficients.
struct ControlsConfig {
  BasisKind basis = BasisKind::kSpline;
  int intervals = 5;      // N, spline only: N + 1 uniform knots
  bool zero_ends = true;  // spline only: first and last knot values fixed at 0 (the paper)
  int harmonics = 2;      // K, Fourier only
  // Per input u1, u2, u3. Spline: all N + 1 knot values ζ_0..ζ_N, fixed ends included, as the
  // paper prints ζ1..ζ3. Fourier: [a_0, a_1, b_1, …, a_K, b_K]. The basis (make_basis) maps these
  // to the free coefficients of the decision vector.
  std::array<std::vector<double>, kInputDim> coefficients;

  // Number of values per input the current basis stores (N + 1 or 2K + 1).
  [[nodiscard]] int values_per_input() const;
};

// The optimiser's settings: the method and how long one run goes, the PSO's settings (Table I)
// and the polish's. Every scalar is a row of the parameter table.
struct OptimizerConfig {
  // "pso", "polish" or "pso+polish" (kMethodNames).
  std::string method = "pso";
  int iterations = 500;     // iterations one `felis optimize` runs (continuing a swarm: more)
  bool warm_start = false;  // particle 0 starts at the session's current controls
  PsoSettings pso;
  PolishSettings polish;
  // pso+polish: how many starts are polished and how far apart they lie (MethodSettings).
  int candidates = MethodSettings{}.candidates;
  double distinct_distance = MethodSettings{}.distinct_distance;
  // pso+polish: the stagnation hand-over from the PSO to the polish (swarm_stagnated).
  int handover_window = MethodSettings{}.handover_window;
  double handover_rel = MethodSettings{}.handover_rel;
  int handover_min = MethodSettings{}.handover_min;
  MlslSettings mlsl;  // mlsl (felis/polish/mlsl.hpp)
};

// The polish part of a stored run (MethodState without the swarm), so that polish and pso+polish
// continue from a saved session exactly.
struct PolishRecord {
  Method method = Method::kPolish;
  int pso_target = 0;    // MethodState::pso_target
  int round_target = 0;  // MethodState::polish_round_target
  int polished_at = -1;  // MethodState::polished_at
  std::vector<PolishState> runs;
  bool operator==(const PolishRecord&) const = default;
};

// Equal up to the round-off another build of the same arithmetic may leave (relative 1e-9; or
// not finite alike): a number a file states about its controls is a claim, and only a difference
// beyond this makes it a false one.
bool agrees_to_round_off(double a, double b);

// J, energy, x(T), x(T) − x_f and feasibility: what an evaluation of some controls says, as a
// session stores it.
struct ControlsEvaluation {
  double cost = 0.0;                     // J
  double energy = 0.0;                   // ∫u·u dt
  State terminal_error = State::Zero();  // x(T) − x_f
  State final_state = State::Zero();     // x(T)
  bool feasible = true;

  void set(const Evaluation& evaluation);
  // The same numbers up to the round-off of another build (agrees_to_round_off), the same
  // feasibility.
  [[nodiscard]] bool agrees_with(const ControlsEvaluation& other) const;
};

// The best point of the run a session stores (the swarm's global best, the best polish, mlsl's
// point: best_of), its controls as ControlsConfig stores them, and their evaluation under the
// session's settings. The session's controls are this point after a run; they differ when they
// were edited after it (the workbench saves the knots as the user left them).
struct RunBest : ControlsEvaluation {
  std::array<std::vector<double>, kInputDim> coefficients;
  bool at_controls = true;  // the session's controls are exactly this point
};

// What a stored result said that was not true of its session (refresh_result found it stale).
struct StaleResult {
  bool controls = false;      // result's evaluation was not that of the controls
  ControlsEvaluation stored;  // what it said
  bool run_best = false;      // result.run_best was not the run's best point (or at_controls lied)
  std::optional<RunBest> stored_run_best;  // what it said (none: the file had no run_best)
};

// What the last optimisation produced and what it says about the controls. The evaluation (the
// ControlsEvaluation part) is always that of the session's own controls under its own model and
// problem — refresh_result keeps it so, the loader and the writer call it — and run_best is the
// run's best point, which may be elsewhere.
struct RunResult : ControlsEvaluation {
  std::vector<double> history;  // best J after the initialisation and after each iteration
  int iterations = 0;           // iterations completed in total
  std::int64_t evaluations = 0;
  double seconds = 0.0;                // wall time of all runs that led here [s]
  std::optional<Swarm> swarm;          // the PSO's state, to continue the run exactly
  std::optional<PolishRecord> polish;  // the polish runs' state, to continue them exactly
  std::optional<MlslState> mlsl;       // the mlsl run's state, to continue it exactly
  // With a swarm, a polish or an mlsl state: their best point (refresh_result). Without: none.
  std::optional<RunBest> run_best;
  // Set by the loader (parse_session) when the file's result was stale: what it said, which the
  // result above replaces. Never written: the next save states the truth.
  std::optional<StaleResult> stale_on_load;
};

struct Session {
  std::string description;
  ModelParams model;
  ProblemSettings problem;
  ControlsConfig controls;
  OptimizerConfig optimizer;
  std::optional<RunResult> result;
  // The viewers' settings (the workbench's panels, render's camera): a JSON object kept verbatim
  // as compact text, empty when absent. Felis's readers of it parse it with format.hpp.
  std::string ui;

  // A session with Table I's settings and all-zero controls (the defaults of every parameter).
  Session();
};

// The method names of optimizer.method, as the parameter table and the CLI offer them.
const std::vector<std::string>& optimizer_methods();

// The engine objects a session describes. Throw SessionError when the settings are invalid.
std::shared_ptr<const ControlBasis> make_basis(const Session& session);
FlipProblem make_problem(const Session& session);
Pso make_pso(const Session& session);

// The free coefficients of the session's controls as the problem's decision vector (the basis's
// free_values of each input: a spline's knot values without fixed ends), and back.
Eigen::VectorXd decision_vector(const Session& session);
void set_decision_vector(Session& session, const Eigen::VectorXd& decision);

// Changes the basis or its size and carries the controls over: a spline is resampled at the new
// knots (ends zeroed when fixed), Fourier coefficients are truncated or padded with zeros, a
// change of basis kind starts from zero controls.
void reshape_controls(Session& session, BasisKind basis, int intervals, bool zero_ends,
                      int harmonics);

// The optimiser's settings as the method driver takes them. Throws SessionError at
// "/optimizer/method" or "/optimizer/polish" when they are invalid.
MethodSettings method_settings(const Session& session, const std::string& source_name = {});

// The run a session holds: its swarm (result.swarm) and its polish (result.polish). Empty when the
// session has no result. Throws SessionError when they do not fit together.
MethodState method_state(const Session& session, const std::string& source_name = {});
// Stores a run in the session: the swarm, the polish and the mlsl state, the history and counts;
// `seconds` is added to the result's wall time so far. kMoveToBest (`felis optimize`, the studies)
// sets the controls to the run's best point; kKeep (the workbench's save) leaves them as they are.
// Either way the result's evaluation and run_best are made by refresh_result.
enum class StoredControls { kMoveToBest, kKeep };
void store_method_state(Session& session, const FlipProblem& problem, const MethodState& state,
                        double seconds, StoredControls controls = StoredControls::kMoveToBest);

// The rule of a session's result, owned here: result's J, energy, x(T), x(T) − x_f and feasible
// are the evaluation of the session's own controls under its own model and problem, and
// result.run_best is the stored run's best point evaluated the same way (at_controls: whether the
// controls are that point). refresh_result makes them so, from the controls and the run state
// alone (nothing the result said before counts), and returns what the result said before when that
// was not true (beyond round-off): a stale claim, for the readers that report it. A session without
// result is left alone. Throws SessionError when the settings make no problem.
std::optional<StaleResult> refresh_result(Session& session, const FlipProblem& problem);
std::optional<StaleResult> refresh_result(Session& session);

// What every reader of a result says about it, in one wording. Where the run's best is:
// "the run's best J = 146.987 is at other controls (edited after the run)", or "" when the
// controls are the run's best or there is no run.
std::string run_best_text(const RunResult& result);
// What a stale result said and what is true instead: "the stored result was not that of its
// controls: it said J = 146.987, energy 138.522, x(T) ψ = 2.37129; they give J = 1282.04, energy
// 145.313, ψ = 0.19797 (recomputed)".
std::string stale_result_text(const StaleResult& stale, const RunResult& now);

// True when the model, problem and controls are Table I's (with either target), i.e. when the
// paper's J = 64.81 is the number to compare with.
bool is_table_one(const Session& session);
inline constexpr double kPaperCost = 64.81;

}  // namespace felis
