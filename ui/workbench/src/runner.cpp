// The optimiser runner's thread: take queued commands, copy the latest settings, advance the swarm
// by one iteration, publish a snapshot; repeat while iterations are left, sleep otherwise.
#include "felis/workbench/runner.hpp"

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
  for (;;) {
    std::vector<RunCommand> commands;
    std::shared_ptr<const Session> session;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return quit_ || !queue_.empty() || remaining_ > 0; });
      if (quit_) return;
      commands.assign(std::make_move_iterator(queue_.begin()),
                      std::make_move_iterator(queue_.end()));
      queue_.clear();
      session = session_;
    }
    // Settings first, so that a command sent after an edit sees the edit.
    prepare(session);
    for (RunCommand& command : commands) {
      take(command);
      ++taken_;
    }
    if (remaining_ > 0) iterate();
    publish();
  }
}

void OptimiserRunner::prepare(const std::shared_ptr<const Session>& session) {
  if (session == used_session_) return;
  used_session_ = session;
  try {
    problem_.reset();
    problem_.emplace(make_problem(*session));
    if (!pso_ || !(pso_->settings() == session->optimizer.pso))
      pso_.emplace(session->optimizer.pso);
    error_.clear();
  } catch (const std::exception& e) {
    problem_.reset();
    error_ = e.what();
    remaining_ = 0;
    return;
  }
  restart_reason_.clear();
  if (swarm_) {
    restart_reason_ = incompatibility(*problem_, *pso_, *swarm_);
    if (restart_reason_.empty()) {
      // The cost may have changed (τ, x_f, the model…): the best is shown as the new J says. Its
      // decision vector is the same, so best_revision_ stays (the UI keeps its knots).
      best_ = problem_->evaluate(swarm_->global_best);
    } else {
      remaining_ = 0;
    }
  }
}

void OptimiserRunner::take(RunCommand& command) {
  auto fresh_swarm = [&](const std::optional<Eigen::VectorXd>& warm_start) {
    const auto start = Clock::now();
    swarm_ = pso_->initialize(*problem_, warm_start);
    seconds_ = seconds_since(start);
    restart_reason_.clear();
    best_ = problem_->evaluate(swarm_->global_best);
    ++best_revision_;
  };
  const bool usable = problem_.has_value() && error_.empty();
  switch (command.kind) {
    case RunCommandKind::kOptimise: {
      if (!usable) return;
      std::optional<Eigen::VectorXd> warm_start;
      if (used_session_->optimizer.warm_start) warm_start = decision_vector(*used_session_);
      fresh_swarm(warm_start);
      remaining_ = command.iterations;
      goal_ = command.iterations;
      done_ = 0;
      return;
    }
    case RunCommandKind::kStep:
      if (!usable || !restart_reason_.empty()) return;
      if (!swarm_) {
        std::optional<Eigen::VectorXd> warm_start;
        if (used_session_->optimizer.warm_start) warm_start = decision_vector(*used_session_);
        fresh_swarm(warm_start);
      }
      if (remaining_ == 0) {
        goal_ = 0;
        done_ = 0;
      }
      remaining_ += command.iterations;
      goal_ += command.iterations;
      return;
    case RunCommandKind::kStop:
      remaining_ = 0;
      goal_ = done_;
      return;
    case RunCommandKind::kResetSwarm:
      swarm_.reset();
      remaining_ = 0;
      goal_ = done_ = 0;
      seconds_ = 0.0;
      rate_ = 0.0;
      restart_reason_.clear();
      ++best_revision_;
      return;
    case RunCommandKind::kSeedFromKnots:
      if (!usable) return;
      if (command.decision.size() != problem_->dimension()) {
        error_ = "the knots have " + std::to_string(command.decision.size()) +
                 " free values, the problem " + std::to_string(problem_->dimension());
        return;
      }
      fresh_swarm(command.decision);
      remaining_ = 0;
      goal_ = done_ = 0;
      return;
    case RunCommandKind::kLoad:
      swarm_ = std::move(command.swarm);
      seconds_ = command.seconds;
      remaining_ = 0;
      goal_ = done_ = 0;
      rate_ = 0.0;
      restart_reason_.clear();
      ++best_revision_;
      if (swarm_ && usable) {
        restart_reason_ = incompatibility(*problem_, *pso_, *swarm_);
        if (restart_reason_.empty()) best_ = problem_->evaluate(swarm_->global_best);
      }
      return;
  }
}

void OptimiserRunner::iterate() {
  if (!swarm_ || !problem_ || !restart_reason_.empty()) {
    remaining_ = 0;
    return;
  }
  const double best_before = swarm_->global_best_cost;
  const std::int64_t evaluations_before = swarm_->evaluations;
  const auto start = Clock::now();
  try {
    pso_->step(*problem_, *swarm_);
  } catch (const std::exception& e) {
    error_ = e.what();
    remaining_ = 0;
    return;
  }
  const double elapsed = seconds_since(start);
  seconds_ += elapsed;
  if (elapsed > 0.0) {
    rate_ = static_cast<double>(swarm_->evaluations - evaluations_before) / elapsed;
  }
  --remaining_;
  ++done_;
  if (swarm_->global_best_cost != best_before) {
    best_ = problem_->evaluate(swarm_->global_best);
    ++best_revision_;
  }
}

void OptimiserRunner::publish() {
  auto next = std::make_shared<RunSnapshot>();
  next->commands_done = taken_;
  next->running = remaining_ > 0;
  next->remaining = remaining_;
  next->goal = goal_;
  next->done = done_;
  if (swarm_) next->swarm = std::make_shared<const Swarm>(*swarm_);
  next->best_revision = best_revision_;
  next->best = best_;
  next->evaluations_per_second = rate_;
  next->seconds = seconds_;
  next->restart_reason = restart_reason_;
  next->error = error_;
  {
    std::lock_guard lock(mutex_);
    snapshot_ = std::move(next);
  }
  published_.notify_all();
}

}  // namespace felis::workbench
