// The optimiser runner (STYLE.md #5, MuJoCo MPC's agent): a background thread owns the run. The UI
// hands it the edited session, which it copies at the start of every iteration; commands go
// through a queue; progress comes back as an immutable snapshot the UI reads without waiting for
// an iteration. The methods are those of felis/method.hpp: pso, polish, pso+polish.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "felis/polish/method.hpp"
#include "felis/problem.hpp"
#include "felis/pso.hpp"
#include "felis/session/session.hpp"

namespace felis::workbench {

enum class RunCommandKind {
  kOptimise,       // a new run of optimizer.method: `iterations` PSO iterations (warm-started
                   // when optimizer.warm_start), the polish from the current controls, or both
  kStep,           // `iterations` more on the current run (a new one when there is none)
  kStop,           // stop now: the unit of work in progress is discarded (the state as before it)
  kResetSwarm,     // discard the run; the next one starts anew
  kSeedFromKnots,  // a new swarm at iteration 0 with particle 0 at `decision`
  kLoad,           // take `state` (e.g. from a loaded session) as the current run
};

struct RunCommand {
  RunCommandKind kind = RunCommandKind::kStop;
  int iterations = 0;
  Eigen::VectorXd decision;  // kSeedFromKnots
  MethodState state;         // kLoad; empty clears
  double seconds = 0.0;      // kLoad: wall time the loaded run already took [s]
};

// What the UI sees of the run. Immutable once published.
struct RunSnapshot {
  std::uint64_t commands_done = 0;  // commands taken from the queue so far
  bool running = false;             // work is left to do
  int goal = 0;                     // PSO iterations the current command asked for (progress bar)
  int done = 0;                     // of which done
  std::shared_ptr<const MethodState> state;  // nullptr: no run yet
  std::uint64_t best_revision = 0;  // changes whenever the best decision vector may have changed
  Eigen::VectorXd best_decision;    // the run's best point (empty without a run)
  Evaluation best;                  // its evaluation with the current settings
  bool stopped = false;  // Stop ended the last command's run before its goal (else: done or idle)
  // The last command's run alone (Optimise, or the Steps and Continue since it went idle): its
  // evaluations (PSO and polish) and wall time, and their ratio — a steady rate, not the last
  // iteration's.
  std::int64_t run_evaluations = 0;
  double run_seconds = 0.0;
  double evaluations_per_second = 0.0;
  double seconds = 0.0;  // wall time spent on this run, loaded time included [s]
  // The run does not fit the edited problem (size, particles or seed changed): a new run is
  // needed. The message says what changed.
  std::string restart_reason;
  std::string error;  // the settings could not make a problem, or the method refused (run stopped)

  [[nodiscard]] bool has_run() const { return state != nullptr && !state->empty(); }
  [[nodiscard]] const Swarm* swarm() const {
    return state != nullptr && !state->swarm.empty() ? &state->swarm : nullptr;
  }
  [[nodiscard]] bool has_swarm() const { return swarm() != nullptr; }
  // The swarm's iteration, or mlsl's units.
  [[nodiscard]] int iteration() const {
    if (state != nullptr && !state->mlsl.empty()) return state->mlsl.units;
    return swarm() ? swarm()->iteration : 0;
  }
  [[nodiscard]] double best_cost() const { return has_run() ? best.cost : 0.0; }
};

class OptimiserRunner {
 public:
  explicit OptimiserRunner(const Session& session);
  ~OptimiserRunner();  // stops the thread within an evaluation (the unit in progress discarded)
  OptimiserRunner(const OptimiserRunner&) = delete;
  OptimiserRunner& operator=(const OptimiserRunner&) = delete;

  // The settings the next iteration uses (model, problem, controls, optimiser).
  void update_session(const Session& session);
  void send(RunCommand command);

  // The latest snapshot; never waits for an iteration.
  [[nodiscard]] std::shared_ptr<const RunSnapshot> snapshot() const;
  // Every command sent has been taken and no iteration is left.
  [[nodiscard]] bool idle() const;
  [[nodiscard]] std::uint64_t commands_sent() const;

  // Blocks until idle (tests and the script player's "wait": "idle"); false on timeout.
  bool wait_idle(double timeout_seconds) const;

 private:
  void loop();
  void take(RunCommand& command);
  void prepare(const std::shared_ptr<const Session>& session);
  void begin(int iterations, bool fresh);
  void iterate();
  void refresh_best(bool moved);
  void publish();

  mutable std::mutex mutex_;
  mutable std::condition_variable wake_;         // commands or quit for the worker
  mutable std::condition_variable published_;    // for wait_idle
  std::deque<RunCommand> queue_;                 // guarded by mutex_
  std::shared_ptr<const Session> session_;       // guarded by mutex_
  std::shared_ptr<const RunSnapshot> snapshot_;  // guarded by mutex_
  std::uint64_t sent_ = 0;                       // guarded by mutex_
  bool quit_ = false;                            // guarded by mutex_
  // Raised (under mutex_) by a command that ends what the worker is doing — Stop, Optimise, Reset,
  // Seed, Load — and on quit; the engine looks at it between evaluations and discards the
  // unfinished unit, so Stop on a swarm whose iteration takes minutes is honoured at once. Lowered
  // by the worker when it takes the queue.
  std::atomic<bool> interrupt_{false};

  // The worker's own state.
  std::shared_ptr<const Session> used_session_;
  std::optional<FlipProblem> problem_;
  std::optional<MethodDriver> driver_;  // kept between iterations (its thread pool too)
  MethodSettings method_;
  MethodState state_;
  std::uint64_t taken_ = 0;
  bool active_ = false;
  int goal_ = 0;
  int done_ = 0;
  std::uint64_t best_revision_ = 0;
  Eigen::VectorXd best_decision_;
  Evaluation best_;  // of best_decision_ once best_evaluated_
  bool best_evaluated_ = true;
  double seconds_ = 0.0;
  double rate_ = 0.0;
  bool stopped_ = false;
  double begin_seconds_ = 0.0;          // seconds_ when the current run went active
  std::int64_t begin_evaluations_ = 0;  // evaluations then
  std::int64_t run_evaluations_ = 0;
  std::string restart_reason_;
  std::string error_;
  // While a run goes on, a snapshot is published at most this often (and at once when commands
  // were taken or the run ended).
  static constexpr std::chrono::milliseconds kPublishInterval{10};
  std::chrono::steady_clock::time_point last_publish_{};

  std::thread thread_;
};

}  // namespace felis::workbench
