// The kill-during-save trial (issue 6): a helper process saves two versions of a session over one
// file in a loop; we SIGKILL it at random moments and check that the file is always one of the two
// versions, complete, byte for byte, and loads. Half the kills are aimed: they follow the creation
// of the save's temporary file (seen with inotify), so kills between mkstemp and rename happen on
// any machine, however the time of a save divides between making the text and writing it.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "trial_sessions.hpp"

namespace {

namespace fs = std::filesystem;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool is_temporary_name(const std::string& name) {
  return name.rfind(".session.json.tmp-", 0) == 0;
}

int count_temporary_files(const fs::path& folder) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (is_temporary_name(entry.path().filename().string())) ++count;
  }
  return count;
}

// Waits (at most timeout) until a temporary file of a save is created in the watched folder.
bool wait_for_temporary_file(int watch_fd, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  alignas(inotify_event) char buffer[4096];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd ready{watch_fd, POLLIN, 0};
    if (::poll(&ready, 1, static_cast<int>(left.count())) <= 0) continue;
    const ssize_t n = ::read(watch_fd, buffer, sizeof buffer);
    for (ssize_t at = 0; at < n;) {
      const auto* event = reinterpret_cast<const inotify_event*>(buffer + at);
      if (event->len > 0 && is_temporary_name(event->name)) return true;
      at += static_cast<ssize_t>(sizeof(inotify_event) + event->len);
    }
  }
}

void drain(int watch_fd) {
  alignas(inotify_event) char buffer[4096];
  while (::read(watch_fd, buffer, sizeof buffer) > 0) {
  }
}

// Starts the save loop and returns once its first save is complete.
pid_t start_save_loop(const fs::path& target) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    const std::string target_text = target.string();
    ::execl(FELIS_SAVE_LOOP, FELIS_SAVE_LOOP, target_text.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  char buffer[16] = {};
  const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer - 1);
  ::close(pipe_fds[0]);
  if (n <= 0 || std::string(buffer).rfind("ready", 0) != 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    return -1;
  }
  return pid;
}

TEST(KillDuringSave, FileIsAlwaysTheOldOrTheNewVersion) {
  const std::string versions[2] = {felis::dump_session(felis::reliability::trial_session(0)),
                                   felis::dump_session(felis::reliability::trial_session(1))};
  ASSERT_NE(versions[0], versions[1]);

  std::string folder_template = (fs::temp_directory_path() / "felis-kill-XXXXXX").string();
  ASSERT_NE(::mkdtemp(folder_template.data()), nullptr);
  const fs::path folder = folder_template;
  const fs::path target = folder / "session.json";

  // Kill moments spread over a few save durations, so they land before, inside and between saves.
  const felis::Session sessions[2] = {felis::parse_session(versions[0], "old"),
                                      felis::parse_session(versions[1], "new")};
  const auto start = std::chrono::steady_clock::now();
  constexpr int kTimedSaves = 5;
  for (int k = 0; k < kTimedSaves; ++k) felis::save_session_atomic(sessions[k % 2], target);
  const double save_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / kTimedSaves;
  std::mt19937_64 random(20261214);
  std::uniform_real_distribution<double> delay(0.0, 4.0 * save_seconds);

  const int watch_fd = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  ASSERT_GE(watch_fd, 0) << "inotify_init1 failed";
  ASSERT_GE(::inotify_add_watch(watch_fd, folder.c_str(), IN_CREATE), 0);

  constexpr int kTrials = 200;
  int damaged = 0;
  int old_version = 0;
  int new_version = 0;
  int killed_mid_save = 0;
  int aimed = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const pid_t pid = start_save_loop(target);
    ASSERT_GT(pid, 0) << "the save loop " << FELIS_SAVE_LOOP << " did not start";
    if (trial % 2 == 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(delay(random)));
    } else {
      // Aimed: drop the events of the saves before now, then kill as the next save's temporary
      // file appears.
      drain(watch_fd);
      if (wait_for_temporary_file(watch_fd, std::chrono::seconds(30))) ++aimed;
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "trial " << trial << ": the save loop ended by itself (status " << status << ")";

    const std::string text = read_bytes(target);
    if (text == versions[0]) {
      ++old_version;
    } else if (text == versions[1]) {
      ++new_version;
    } else {
      ++damaged;
      ADD_FAILURE() << "trial " << trial << ": the file is neither version (" << text.size()
                    << " bytes)";
    }
    EXPECT_NO_THROW(felis::load_session(target)) << "trial " << trial;
    // A temporary file left behind means the kill landed between mkstemp and rename.
    const int leftovers = count_temporary_files(folder);
    if (leftovers > 0) ++killed_mid_save;
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (entry.path() != target) fs::remove(entry.path());
    }
  }
  ::close(watch_fd);
  fs::remove_all(folder);

  std::cout << "kill-during-save: " << kTrials << " trials (" << aimed << " aimed), " << damaged
            << " damaged, " << old_version << " old and " << new_version << " new version, "
            << killed_mid_save << " killed inside a save (save ≈ " << save_seconds * 1e3 << " ms, "
            << versions[0].size() << " bytes)\n";
  RecordProperty("trials", kTrials);
  RecordProperty("damaged", damaged);
  RecordProperty("killed_mid_save", killed_mid_save);
  EXPECT_EQ(damaged, 0);
  // The trial means something only if kills landed between mkstemp and rename and both versions
  // were seen. The random kills land there rarely where making the JSON text (before the temporary
  // file exists) dominates a save: 1 of 200 under ASan on CI's loaded machine. The aimed kills land
  // there unless the save writes, syncs and renames its 300 kB before the signal arrives.
  EXPECT_EQ(aimed, kTrials / 2);
  EXPECT_GE(killed_mid_save, kTrials / 20);
  EXPECT_GT(old_version, 0);
  EXPECT_GT(new_version, 0);
}

}  // namespace
