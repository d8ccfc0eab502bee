// Runs the felis binary as a child process for the reliability tests: in a given folder, with
// stdout and stderr captured, a time limit (a hang is a failure, not a stuck test), and optionally
// as an unprivileged user so that file permissions mean something when the tests run as root.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace felis::reliability {

struct Outcome {
  int exit_code = -1;  // -1: killed by a signal or by the time limit
  int signal = 0;
  bool timed_out = false;
  std::string out;
  std::string err;
};

inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

inline void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// The uid/gid of "nobody" (65534 on Debian) for running without root's power over permissions.
inline constexpr int kUnprivilegedId = 65534;

// Runs `program args…` in `folder`. The captured streams go to files outside `folder`, so the
// folder's contents are what the program left there. `unprivileged` drops root first.
inline Outcome run_program(const std::string& program, const std::vector<std::string>& args,
                           const std::filesystem::path& folder, bool unprivileged = false,
                           std::chrono::seconds limit = std::chrono::seconds(60),
                           int signal_after_ms = -1, int signal_number = SIGINT,
                           const std::string& signal_after_err_text = {}) {
  namespace fs = std::filesystem;
  std::string capture_template = (fs::temp_directory_path() / "felis-capture-XXXXXX").string();
  Outcome outcome;
  if (::mkdtemp(capture_template.data()) == nullptr) return outcome;
  const fs::path capture = capture_template;
  const std::string out_path = (capture / "stdout").string();
  const std::string err_path = (capture / "stderr").string();

  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (out_fd < 0 || err_fd < 0 || null_fd < 0) ::_exit(126);
    ::dup2(null_fd, STDIN_FILENO);
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    if (::chdir(folder.c_str()) != 0) ::_exit(126);
    if (unprivileged && ::geteuid() == 0 &&
        (::setgid(kUnprivilegedId) != 0 || ::setuid(kUnprivilegedId) != 0)) {
      ::_exit(126);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }

  auto start = std::chrono::steady_clock::now();
  // The signal's clock starts when stderr shows signal_after_err_text (e.g. that the handler is in
  // place), so a loaded machine cannot make it arrive too early.
  bool armed = signal_after_err_text.empty();
  bool signalled = false;
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (!armed && read_bytes(err_path).find(signal_after_err_text) != std::string::npos) {
      armed = true;
      start = std::chrono::steady_clock::now();
    }
    const auto elapsed = std::chrono::steady_clock::now() - start;
    if (armed && !signalled && signal_after_ms >= 0 &&
        elapsed >= std::chrono::milliseconds(signal_after_ms)) {
      ::kill(pid, signal_number);
      signalled = true;
    }
    if (elapsed > limit) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      outcome.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!outcome.timed_out && WIFEXITED(status)) outcome.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) outcome.signal = WTERMSIG(status);
  outcome.out = read_bytes(out_path);
  outcome.err = read_bytes(err_path);
  fs::remove_all(capture);
  return outcome;
}

// True when this process can run `program` as another user: root, setuid allowed, and the program
// reachable by that user (a clone under /root, mode 0700, is not).
inline bool can_drop_privileges(const std::filesystem::path& folder, const std::string& program) {
  if (::geteuid() != 0) return false;
  const Outcome probe =
      run_program("/bin/sh", {"-c", "test \"$(id -u)\" = 65534 && test -x \"$0\"", program}, folder,
                  true, std::chrono::seconds(10));
  return probe.exit_code == 0;
}

}  // namespace felis::reliability
