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
  double seconds = 0.0;                // wall time of all runs that led here [s]
  std::optional<Swarm> swarm;          // the PSO's state, to continue the run exactly
  std::optional<PolishRecord> polish;  // the polish runs' state, to continue them exactly
  std::optional<MlslState> mlsl;       // the mlsl run's state, to continue it exactly

  // J, energy, x(T), the terminal error and feasibility from an evaluation of the best controls;
  // the run's history, counts, time and state are left for the caller.
  [[nodiscard]] static RunResult from_evaluation(const Evaluation& best);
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
// Stores a run in the session: controls = the best point, result = its evaluation, the swarm and
// the polish state. `seconds` is added to the result's wall time so far.
void store_method_state(Session& session, const FlipProblem& problem, const MethodState& state,
                        double seconds);

// True when the model, problem and controls are Table I's (with either target), i.e. when the
// paper's J = 64.81 is the number to compare with.
bool is_table_one(const Session& session);
inline constexpr double kPaperCost = 64.81;

}  // namespace felis
