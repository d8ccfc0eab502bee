// `felis optimize` against what can end a run early: Ctrl+C (SIGINT) and SIGTERM at any moment (the
// unfinished iteration is discarded, the session is saved and continues exactly; a second signal
// waits for the save), a closed stdout or stderr (the session is still saved), and settings that
// make the swarm diverge (what is written still loads and continues).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "felis/pso.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis_process.hpp"
#include "slow_problem.hpp"

namespace {

namespace fs = std::filesystem;
using felis::reliability::read_bytes;
using felis::reliability::run_program;

const fs::path kSourceDir = FELIS_SOURCE_DIR;

// The session without its wall time, which no two runs share.
std::string without_wall_time(const fs::path& path) {
  felis::Session session = felis::load_session(path);
  if (session.result) session.result->seconds = 0.0;
  return felis::dump_session(session);
}

// An empty folder holding a copy of sessions/paper.json, removed with the fixture.
class OptimizeRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string folder_template = (fs::temp_directory_path() / "felis-interrupt-XXXXXX").string();
    ASSERT_NE(::mkdtemp(folder_template.data()), nullptr);
    folder_ = folder_template;
    fs::copy_file(kSourceDir / "sessions" / "paper.json", folder_ / "paper.json");
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

// The slow problem (slow_problem.hpp) as `--set` options, and as a session.
std::vector<std::string> slow_problem_options() {
  std::vector<std::string> options;
  for (const std::string& setting : felis::test::kSlowProblemSettings) {
    options.insert(options.end(), {"--set", setting});
  }
  return options;
}
const std::vector<std::string> kSlowProblem = slow_problem_options();

felis::Session slow_session(const fs::path& folder) {
  felis::Session session = felis::load_session(folder / "paper.json");
  for (const std::string& setting : felis::test::kSlowProblemSettings) {
    felis::apply_setting(session, setting);
  }
  return session;
}

// The slow problem with a stored swarm at iteration 3, written without running it (its costs are
// made up: the PSO only compares them). Continuing it costs a whole slow iteration.
void write_slow_session_with_swarm(const fs::path& folder) {
  felis::Session session = slow_session(folder);
  const felis::Swarm swarm = felis::test::made_up_swarm(session, 12, 3);
  felis::RunResult result;
  result.cost = swarm.global_best_cost;
  result.history = swarm.history;
  result.iterations = swarm.iteration;
  result.evaluations = swarm.evaluations;
  result.swarm = swarm;
  session.result = result;
  felis::save_session_atomic(session, folder / "slow.json");
}

// A felis process whose stdout and stderr go to files, or to a pipe nobody reads (closed).
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& folder, bool close_out,
        bool close_err) {
    std::string capture_template = (fs::temp_directory_path() / "felis-capture-XXXXXX").string();
    if (::mkdtemp(capture_template.data()) == nullptr) return;
    capture_ = capture_template;
    int closed_pipe[2] = {-1, -1};
    if (::pipe(closed_pipe) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      const int out_fd =
          close_out ? closed_pipe[1]
                    : ::open((capture_ / "stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
      const int err_fd =
          close_err ? closed_pipe[1]
                    : ::open((capture_ / "stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
      ::close(closed_pipe[0]);
      const int null_fd = ::open("/dev/null", O_RDONLY);
      if (out_fd < 0 || err_fd < 0 || null_fd < 0 || ::chdir(folder.c_str()) != 0) ::_exit(126);
      ::dup2(null_fd, STDIN_FILENO);
      ::dup2(out_fd, STDOUT_FILENO);
      ::dup2(err_fd, STDERR_FILENO);
      std::vector<char*> argv = {const_cast<char*>(FELIS_BINARY)};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(FELIS_BINARY, argv.data());
      ::_exit(127);
    }
    ::close(closed_pipe[0]);  // no reader is left: the pipe is closed for the child
    ::close(closed_pipe[1]);
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (!capture_.empty()) fs::remove_all(capture_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  [[nodiscard]] std::string err() const { return read_bytes(capture_ / "stderr"); }
  void signal(int number) const { ::kill(pid_, number); }

  // Waits until stderr shows `text`; false after `limit`, or when felis ended first.
  bool wait_for(const std::string& text, std::chrono::seconds limit) const {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      if (err().find(text) != std::string::npos) return true;
      siginfo_t info{};
      if (::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) != 0 ||
          info.si_pid != 0) {
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  // The exit code (-1 when a signal ended felis: then signal_number is set), or -2 when felis was
  // still running after `limit` (it is then killed: a hang is a failure).
  int wait_exit(std::chrono::seconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > end) return -2;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    reaped_ = true;
    if (WIFSIGNALED(status)) signal_number = WTERMSIG(status);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  int signal_number = 0;

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  fs::path capture_;
};

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class InterruptTest : public ::testing::TestWithParam<int> {};

TEST_P(InterruptTest, SavesASessionThatContinuesExactly) {
  const int signal_number = GetParam();
  std::string folder_template = (fs::temp_directory_path() / "felis-interrupt-XXXXXX").string();
  ASSERT_NE(::mkdtemp(folder_template.data()), nullptr);
  const fs::path folder = folder_template;
  fs::copy_file(kSourceDir / "sessions" / "paper.json", folder / "paper.json");

  // Far more iterations than can finish before the signal.
  const auto interrupted = run_program(
      FELIS_BINARY, {"optimize", "paper.json", "--iterations", "1000000", "-o", "interrupted.json"},
      folder, false, std::chrono::seconds(300), 1000, signal_number, "Ctrl-C");
  ASSERT_FALSE(interrupted.timed_out) << "felis did not stop on the signal";
  // What shells give for a process the signal ended: 128 + its number (130 SIGINT, 143 SIGTERM).
  EXPECT_EQ(interrupted.exit_code, 128 + signal_number) << interrupted.err;
  EXPECT_NE(interrupted.err.find("interrupted"), std::string::npos) << interrupted.err;
  ASSERT_TRUE(fs::exists(folder / "interrupted.json")) << interrupted.err;
  const felis::Session saved = felis::load_session(folder / "interrupted.json");
  ASSERT_TRUE(saved.result && saved.result->swarm);
  const int done = saved.result->swarm->iteration;
  EXPECT_GT(done, 0);
  EXPECT_LT(done, 1000000);
  EXPECT_EQ(saved.result->iterations, done);

  // Continue the interrupted run, and run the same total without interruption.
  constexpr int kMore = 7;
  const auto continued =
      run_program(FELIS_BINARY,
                  {"optimize", "interrupted.json", "--iterations", std::to_string(kMore)}, folder);
  ASSERT_EQ(continued.exit_code, 0) << continued.err;
  const auto uninterrupted = run_program(FELIS_BINARY,
                                         {"optimize", "paper.json", "--iterations",
                                          std::to_string(done + kMore), "-o", "uninterrupted.json"},
                                         folder);
  ASSERT_EQ(uninterrupted.exit_code, 0) << uninterrupted.err;
  EXPECT_EQ(without_wall_time(folder / "interrupted.json"),
            without_wall_time(folder / "uninterrupted.json"));
  // The input was never touched.
  EXPECT_EQ(felis::reliability::read_bytes(folder / "paper.json"),
            felis::reliability::read_bytes(kSourceDir / "sessions" / "paper.json"));
  fs::remove_all(folder);
}

// A signal while a new swarm is being initialised (minutes for these settings): felis stops within
// an evaluation, writes nothing (there is no whole iteration to save) and says so.
TEST_P(InterruptTest, DuringTheSwarmsInitialisationWritesNothing) {
  const int signal_number = GetParam();
  std::string folder_template = (fs::temp_directory_path() / "felis-interrupt-XXXXXX").string();
  ASSERT_NE(::mkdtemp(folder_template.data()), nullptr);
  const fs::path folder = folder_template;
  fs::copy_file(kSourceDir / "sessions" / "paper.json", folder / "paper.json");
  const auto run = run_program(
      FELIS_BINARY,
      joined({"optimize", "paper.json", "--iterations", "5", "-o", "out.json"}, kSlowProblem),
      folder, false, std::chrono::seconds(120), 300, signal_number, "Ctrl-C");
  ASSERT_FALSE(run.timed_out) << "felis did not stop on the signal: " << run.err;
  EXPECT_EQ(run.exit_code, 128 + signal_number) << run.err;
  EXPECT_NE(run.err.find("optimize: interrupted while initialising the swarm; nothing written "
                         "(paper.json is unchanged)"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(folder / "out.json"));
  EXPECT_EQ(read_bytes(folder / "paper.json"), read_bytes(kSourceDir / "sessions" / "paper.json"));
  fs::remove_all(folder);
}

// SIGHUP: the terminal closed (an ssh connection dropped); it used to end felis without saving.
INSTANTIATE_TEST_SUITE_P(Signals, InterruptTest, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return std::string(param_info.param == SIGINT    ? "SIGINT"
                                              : param_info.param == SIGTERM ? "SIGTERM"
                                                                            : "SIGHUP");
                         });

// The CSV's rows without their last column (wall seconds, which no two runs share).
std::vector<std::string> rows_without_seconds(const fs::path& csv) {
  std::vector<std::string> rows;
  std::istringstream in(read_bytes(csv));
  for (std::string line; std::getline(in, line);) rows.push_back(line.substr(0, line.rfind(',')));
  return rows;
}

// Ctrl-C during a study keeps the points that finished: their rows are written and equal those
// of an uninterrupted study of the same seeds (it used to end the study writing nothing, however
// long it had run).
TEST_F(OptimizeRunTest, AStudyStoppedByCtrlCKeepsItsFinishedPoints) {
  const std::vector<std::string> study = {
      "study", "seeds", "paper.json", "--iterations", "2000", "--threads", "1", "--method", "pso"};
  const auto interrupted =
      run_program(FELIS_BINARY, joined(study, {"--seeds", "1..4", "--out", "stopped"}), folder_,
                  false, std::chrono::seconds(300), 0, SIGINT, "1 of 4 points done");
  ASSERT_FALSE(interrupted.timed_out) << interrupted.err;
  EXPECT_EQ(interrupted.exit_code, 130) << interrupted.err;
  const std::vector<std::string> kept = rows_without_seconds(folder_ / "stopped" / "seeds.csv");
  ASSERT_GE(kept.size(), 2u) << interrupted.err;  // the header and at least seed 1
  const std::size_t finished = kept.size() - 1;
  EXPECT_LT(finished, 4u);
  EXPECT_NE(interrupted.err.find("study seeds: interrupted: " + std::to_string(finished) +
                                 " of 4 points finished"),
            std::string::npos)
      << interrupted.err;
  EXPECT_TRUE(fs::exists(folder_ / "stopped" / "seeds.png"));
  const auto whole = run_program(
      FELIS_BINARY, joined(study, {"--seeds", "1.." + std::to_string(finished), "--out", "whole"}),
      folder_, false, std::chrono::seconds(300));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_EQ(kept, rows_without_seconds(folder_ / "whole" / "seeds.csv"));
}

// SIGTERM before any point finished: nothing written, and the --out folder the study made is gone.
TEST_F(OptimizeRunTest, AStudyStoppedBeforeAPointFinishedLeavesNoFolder) {
  const felis::Session slow = slow_session(folder_);
  felis::save_session_atomic(slow, folder_ / "slow.json");
  const auto run = run_program(FELIS_BINARY,
                               {"study", "seeds", "slow.json", "--seeds", "1..2", "--iterations",
                                "3", "--method", "pso", "--out", "made/here"},
                               folder_, false, std::chrono::seconds(120), 200, SIGTERM, "Ctrl-C");
  ASSERT_FALSE(run.timed_out) << run.err;
  EXPECT_EQ(run.exit_code, 143) << run.err;
  EXPECT_NE(run.err.find("study seeds: interrupted before a point finished; nothing written"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(folder_ / "made"));
  EXPECT_EQ(felis::dump_session(felis::load_session(folder_ / "slow.json")),
            felis::dump_session(slow));
}

// Ctrl-C in the middle of an iteration that takes minutes: felis stops within an evaluation and
// saves the swarm as it was before that iteration (the unfinished one is discarded), so the
// continued run equals an uninterrupted one: the saved swarm is the input's, bit for bit.
TEST_F(OptimizeRunTest, InterruptInTheMiddleOfAnIterationDiscardsIt) {
  write_slow_session_with_swarm(folder_);
  Child child({"optimize", "slow.json", "--iterations", "2", "-o", "out.json"}, folder_, false,
              false);
  ASSERT_TRUE(child.wait_for("Ctrl-C", std::chrono::seconds(60))) << child.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  child.signal(SIGINT);
  const int exit_code = child.wait_exit(std::chrono::seconds(60));
  ASSERT_NE(exit_code, -2) << "felis did not stop within the iteration: " << child.err();
  EXPECT_EQ(exit_code, 130) << child.err();
  EXPECT_NE(child.err().find("interrupted after 0 of 2 iterations"), std::string::npos)
      << child.err();
  ASSERT_TRUE(fs::exists(folder_ / "out.json")) << child.err();
  const felis::Session in = felis::load_session(folder_ / "slow.json");
  const felis::Session out = felis::load_session(folder_ / "out.json");
  ASSERT_TRUE(out.result && out.result->swarm);
  EXPECT_TRUE(*out.result->swarm == *in.result->swarm);
  EXPECT_EQ(out.result->iterations, 3);
}

// A second signal while felis stops (here SIGTERM right behind SIGINT, both delivered at once
// after SIGCONT) does not end it before the save: it says so and the session is saved as after
// one signal.
TEST_F(OptimizeRunTest, ASecondSignalWaitsForTheSave) {
  write_slow_session_with_swarm(folder_);
  Child child({"optimize", "slow.json", "--iterations", "2", "-o", "out.json"}, folder_, false,
              false);
  ASSERT_TRUE(child.wait_for("Ctrl-C", std::chrono::seconds(60))) << child.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  child.signal(SIGSTOP);
  child.signal(SIGINT);
  child.signal(SIGTERM);
  child.signal(SIGCONT);
  const int exit_code = child.wait_exit(std::chrono::seconds(60));
  ASSERT_NE(exit_code, -2) << "felis did not stop: " << child.err();
  EXPECT_TRUE(exit_code == 130 || exit_code == 143)
      << exit_code << " (signal " << child.signal_number << "): " << child.err();
  EXPECT_NE(child.err().find("optimize: already stopping: the session is saved once the current "
                             "evaluations end"),
            std::string::npos)
      << child.err();
  ASSERT_TRUE(fs::exists(folder_ / "out.json")) << child.err();
  const felis::Session in = felis::load_session(folder_ / "slow.json");
  const felis::Session out = felis::load_session(folder_ / "out.json");
  ASSERT_TRUE(out.result && out.result->swarm);
  EXPECT_TRUE(*out.result->swarm == *in.result->swarm);
}

// stdout and stderr a pipe nobody reads (`felis optimize s.json 2>&1 | head -c0`): the first
// progress line would end felis by SIGPIPE before the save. The run goes on, the session is saved,
// and felis exits 141 (128 + SIGPIPE, as a shell reports a program a closed pipe ended).
TEST_F(OptimizeRunTest, ClosedStdoutAndStderrStillSaveTheSession) {
  Child child({"optimize", "paper.json", "--iterations", "300", "-o", "out.json"}, folder_, true,
              true);
  const int exit_code = child.wait_exit(std::chrono::seconds(120));
  EXPECT_EQ(exit_code, 141) << "signal " << child.signal_number;
  ASSERT_TRUE(fs::exists(folder_ / "out.json"));
  const felis::Session out = felis::load_session(folder_ / "out.json");
  ASSERT_TRUE(out.result && out.result->swarm);
  EXPECT_EQ(out.result->swarm->iteration, 300);
}

// Only stdout closed (`felis optimize s.json | head -c0`): the summary is lost, which stderr says.
TEST_F(OptimizeRunTest, ClosedStdoutSaysTheSessionIsSaved) {
  Child child({"optimize", "paper.json", "--iterations", "30", "-o", "out.json"}, folder_, true,
              false);
  const int exit_code = child.wait_exit(std::chrono::seconds(120));
  EXPECT_EQ(exit_code, 141) << "signal " << child.signal_number << ": " << child.err();
  EXPECT_NE(child.err().find("optimize: stdout is closed (a broken pipe): output was lost, but the "
                             "session is saved in out.json"),
            std::string::npos)
      << child.err();
  const felis::Session out = felis::load_session(folder_ / "out.json");
  ASSERT_TRUE(out.result && out.result->swarm);
  EXPECT_EQ(out.result->swarm->iteration, 30);
}

// Settings outside the PSO's stability region (ω = 1.1, or c1 = c2 = 10) make the swarm diverge:
// felis warns, and what it writes loads and continues (it used to hold nulls, for ∞ and NaN).
TEST_F(OptimizeRunTest, DivergingSettingsWriteASessionThatLoadsAndContinues) {
  const std::vector<std::vector<std::string>> runs = {
      {"--set", "optimizer.pso.inertia=1.1", "--iterations", "10000"},
      {"--set", "optimizer.pso.cognitive=10", "--set", "optimizer.pso.social=10", "--iterations",
       "3000", "--method", "pso+polish", "--set",
       "optimizer.polish.handover_window=0"}};  // all 3000 iterations, not a hand-over at 50
  for (const std::vector<std::string>& settings : runs) {
    const auto run =
        run_program(FELIS_BINARY, joined({"optimize", "paper.json", "-o", "d.json"}, settings),
                    folder_, false, std::chrono::seconds(300));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.err.find("lie outside PSO's stability region"), std::string::npos) << run.err;
    const auto validate = run_program(FELIS_BINARY, {"validate", "d.json"}, folder_);
    EXPECT_EQ(validate.exit_code, 0) << validate.err;
    const felis::Session diverged = felis::load_session(folder_ / "d.json");
    ASSERT_TRUE(diverged.result && diverged.result->swarm);
    EXPECT_LE(diverged.result->swarm->positions.cwiseAbs().maxCoeff(), felis::kCoefficientLimit);
    const auto continued =
        run_program(FELIS_BINARY, {"optimize", "d.json", "--iterations", "5"}, folder_);
    EXPECT_EQ(continued.exit_code, 0) << continued.err;
    EXPECT_EQ(felis::load_session(folder_ / "d.json").result->swarm->iteration,
              diverged.result->swarm->iteration + 5);
    fs::remove(folder_ / "d.json");
  }
}

}  // namespace
