// Shared helpers of the felis commands.
#include "cli_support.hpp"

#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include "felis/session/parameters.hpp"

namespace felis::app {

namespace {

// A signal handler can only talk to the program through flags like these: the only global state
// of the executable, set by the handler and read through InterruptGuard. The stop flag is a
// lock-free atomic (safe to store from a handler) because the engine's worker threads read it.
std::atomic<bool> stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free);
volatile std::sig_atomic_t stop_signal = 0;  // the signal that asked to stop

extern "C" void on_interrupt(int signal_number) {
  if (stop_requested.load()) {
    // Only async-signal-safe calls here: write(2), with errno kept for the interrupted code.
    static constexpr char kMessage[] =
        "optimize: already stopping: the session is saved once the current evaluations end\n";
    const int saved_errno = errno;
    [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    errno = saved_errno;
    return;
  }
  stop_signal = signal_number;
  stop_requested.store(true);
}

void install(int signal_number, void (*handler)(int), struct sigaction* previous) {
  struct sigaction action {};
  action.sa_handler = handler;
  // One handler at a time: a SIGTERM during the SIGINT handler waits for it, so the first signal
  // is the one that names the exit code.
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  sigaddset(&action.sa_mask, SIGHUP);
  action.sa_flags = SA_RESTART;
  ::sigaction(signal_number, &action, previous);
}

}  // namespace

InterruptGuard::InterruptGuard() {
  stop_requested.store(false);
  stop_signal = 0;
  install(SIGINT, on_interrupt, &previous_sigint_);
  install(SIGTERM, on_interrupt, &previous_sigterm_);
  // A closed terminal (a dropped ssh connection) stops and saves like Ctrl-C.
  install(SIGHUP, on_interrupt, &previous_sighup_);
  install(SIGPIPE, SIG_IGN, &previous_sigpipe_);
}

InterruptGuard::~InterruptGuard() {
  ::sigaction(SIGINT, &previous_sigint_, nullptr);
  ::sigaction(SIGTERM, &previous_sigterm_, nullptr);
  ::sigaction(SIGHUP, &previous_sighup_, nullptr);
  ::sigaction(SIGPIPE, &previous_sigpipe_, nullptr);
}

bool InterruptGuard::requested() const {
  return stop_requested.load();
}

const std::atomic<bool>* InterruptGuard::stop_flag() const {
  return &stop_requested;
}

int InterruptGuard::exit_code() const {
  return 128 + static_cast<int>(stop_signal);
}

void add_set_option(CLI::App& command, std::vector<std::string>& assignments) {
  command
      .add_option("--set", assignments,
                  "Set a session parameter, e.g. --set problem.penalty=100 (repeatable; "
                  "`felis parameters` lists the keys)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

void apply_settings(Session& session, const std::vector<std::string>& assignments,
                    bool allow_reset) {
  for (const std::string& assignment : assignments) {
    const std::string key = assignment.substr(0, assignment.find('='));
    const Parameter* parameter = find_parameter(key);
    if (parameter && parameter->resets_run && session.result && session.result->swarm &&
        !allow_reset) {
      throw SessionError("", "--set " + key,
                         "this changes the cost function or the random stream, so the stored "
                         "swarm (iteration " +
                             std::to_string(session.result->swarm->iteration) +
                             ") no longer fits: add --restart to discard it and start a new run");
    }
    apply_setting(session, assignment);
  }
}

void check_writable(const std::filesystem::path& path, const io::Inputs& inputs) {
  io::check_output(path, inputs);
}

io::Inputs inputs_of(std::initializer_list<std::filesystem::path> paths) {
  io::Inputs inputs;
  for (const std::filesystem::path& path : paths) {
    if (const auto id = io::file_id(path)) inputs.push_back(*id);
  }
  return inputs;
}

std::string format(const char* pattern, ...) {
  va_list args;
  va_start(args, pattern);
  va_list copy;
  va_copy(copy, args);
  const int size = std::vsnprintf(nullptr, 0, pattern, copy);
  va_end(copy);
  std::string out(static_cast<std::size_t>(size > 0 ? size : 0) + 1, '\0');
  std::vsnprintf(out.data(), out.size(), pattern, args);
  va_end(args);
  out.pop_back();
  return out;
}

std::string vector_text(const State& v, int precision) {
  std::string out = "[";
  for (int i = 0; i < v.size(); ++i) out += (i ? ", " : "") + format("%.*f", precision, v[i]);
  return out + "]";
}

Progress::Progress(const Context& context, int iterations)
    : context_(context),
      iterations_(iterations),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void Progress::update(int done, double best_cost, std::int64_t evaluations) {
  if (iterations_ <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0.0 ? static_cast<double>(evaluations) / elapsed : 0.0;
  std::ostream& err = *context_.err;
  if (context_.err_is_terminal) {
    // Redraw at most 20 times a second, and always at the end.
    if (done < iterations_ && drawn_ && now - last_draw_ < std::chrono::milliseconds(50)) return;
    last_draw_ = now;
    drawn_ = true;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(static_cast<long long>(kWidth) * done / iterations_);
    err << '\r' << '[' << std::string(static_cast<std::size_t>(filled), '#')
        << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] "
        << format("%d/%d  best J %.4f  %.0f evals/s", done, iterations_, best_cost, rate)
        << "\x1b[K" << std::flush;
    return;
  }
  const int decile = static_cast<int>(10LL * done / iterations_);
  if (decile <= last_decile_) return;
  last_decile_ = decile;
  err << format("optimize: iteration %d/%d (%d%%), best J = %.6g, %.0f evaluations/s\n", done,
                iterations_, 10 * decile, best_cost, rate)
      << std::flush;
}

void Progress::finish() {
  if (context_.err_is_terminal && drawn_) *context_.err << '\n' << std::flush;
}

}  // namespace felis::app
