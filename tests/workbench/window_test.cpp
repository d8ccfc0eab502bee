// The felis gui command: a window under Xvfb renders, takes a screenshot and quits cleanly; bad
// input exits with 2 and a message naming what is wrong.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "felis/session/files.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {

struct Result {
  int code = -1;
  std::string output;
};

Result run(const std::string& command) {
  const auto log = testing::scratch_dir("log") / "out.txt";
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  r.output = text.str();
  std::filesystem::remove_all(log.parent_path());
  return r;
}

std::string paper() {
  return (testing::source_dir() / "sessions" / "paper.json").string();
}

bool on_path(const std::string& tool) {
  return std::system(("command -v " + tool + " > /dev/null 2>&1").c_str()) == 0;
}

TEST(GuiCommand, WindowUnderXvfbRendersAndQuits) {
  if (!on_path("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed (Debian package xvfb)";
  const auto dir = testing::scratch_dir("window");
  { std::ofstream(dir / "shot.json") << R"([{"frames": 3}, {"snapshot": "window.png"}])"; }
  const Result r = run("xvfb-run -a -s '-screen 0 1280x800x24' " + std::string(FELIS_BINARY) +
                       " gui " + paper() + " --backend window --script " +
                       (dir / "shot.json").string() + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("window"), std::string::npos) << r.output;
  const auto png = dir / "window.png";
  ASSERT_TRUE(std::filesystem::exists(png)) << r.output;
  EXPECT_GT(std::filesystem::file_size(png), 20000u);  // a real picture, not a blank frame
  std::filesystem::remove_all(dir);
}

TEST(GuiCommand, HeadlessScriptWritesItsFiles) {
  const auto dir = testing::scratch_dir("headless");
  {
    std::ofstream(dir / "s.json") << R"([{"set": "problem.penalty", "value": 50},
        {"snapshot": "a.png"}, {"save": "a.json"}])";
  }
  const Result r = run(std::string(FELIS_BINARY) + " gui " + paper() + " --headless --script " +
                       (dir / "s.json").string() + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "a.png"));
  EXPECT_EQ(load_session(dir / "a.json").problem.penalty, 50.0);
  std::filesystem::remove_all(dir);
}

// A script's Save writes DIR/<the session's name>, says so, and lists it; the session it was read
// from stays as it was (it was saved in place and not listed).
TEST(GuiCommand, HeadlessSaveWritesInsideOutAndSaysSo) {
  const auto dir = testing::scratch_dir("headless-save");
  std::filesystem::copy_file(paper(), dir / "paper.json");
  std::ifstream original_in(dir / "paper.json", std::ios::binary);
  const std::string original((std::istreambuf_iterator<char>(original_in)), {});
  {
    std::ofstream(dir / "s.json")
        << R"([{"set": "problem.penalty", "value": 5}, {"click": "Save"}])";
  }
  const auto out = dir / "out";
  const Result r =
      run(std::string(FELIS_BINARY) + " gui " + (dir / "paper.json").string() +
          " --headless --script " + (dir / "s.json").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("felis gui: the script's Save writes " + (out / "paper.json").string() +
                          " (a script writes only inside --out; " + (dir / "paper.json").string() +
                          " is left as it is)\n"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("wrote " + (out / "paper.json").string() + "\n"), std::string::npos)
      << r.output;
  EXPECT_EQ(load_session(out / "paper.json").problem.penalty, 5.0);
  std::ifstream now_in(dir / "paper.json", std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(now_in)), {}), original);
  std::filesystem::remove_all(dir);
}

// A FIFO as the recent list blocked the start for ever (and a device grew without bound): it is
// ignored with a warning, and the workbench starts.
TEST(GuiCommand, ARecentListThatIsNoFileDoesNotStopTheStart) {
  const auto dir = testing::scratch_dir("recent-fifo");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);
  { std::ofstream(dir / "s.json") << R"([{"save": "a.json"}])"; }
  const Result r = run("timeout 120 " + std::string(FELIS_BINARY) + " gui " + paper() +
                       " --headless --script " + (dir / "s.json").string() + " --out " +
                       dir.string() + " --recent " + (dir / "fifo").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("felis gui: warning: recent files: " + (dir / "fifo").string() +
                          " is not a regular file; it is not used\n"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(std::filesystem::is_fifo(dir / "fifo"));
  std::filesystem::remove_all(dir);
}

TEST(GuiCommand, BadInputExitsTwoWithAMessage) {
  const auto dir = testing::scratch_dir("bad");
  {
    std::ofstream(dir / "bad.json") << R"([{"frames": 1}, {"frames": 1}, {"frames": 1},
        {"set": "problem.tau", "value": 1}])";
  }
  const std::string felis = FELIS_BINARY;
  Result r = run(felis + " gui " + paper() + " --headless --script " + (dir / "bad.json").string() +
                 " --out " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("/3/set: unknown parameter 'problem.tau'"), std::string::npos)
      << r.output;

  r = run(felis + " gui " + paper() + " --headless");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--script"), std::string::npos) << r.output;

  r = run(felis + " gui " + (dir / "missing.json").string() + " --headless --script " +
          (dir / "bad.json").string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;

  r = run(felis + " gui --backend sideways --script x --out " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("sideways"), std::string::npos) << r.output;

  r = run(felis + " gui " + paper() + " --size 10x10 --headless --script x --out " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--size"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace felis::workbench
