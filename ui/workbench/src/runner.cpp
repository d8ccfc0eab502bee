// The optimiser runner's thread: take queued commands, copy the latest settings, advance the swarm
// by one iteration, publish a snapshot; repeat while iterations are left, sleep otherwise.
#include "felis/workbench/runner.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "felis/session/session.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <utility>
#include <vector>

namespace felis::workbench {

namespace {
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Why the swarm cannot go on with these settings, or "" when it can.
std::string incompatibility(const FlipProblem& problem, const Pso& pso, const Swarm& swarm) {
  try {
    pso.check_compatible(problem, swarm);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  if (swarm.seed != pso.settings().seed) {
    return "the swarm was started with seed " + std::to_string(swarm.seed) +
           ", the settings now say " + std::to_string(pso.settings().seed);
  }
  return {};
}
}  // namespace

OptimiserRunner::OptimiserRunner(const Session& session)
    : session_(std::make_shared<const Session>(session)),
      snapshot_(std::make_shared<const RunSnapshot>()) {
  thread_ = std::thread([this] { loop(); });
}

OptimiserRunner::~OptimiserRunner() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
    interrupt_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void OptimiserRunner::update_session(const Session& session) {
  auto copy = std::make_shared<const Session>(session);
  {
    std::lock_guard lock(mutex_);
    session_ = std::move(copy);
  }
  wake_.notify_all();
}

void OptimiserRunner::send(RunCommand command) {
  {
    std::lock_guard lock(mutex_);
    if (command.kind != RunCommandKind::kStep) interrupt_ = true;
    queue_.push_back(std::move(command));
    ++sent_;
  }
  wake_.notify_all();
}

std::shared_ptr<const RunSnapshot> OptimiserRunner::snapshot() const {
  std::lock_guard lock(mutex_);
  return snapshot_;
}

bool OptimiserRunner::idle() const {
  std::lock_guard lock(mutex_);
  return snapshot_->commands_done == sent_ && !snapshot_->running;
}

std::uint64_t OptimiserRunner::commands_sent() const {
  std::lock_guard lock(mutex_);
  return sent_;
}

bool OptimiserRunner::wait_idle(double timeout_seconds) const {
  std::unique_lock lock(mutex_);
  return published_.wait_for(lock, std::chrono::duration<double>(timeout_seconds), [&] {
    return snapshot_->commands_done == sent_ && !snapshot_->running;
  });
}

void OptimiserRunner::loop() {
  // The UI comes first: this thread, and the PSO's worker threads it starts (they inherit it),
  // run at a lower priority (nice 10, Linux: per thread). A failure leaves the priority as it was.
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);
  for (;;) {
    std::vector<RunCommand> commands;
    std::shared_ptr<const Session> session;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return quit_ || !queue_.empty() || active_; });
      if (quit_) return;
      commands.assign(std::make_move_iterator(queue_.begin()),
                      std::make_move_iterator(queue_.end()));
      queue_.clear();
      session = session_;
      interrupt_ = false;
    }
    // Settings first, so that a command sent after an edit sees the edit.
    prepare(session);
    for (RunCommand& command : commands) {
      take(command);
      ++taken_;
    }
    // What the commands did is shown before an iteration that may take long (running, at once).
    if (active_ && !commands.empty()) publish();
    if (active_) iterate();
    // A snapshot copies the run's state, whose history grows by an entry an iteration: published
    // after every iteration, the copies of a long run cost more than its iterations (8 MB each at
    // the most iterations a session keeps). The UI takes one up at most ten times a second.
    if (!active_ || !commands.empty() || Clock::now() - last_publish_ >= kPublishInterval) {
      publish();
    }
  }
}

void OptimiserRunner::prepare(const std::shared_ptr<const Session>& session) {
  if (session == used_session_) return;
  used_session_ = session;
  try {
    problem_.reset();
    problem_.emplace(make_problem(*session));
    method_ = method_settings(*session);
    if (!driver_ || !(driver_->settings() == method_)) driver_.emplace(method_);
    error_.clear();
  } catch (const std::exception& e) {
    problem_.reset();
    error_ = e.what();
    active_ = false;
    return;
  }
  restart_reason_.clear();
  if (!state_.swarm.empty())
    restart_reason_ = incompatibility(*problem_, driver_->pso(), state_.swarm);
  if (restart_reason_.empty() && !state_.polishes.empty()) {
    try {
      const Polish polish(method_.polish);
      for (const PolishState& p : state_.polishes) polish.check_compatible(*problem_, p);
    } catch (const std::invalid_argument& e) {
      restart_reason_ = e.what();
    }
  }
  if (!restart_reason_.empty()) {
    active_ = false;
  } else if (!state_.empty()) {
    // The cost may have changed (τ, x_f, the model…): the best is shown as the new J says. Its
    // decision vector is the same, so best_revision_ stays (the UI keeps its knots).
    refresh_best(false);
  }
}

void OptimiserRunner::begin(int iterations, bool fresh) {
  if (fresh) state_ = MethodState{};
  // The current controls start the polish, and particle 0 of a new swarm when warm starting.
  std::optional<Eigen::VectorXd> start;
  const bool new_swarm = uses_pso(method_.method) && state_.swarm.empty();
  const bool new_polish = method_.method == Method::kPolish &&
                          (state_.polishes.empty() || state_.method != Method::kPolish);
  if ((new_swarm && used_session_->optimizer.warm_start) || new_polish) {
    start = decision_vector(*used_session_);
  }
  // A step sent while iterations are still due adds to them (begin_run counts from now).
  const bool mlsl = method_.method == Method::kMlsl;
  const int pending = active_ && mlsl && state_.method == Method::kMlsl && !state_.mlsl.empty()
                          ? std::max(0, state_.mlsl.unit_target - state_.mlsl.units)
                      : active_ && uses_pso(state_.method) && !state_.swarm.empty()
                          ? std::max(0, state_.pso_target - state_.swarm.iteration)
                          : 0;
  // A session keeps at most kMaxIterations iterations (what is saved must load): a run stops there.
  if (uses_pso(method_.method) || mlsl) {
    const long long room = static_cast<long long>(kMaxIterations) -
                           (mlsl ? state_.mlsl.units : state_.swarm.iteration) - pending;
    iterations = static_cast<int>(std::clamp<long long>(iterations, 0, std::max(0LL, room)));
  }
  try {
    const auto clock = Clock::now();
    const bool begun =
        begin_run(*problem_, method_, state_, iterations + pending, start, &interrupt_);
    seconds_ += seconds_since(clock);
    if (!begun) {  // a new swarm's initialisation was interrupted: the next command decides
      active_ = false;
      return;
    }
  } catch (const std::exception& e) {
    error_ = e.what();
    active_ = false;
    return;
  }
  restart_reason_.clear();
  error_.clear();
  if (!active_) {
    goal_ = 0;
    done_ = 0;
    begin_seconds_ = seconds_;
    begin_evaluations_ = total_evaluations(state_);
    run_evaluations_ = 0;
    rate_ = 0.0;
  }
  stopped_ = false;
  goal_ += uses_pso(method_.method) || mlsl ? iterations : 0;
  active_ = true;
  refresh_best(true);
}

void OptimiserRunner::take(RunCommand& command) {
  const bool usable = problem_.has_value() && error_.empty();
  // The counters of a new run (Reset, Seed, Load): nothing done yet, nothing stopped.
  const auto fresh_counters = [&] {
    begin_seconds_ = seconds_;
    begin_evaluations_ = total_evaluations(state_);
    run_evaluations_ = 0;
    rate_ = 0.0;
    stopped_ = false;
  };
  switch (command.kind) {
    case RunCommandKind::kOptimise:
      if (!usable) return;
      seconds_ = 0.0;
      active_ = false;
      begin(command.iterations, true);
      return;
    case RunCommandKind::kStep:
      if (!usable || !restart_reason_.empty()) return;
      if (state_.empty()) seconds_ = 0.0;
      begin(command.iterations, false);
      return;
    case RunCommandKind::kStop:
      if (active_) stopped_ = true;  // the bar keeps its goal: "stopped at 41 of 500"
      active_ = false;
      return;
    case RunCommandKind::kResetSwarm:
      state_ = MethodState{};
      active_ = false;
      goal_ = done_ = 0;
      seconds_ = 0.0;
      rate_ = 0.0;
      restart_reason_.clear();
      fresh_counters();
      refresh_best(true);
      return;
    case RunCommandKind::kSeedFromKnots: {
      if (!usable) return;
      if (!uses_pso(method_.method)) {
        error_ = "the method \"polish\" has no swarm: choose pso or pso+polish to seed one";
        return;
      }
      if (command.decision.size() != problem_->dimension()) {
        error_ = "the knots have " + std::to_string(command.decision.size()) +
                 " free values, the problem " + std::to_string(problem_->dimension());
        return;
      }
      const auto clock = Clock::now();
      Swarm seeded = driver_->pso().initialize(*problem_, command.decision, &interrupt_);
      if (seeded.empty()) return;  // interrupted: the run is as it was; the next command decides
      state_ = MethodState{};
      state_.method = method_.method;
      state_.swarm = std::move(seeded);
      seconds_ = seconds_since(clock);
      active_ = false;
      goal_ = done_ = 0;
      restart_reason_.clear();
      fresh_counters();
      refresh_best(true);
      return;
    }
    case RunCommandKind::kLoad:
      state_ = std::move(command.state);
      seconds_ = command.seconds;
      active_ = false;
      goal_ = done_ = 0;
      rate_ = 0.0;
      restart_reason_.clear();
      fresh_counters();
      if (!state_.swarm.empty() && usable) {
        restart_reason_ = incompatibility(*problem_, driver_->pso(), state_.swarm);
      }
      if (restart_reason_.empty() && usable) refresh_best(true);
      ++best_revision_;
      return;
  }
}

void OptimiserRunner::refresh_best(bool moved) {
  if (state_.empty() || !problem_) {
    best_decision_ = Eigen::VectorXd();
    best_ = Evaluation{};
    if (moved) ++best_revision_;
    return;
  }
  const MethodBest best = best_of(state_);
  const bool changed =
      best.decision.size() != best_decision_.size() || best.decision != best_decision_;
  best_decision_ = best.decision;
  best_evaluated_ = false;  // evaluated when a snapshot is published, not at every iteration
  if (moved && changed) ++best_revision_;
}

void OptimiserRunner::iterate() {
  if (!problem_ || !restart_reason_.empty() || state_.empty()) {
    active_ = false;
    return;
  }
  const auto start = Clock::now();
  bool more = true;
  const bool pso_phase = (uses_pso(state_.method) && state_.swarm.iteration < state_.pso_target) ||
                         (state_.method == Method::kMlsl &&
                          state_.mlsl.units < state_.mlsl.unit_target);  // every mlsl unit counts
  try {
    more = driver_->advance(*problem_, state_, &interrupt_);
  } catch (const std::exception& e) {
    error_ = e.what();
    active_ = false;
    return;
  }
  // Interrupted: the unit was discarded whole; the queued command (Stop, Optimise…) decides next.
  if (!more && interrupt_.load(std::memory_order_relaxed)) return;
  seconds_ += seconds_since(start);
  if (pso_phase) ++done_;
  run_evaluations_ = total_evaluations(state_) - begin_evaluations_;
  const double run_seconds = seconds_ - begin_seconds_;
  rate_ = run_seconds > 0.0 ? static_cast<double>(run_evaluations_) / run_seconds : 0.0;
  if (!more) active_ = false;
  refresh_best(true);
}

void OptimiserRunner::publish() {
  if (!best_evaluated_ && problem_ && best_decision_.size() == problem_->dimension()) {
    best_ = problem_->evaluate(best_decision_);
  }
  best_evaluated_ = true;
  auto next = std::make_shared<RunSnapshot>();
  next->commands_done = taken_;
  next->running = active_;
  next->goal = goal_;
  next->done = done_;
  if (!state_.empty()) next->state = std::make_shared<const MethodState>(state_);
  next->best_revision = best_revision_;
  next->best_decision = best_decision_;
  next->best = best_;
  next->evaluations_per_second = rate_;
  next->stopped = stopped_;
  next->run_evaluations = run_evaluations_;
  next->run_seconds = seconds_ - begin_seconds_;
  next->seconds = seconds_;
  next->restart_reason = restart_reason_;
  next->error = error_;
  {
    std::lock_guard lock(mutex_);
    snapshot_ = std::move(next);
  }
  last_publish_ = Clock::now();
  published_.notify_all();
}

}  // namespace felis::workbench
