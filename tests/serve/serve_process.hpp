// `felis serve` as a child process for the tests: started on a free loopback port in a folder,
// its URL read from its first line, its log kept, stopped with SIGTERM (or killed).
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace felis::serve::testing {

// A fresh, empty DIR/root for one test (DIR named after the test and the process), returned as
// the root; ServeProcess keeps its log beside it.
inline std::filesystem::path fresh_root(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("felis-serve-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "root");
  return dir / "root";
}

class ServeProcess {
 public:
  // env: NAME=VALUE entries set in the child (beside the test's own environment).
  ServeProcess(const std::filesystem::path& root, std::vector<std::string> args,
               const std::vector<std::string>& env = {})
      : log_(root.parent_path() / (root.filename().string() + ".log")) {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const int err = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(err, STDERR_FILENO);
      ::close(out[0]);
      ::close(out[1]);
      if (::chdir(root.c_str()) != 0) ::_exit(126);
      for (const std::string& entry : env) {
        const std::size_t eq = entry.find('=');
        ::setenv(entry.substr(0, eq).c_str(), entry.substr(eq + 1).c_str(), 1);
      }
      std::vector<std::string> all = {FELIS_BINARY, "serve", "--port", "0"};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(FELIS_BINARY, argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    // The URL line, within 60 s (a sanitizer build starts slowly).
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (line.find('\n') == std::string::npos) {
      pollfd ready{out[0], POLLIN, 0};
      if (std::chrono::steady_clock::now() > deadline || ::poll(&ready, 1, 1000) < 0) break;
      if ((ready.revents & (POLLIN | POLLHUP)) == 0) continue;
      char c[256];
      const ssize_t n = ::read(out[0], c, sizeof c);
      if (n <= 0) break;
      line.append(c, static_cast<std::size_t>(n));
    }
    out_fd_ = out[0];
    const std::size_t at = line.find("http://127.0.0.1:");
    const std::size_t token_at = line.find("?token=");
    if (at == std::string::npos || token_at == std::string::npos) {
      throw std::runtime_error("felis serve printed no URL: \"" + line + "\"; log: " + log());
    }
    url_ = line.substr(at, line.find('\n', at) - at);
    port_ = static_cast<unsigned short>(std::stoi(line.substr(at + 17)));
    token_ = url_.substr(url_.find("?token=") + 7);
  }
  ~ServeProcess() { stop(); }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  [[nodiscard]] unsigned short port() const { return port_; }
  [[nodiscard]] const std::string& token() const { return token_; }
  [[nodiscard]] const std::string& url() const { return url_; }
  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] bool alive() const { return pid_ > 0 && ::waitpid(pid_, nullptr, WNOHANG) == 0; }

  // The resident memory now [kB], from /proc.
  [[nodiscard]] long rss_kb() const {
    std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
    }
    return -1;
  }
  [[nodiscard]] std::string log() const {
    std::ifstream in(log_);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // SIGKILL (a crash, the OOM killer: nothing runs after it), then the exit status.
  int kill() {
    if (pid_ <= 0) return exit_;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    ::close(out_fd_);
    exit_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return exit_;
  }
  // SIGTERM, then the exit status (SIGKILL after 30 s).
  int stop() {
    if (pid_ <= 0) return exit_;
    ::kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 300; ++i) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        ::close(out_fd_);
        exit_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return exit_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    ::close(out_fd_);
    exit_ = -1;
    return exit_;
  }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int exit_ = -1;
  std::string url_;
  std::string token_;
  unsigned short port_ = 0;
};

}  // namespace felis::serve::testing
