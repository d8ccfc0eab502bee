// Outputs through the one safe writer, seen from the felis binary: two optimisations of one
// session exclude each other instead of losing iterations, a full disk is exit 2 with one line
// and leaves nothing behind, an interrupted animation leaves no temporary file and no ffmpeg,
// and a frame folder is replaced whole.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "felis/session/files.hpp"
#include "felis_process.hpp"

namespace {

namespace fs = std::filesystem;
using felis::reliability::run_program;

const fs::path kSourceDir = FELIS_SOURCE_DIR;

class OutputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string name = (fs::temp_directory_path() / "felis-outputs-XXXXXX").string();
    ASSERT_NE(::mkdtemp(name.data()), nullptr);
    dir = name;
    fs::copy_file(kSourceDir / "sessions" / "paper.json", dir / "paper.json");
  }
  void TearDown() override {
    if (mounted) ::umount2(full.c_str(), MNT_DETACH);
    fs::remove_all(dir);
  }
  std::vector<std::string> names(const fs::path& folder) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(folder))
      out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  // A 256 KiB file system, full but for a few KiB, at dir/full (root only).
  bool mount_full_disk() {
    full = dir / "full";
    fs::create_directory(full);
    if (::geteuid() != 0 || ::mount("tmpfs", full.c_str(), "tmpfs", 0, "size=256k") != 0) {
      return false;
    }
    mounted = true;
    felis::reliability::write_bytes(full / "filler", std::string(256 * 1024 - 8192, 'x'));
    felis::reliability::write_bytes(full / "filler2", std::string(4096, 'x'));
    return true;
  }
  fs::path dir;
  fs::path full;
  bool mounted = false;
};

TEST_F(OutputsTest, ASessionBeingOptimisedIsRefusedNamingWhoHoldsIt) {
  // This process holds the lock felis takes: the refusal names it.
  const int fd = ::open((dir / "paper.json").c_str(), O_RDONLY);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  const auto outcome =
      run_program(FELIS_BINARY, {"optimize", "paper.json", "--iterations", "3"}, dir);
  ::close(fd);
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_NE(outcome.err.find("felis: error: paper.json: is being optimised by process " +
                             std::to_string(::getpid()) + " ("),
            std::string::npos)
      << outcome.err;
  EXPECT_NE(outcome.err.find("; wait for it to finish, or write elsewhere with -o\n"),
            std::string::npos);
  EXPECT_EQ(std::count(outcome.err.begin(), outcome.err.end(), '\n'), 1);
  EXPECT_EQ(felis::reliability::read_bytes(dir / "paper.json"),
            felis::reliability::read_bytes(kSourceDir / "sessions" / "paper.json"));
}

TEST_F(OutputsTest, ConcurrentRunsOnOneSessionLoseNoIteration) {
  // Four writers, each 8 runs of 20 iterations on one session in place, retrying when refused:
  // every iteration is kept (before the lock, 4 × 15 × 20 kept 940 of 1200).
  constexpr int kWriters = 4;
  constexpr int kRuns = 8;
  constexpr int kIterations = 20;
  std::vector<std::thread> writers;
  std::vector<int> refused(kWriters, 0);
  std::vector<std::string> failures(kWriters);
  for (int w = 0; w < kWriters; ++w) {
    writers.emplace_back([&, w] {
      for (int run = 0; run < kRuns;) {
        const auto outcome = run_program(
            FELIS_BINARY, {"optimize", "paper.json", "--iterations", std::to_string(kIterations)},
            dir);
        if (outcome.exit_code == 0) {
          ++run;
        } else if (outcome.exit_code == 2 &&
                   outcome.err.find("is being optimised by") != std::string::npos) {
          ++refused[w];
        } else {
          failures[w] = outcome.err;
          return;
        }
      }
    });
  }
  for (std::thread& t : writers) t.join();
  for (const std::string& f : failures) EXPECT_EQ(f, "");
  const felis::Session session = felis::load_session(dir / "paper.json");
  ASSERT_TRUE(session.result && session.result->swarm);
  EXPECT_EQ(session.result->swarm->iteration, kWriters * kRuns * kIterations);
  int total_refused = 0;
  for (int r : refused) total_refused += r;
  RecordProperty("refused", total_refused);
}

TEST_F(OutputsTest, AFullDiskIsExitTwoWithOneLineAndLeavesNothingBehind) {
  if (!mount_full_disk()) GTEST_SKIP() << "needs root to mount a small tmpfs";
  felis::reliability::write_bytes(full / "old.json", "old session");
  const std::vector<std::string> before = names(full);
  struct Case {
    std::vector<std::string> args;
    std::string output;
  };
  const std::vector<Case> cases = {
      {{"optimize", "paper.json", "--iterations", "2", "-o", "full/old.json"}, "full/old.json"},
      {{"simulate", "paper.json", "--csv", "full/t.csv"}, "full/t.csv"},
      {{"render", "paper.json", "-o", "full/x.png", "--backend", "headless"}, "full/x.png"},
      {{"render", "paper.json", "--animate", "--fps", "5", "-o", "full/frames", "--backend",
        "headless"},
       "full/frames"},
  };
  for (const Case& c : cases) {
    const auto outcome = run_program(FELIS_BINARY, c.args, dir);
    EXPECT_EQ(outcome.exit_code, 2) << c.output << ": " << outcome.err;
    // The error line (a sanitizer build prints its statistics after it).
    const std::size_t at = outcome.err.find("felis: error: ");
    ASSERT_NE(at, std::string::npos) << outcome.err;
    const std::string last = outcome.err.substr(at, outcome.err.find('\n', at) - at);
    EXPECT_EQ(last.rfind("felis: error: " + c.output + ": ", 0), 0u) << outcome.err;
    EXPECT_NE(last.find("No space left on device"), std::string::npos) << outcome.err;
    EXPECT_EQ(names(full), before) << c.output << " left something behind";
    EXPECT_EQ(felis::reliability::read_bytes(full / "old.json"), "old session");
  }
}

// Children of felis that outlive it are reparented to us (a subreaper). Reaps the ones that end
// within 3 s (ffmpeg killed with a killed felis becomes our zombie) and returns how many are
// still running then (and kills those).
int children_still_running() {
  for (int i = 0; i < 30; ++i) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) continue;
    if (pid < 0) return 0;  // ECHILD: none left
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  int running = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string stat = felis::reliability::read_bytes(e.path() / "stat");
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(stat.substr(close + 2));
    std::string state;
    long parent = 0;
    fields >> state >> parent;
    if (parent == ::getpid() && state != "Z") {
      ++running;
      ::kill(std::stoi(e.path().filename().string()), SIGKILL);
    }
  }
  while (::waitpid(-1, nullptr, WNOHANG) > 0) {
  }
  return running;
}

TEST_F(OutputsTest, AnInterruptedAnimationLeavesNoTemporaryFileAndNoFfmpeg) {
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  for (const int signal_number : {SIGTERM, SIGINT}) {
    const auto outcome =
        run_program(FELIS_BINARY,
                    {"render", "paper.json", "--animate", "--fps", "60", "--size", "320x200", "-o",
                     "flip.gif", "--backend", "headless"},
                    dir, false, std::chrono::seconds(120), 300, signal_number, "frame 1/");
    EXPECT_EQ(outcome.exit_code, 128 + signal_number) << outcome.err;
    EXPECT_NE(outcome.err.find("interrupted after"), std::string::npos) << outcome.err;
    EXPECT_EQ(names(dir), std::vector<std::string>{"paper.json"});
    EXPECT_EQ(children_still_running(), 0) << "ffmpeg outlived felis";
  }
  // Killed outright, felis cannot clean up its temporary file, but ffmpeg still dies with it.
  const auto killed = run_program(FELIS_BINARY,
                                  {"render", "paper.json", "--animate", "--fps", "60", "--size",
                                   "320x200", "-o", "flip.gif", "--backend", "headless"},
                                  dir, false, std::chrono::seconds(120), 300, SIGKILL, "frame 1/");
  EXPECT_EQ(killed.signal, SIGKILL);
  EXPECT_EQ(children_still_running(), 0) << "ffmpeg outlived a killed felis";
  EXPECT_FALSE(fs::exists(dir / "flip.gif"));
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
}

TEST_F(OutputsTest, AnAnimationIsWrittenWhenFelisStartsWithOnlyItsThreeStreams) {
  // From a shell, felis starts with descriptors 0-2 only, so the temporary file is descriptor 3,
  // the one ffmpeg is told to write: dup2(3, 3) kept its close-on-exec flag and every GIF and MP4
  // failed with "file:/dev/fd/3: No such file or directory". (run_program's own descriptors hid
  // it: they hold 3.)
  for (const std::string name : {"flip.gif", "flip.mp4"}) {
    const auto outcome =
        run_program("/bin/sh",
                    {"-c", "exec 3>&- 4>&- 5>&- 6>&- 7>&- 8>&- 9>&-; exec \"$0\" \"$@\"",
                     FELIS_BINARY, "render", "paper.json", "--animate", "--fps", "1", "--size",
                     "160x100", "-o", name, "--backend", "headless"},
                    dir);
    EXPECT_EQ(outcome.exit_code, 0) << outcome.err;
    const std::string bytes = felis::reliability::read_bytes(dir / name);
    if (name == "flip.gif") {
      EXPECT_EQ(bytes.substr(0, 4), "GIF8");
    } else {
      EXPECT_TRUE(bytes.size() >= 8 && bytes.compare(4, 4, "ftyp") == 0) << "not an MP4";
    }
  }
  EXPECT_EQ(names(dir), (std::vector<std::string>{"flip.gif", "flip.mp4", "paper.json"}));
}

TEST_F(OutputsTest, FramesReplaceAnEarlierRunsFramesWhole) {
  const std::vector<std::string> base = {"render", "paper.json", "--animate", "--size",   "160x100",
                                         "-o",     "frames",     "--backend", "headless", "--fps"};
  std::vector<std::string> args = base;
  args.push_back("4");
  ASSERT_EQ(run_program(FELIS_BINARY, args, dir).exit_code, 0);
  const std::size_t many = names(dir / "frames").size();
  args = base;
  args.push_back("1");
  ASSERT_EQ(run_program(FELIS_BINARY, args, dir).exit_code, 0);
  const std::size_t few = names(dir / "frames").size();
  EXPECT_GT(many, few);
  EXPECT_EQ(few, 3u) << "T = 2.5 s at 1 fps: frames at 0, 1 and 2 s";
  EXPECT_EQ(names(dir), (std::vector<std::string>{"frames", "paper.json"}));
}

}  // namespace
