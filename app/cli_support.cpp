// Shared helpers of the felis commands.
#include "cli_support.hpp"

#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace felis::app {

namespace {

// A signal handler can only talk to the program through a flag like this one (the number of the
// signal that asked to stop, 0 for none): the one piece of global state of the executable, set by
// the handler and read by InterruptGuard.
volatile std::sig_atomic_t interrupt_requested = 0;

extern "C" void on_interrupt(int signal_number) {
  if (interrupt_requested) {
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  interrupt_requested = signal_number;
}

}  // namespace

InterruptGuard::InterruptGuard() {
  interrupt_requested = 0;
  previous_sigint_ = std::signal(SIGINT, on_interrupt);
  previous_sigterm_ = std::signal(SIGTERM, on_interrupt);
}

InterruptGuard::~InterruptGuard() {
  std::signal(SIGINT, previous_sigint_ == SIG_ERR ? SIG_DFL : previous_sigint_);
  std::signal(SIGTERM, previous_sigterm_ == SIG_ERR ? SIG_DFL : previous_sigterm_);
}

bool InterruptGuard::requested() const {
  return interrupt_requested != 0;
}

int InterruptGuard::exit_code() const {
  return 128 + static_cast<int>(interrupt_requested);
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
