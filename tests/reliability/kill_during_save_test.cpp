// The kill-during-save trial (issue 6): a helper process saves two versions of a session over one
// file in a loop; we SIGKILL it at random moments and check that the file is always one of the two
// versions, complete, byte for byte, and loads.
#include <gtest/gtest.h>
#include <signal.h>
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

int count_temporary_files(const fs::path& folder) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().filename().string().rfind(".session.json.tmp-", 0) == 0) ++count;
  }
  return count;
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

  constexpr int kTrials = 200;
  int damaged = 0;
  int old_version = 0;
  int new_version = 0;
  int killed_mid_save = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const pid_t pid = start_save_loop(target);
    ASSERT_GT(pid, 0) << "the save loop " << FELIS_SAVE_LOOP << " did not start";
    std::this_thread::sleep_for(std::chrono::duration<double>(delay(random)));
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
  fs::remove_all(folder);

  std::cout << "kill-during-save: " << kTrials << " trials, " << damaged << " damaged, "
            << old_version << " old and " << new_version << " new version, " << killed_mid_save
            << " killed inside a save (save ≈ " << save_seconds * 1e3 << " ms, "
            << versions[0].size() << " bytes)\n";
  RecordProperty("trials", kTrials);
  RecordProperty("damaged", damaged);
  RecordProperty("killed_mid_save", killed_mid_save);
  EXPECT_EQ(damaged, 0);
  // The trial means something only if kills landed between mkstemp and rename and both versions
  // were seen. Without sanitizers about half the kills land there; under ASan, where writing the
  // JSON text (before the temporary file exists) dominates a save, about one in fifteen; under
  // TSan one in fifty (4 of 200 on a loaded machine).
  EXPECT_GE(killed_mid_save, kTrials / 100);
  EXPECT_GT(old_version, 0);
  EXPECT_GT(new_version, 0);
}

}  // namespace
