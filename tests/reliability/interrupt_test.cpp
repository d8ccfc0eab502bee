// Ctrl+C (SIGINT) and SIGTERM during `felis optimize`: the iteration in progress finishes, the
// session is saved so that it continues exactly, and felis exits non-zero with a message. The
// continued run equals an uninterrupted one of the same total length.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <string>

#include "felis/session.hpp"
#include "felis_process.hpp"

namespace {

namespace fs = std::filesystem;
using felis::reliability::run_program;

const fs::path kSourceDir = FELIS_SOURCE_DIR;

// The session without its wall time, which no two runs share.
std::string without_wall_time(const fs::path& path) {
  felis::Session session = felis::load_session(path);
  if (session.result) session.result->seconds = 0.0;
  return felis::dump_session(session);
}

class InterruptTest : public ::testing::TestWithParam<int> {};

TEST_P(InterruptTest, SavesASessionThatContinuesExactly) {
  const int signal_number = GetParam();
  std::string folder_template = (fs::temp_directory_path() / "felis-interrupt-XXXXXX").string();
  ASSERT_NE(::mkdtemp(folder_template.data()), nullptr);
  const fs::path folder = folder_template;
  fs::copy_file(kSourceDir / "sessions" / "paper.json", folder / "paper.json");

  // Far more iterations than can finish before the signal.
  const auto interrupted =
      run_program(FELIS_BINARY,
                  {"optimize", "paper.json", "--iterations", "10000000", "-o", "interrupted.json"},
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
  EXPECT_LT(done, 10000000);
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

INSTANTIATE_TEST_SUITE_P(Signals, InterruptTest, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return std::string(param_info.param == SIGINT ? "SIGINT" : "SIGTERM");
                         });

}  // namespace
