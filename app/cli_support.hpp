// Helpers the felis commands share: loading a session with --set edits, output checks, number
// formatting and progress reporting.
#pragma once

#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "context.hpp"
#include "felis/io/files.hpp"
#include "felis/session/parameters.hpp"
#include "felis/session/session.hpp"

namespace felis::app {

// Adds `--set KEY=VALUE` (repeatable) to a command; the help lists where to find the keys.
void add_set_option(CLI::App& command, std::vector<std::string>& assignments);

// Applies the --set assignments in order. When the session holds a swarm and one of them changes
// the cost function, its dimension or the random stream, that is refused unless allow_reset (the
// result is then dropped).
void apply_settings(Session& session, const std::vector<std::string>& assignments,
                    bool allow_reset);

// Throws SessionError when `path` cannot be written by the safe writer (a missing or read-only
// folder, a directory, a link, a device, one of `inputs`: felis/io/files.hpp), so a long run does
// not end in a failed save.
void check_writable(const std::filesystem::path& path, const io::Inputs& inputs = {});

// The identity of each existing file among paths: the inputs an output must not replace.
io::Inputs inputs_of(std::initializer_list<std::filesystem::path> paths);

// printf-style formatting into a std::string.
std::string format(const char* pattern, ...) __attribute__((format(printf, 1, 2)));

// "[2.4410, -7.4970, …]" with the given printf precision.
std::string vector_text(const State& v, int precision);

// The signals of a run, while alive. The first SIGINT, SIGTERM or SIGHUP raises stop_flag(), which
// the engine looks at between evaluations: the unfinished iteration (or polish round) is discarded
// and the session saved, so it continues exactly. A further signal only prints that felis is
// already stopping and saving: it never ends felis before the save. SIGPIPE is ignored, so a closed
// stdout or stderr makes writes fail instead of ending felis before the save. The previous
// dispositions are restored on destruction.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  [[nodiscard]] bool requested() const;
  // Raised by the first signal; for Pso::step, MethodDriver::advance and the like.
  [[nodiscard]] const std::atomic<bool>* stop_flag() const;
  // What a shell reports for the signal that stopped the run: 128 + its number (130 for Ctrl-C,
  // 143 for SIGTERM). Only meaningful once requested().
  [[nodiscard]] int exit_code() const;

 private:
  struct sigaction previous_sigint_ {};
  struct sigaction previous_sigterm_ {};
  struct sigaction previous_sighup_ {};
  struct sigaction previous_sigpipe_ {};
};

// What 128 + SIGPIPE says to a shell: the output was a closed pipe (the session is saved anyway).
inline constexpr int kClosedPipeExitCode = 128 + SIGPIPE;

// The progress of an optimisation on stderr: a bar redrawn in place on a terminal, otherwise one
// plain line every 10 %.
class Progress {
 public:
  Progress(const Context& context, int iterations);
  void update(int done, double best_cost, std::int64_t evaluations);
  void finish();

 private:
  const Context& context_;
  int iterations_;
  int last_decile_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  bool drawn_ = false;
};

}  // namespace felis::app
