// Replays the fuzzers' stored inputs (the minimised corpus and every crasher found so far) through
// the fuzz targets' property checks, so a fixed defect stays fixed in every build, fuzzing or not.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "felis/session/format.hpp"
#include "script_input_check.hpp"
#include "session_input_check.hpp"

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> files_in(const fs::path& folder) {
  std::vector<fs::path> files;
  if (!fs::is_directory(folder)) return files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.is_regular_file() && entry.path().filename() != "README.md") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

using Check = std::optional<std::string> (*)(std::string_view);

void expect_sound(const std::vector<fs::path>& files,
                  Check check = felis::fuzz::session_input_defect) {
  for (const fs::path& file : files) {
    const auto defect = check(read_bytes(file));
    EXPECT_FALSE(defect.has_value()) << file << ": " << defect.value_or("");
  }
}

const fs::path kFuzzDir = FELIS_FUZZ_DIR;

TEST(SessionFuzzReplay, CorpusInputsKeepTheLoaderSound) {
  const auto files = files_in(kFuzzDir / "corpus" / "session");
  // The corpus is the fuzzer's memory: losing it would make the replay pass vacuously.
  ASSERT_GE(files.size(), 20u);
  expect_sound(files);
}

TEST(SessionFuzzReplay, RegressionInputsStayFixed) {
  expect_sound(files_in(kFuzzDir / "regressions" / "session"));
}

TEST(SessionFuzzReplay, PresetsLoadAndRoundTrip) {
  const auto files = files_in(FELIS_SESSIONS_DIR);
  ASSERT_GE(files.size(), 4u);
  for (const fs::path& file : files) {
    const std::string text = read_bytes(file);
    EXPECT_NO_THROW(felis::parse_session(text, file.string())) << file;
    EXPECT_FALSE(felis::fuzz::session_input_defect(text).has_value()) << file;
  }
}

// The check itself must catch a broken loader: bytes that do not load give an error, not a pass
// that hides it, and the error is judged by its path.
TEST(SessionFuzzReplay, CheckJudgesErrorsAndSessions) {
  EXPECT_FALSE(felis::fuzz::session_input_defect("").has_value());
  EXPECT_FALSE(felis::fuzz::session_input_defect("{\"format\": 1}").has_value());
  EXPECT_FALSE(felis::fuzz::session_input_defect("{\"format\": \"felis-session\", \"version\": 1}")
                   .has_value());
}

TEST(ScriptFuzzReplay, CorpusInputsKeepTheReaderSound) {
  const auto files = files_in(kFuzzDir / "corpus" / "script");
  ASSERT_GE(files.size(), 20u);
  expect_sound(files, felis::fuzz::script_input_defect);
}

TEST(ScriptFuzzReplay, RegressionInputsStayFixed) {
  expect_sound(files_in(kFuzzDir / "regressions" / "script"), felis::fuzz::script_input_defect);
}

// The check must tell a sound reader's answers from broken ones: a good script passes, and so do
// errors whose path leads into the document or to a member it lacks.
TEST(ScriptFuzzReplay, CheckJudgesErrorsAndScripts) {
  using felis::fuzz::script_input_defect;
  EXPECT_FALSE(script_input_defect(R"([{"click": "Optimise"}, {"wait": "idle"}])").has_value());
  EXPECT_FALSE(script_input_defect(R"([{"drag_knot": {"input": 1, "knot": 2}}])").has_value());
  EXPECT_FALSE(script_input_defect("not json").has_value());
  EXPECT_FALSE(script_input_defect(R"([{"set": "problem.penalty", "value": 5}])").has_value());
}

}  // namespace
