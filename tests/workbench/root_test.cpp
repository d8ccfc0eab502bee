// `felis serve --root`: the served workbench opens, saves and compares only inside its folder.
// `..`, an absolute path elsewhere and a symlink that leads out are refused with a message that
// names the path and --root, and nothing is written outside.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "felis/session/files.hpp"
#include "felis/workbench/out_dir.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {
using testing::WorkbenchFixture;

bool has_prefix(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

TEST_F(WorkbenchFixture, ServedFilesStayInsideTheRoot) {
  const auto dir = testing::scratch_dir("root");
  const auto root = dir / "root";
  const auto outside = dir / "outside";
  std::filesystem::create_directories(root);
  std::filesystem::create_directories(outside);
  std::filesystem::copy_file(testing::source_dir() / "sessions" / "paper.json",
                             outside / "theirs.json");
  std::filesystem::copy_file(testing::source_dir() / "sessions" / "paper.json", root / "mine.json");
  std::filesystem::create_directory_symlink(outside, root / "link");
  bench->open(load_session(root / "mine.json"), root / "mine.json");
  bench->confine_files(OutDir(root, "--root"));

  // Save as: each way out is refused, and no file appears outside.
  for (const auto& path :
       {root / ".." / "outside" / "new.json", outside / "new.json", root / "link" / "new.json"}) {
    EXPECT_FALSE(bench->save_from_ui(path)) << path;
    EXPECT_TRUE(has_prefix(bench->status(), "could not save: " + path.string())) << bench->status();
    EXPECT_NE(bench->status().find("--root " + root.string()), std::string::npos)
        << bench->status();
  }
  EXPECT_FALSE(std::filesystem::exists(outside / "new.json"));
  // Inside, it saves.
  EXPECT_TRUE(bench->save_from_ui(root / "sub.json")) << bench->status();
  EXPECT_TRUE(std::filesystem::exists(root / "sub.json"));

  // Open (through the prompt, as the Open box does): refused outside, the session shown kept.
  bench->open_from_prompt(root / "link" / "theirs.json");
  EXPECT_TRUE(
      has_prefix(bench->status(), "could not open: " + (root / "link" / "theirs.json").string()))
      << bench->status();
  EXPECT_EQ(bench->path(), root / "sub.json");
  bench->open_from_prompt(outside / "theirs.json");
  EXPECT_TRUE(has_prefix(bench->status(), "could not open: ")) << bench->status();
  EXPECT_EQ(bench->path(), root / "sub.json");
  bench->open_from_prompt(root / "mine.json");
  EXPECT_EQ(bench->path(), root / "mine.json") << bench->status();

  // Compare's "Load a session…" too.
  EXPECT_THROW(bench->load_reference(outside / "theirs.json"), SessionError);
  EXPECT_EQ(bench->reference(), nullptr);
  EXPECT_NO_THROW(bench->load_reference(root / "sub.json"));
  EXPECT_NE(bench->reference(), nullptr);
  std::filesystem::remove_all(dir);
}

// A session given on the command line from outside the root saves into it (as a script's --out).
TEST_F(WorkbenchFixture, ASessionFromOutsideTheRootSavesInsideIt) {
  const auto dir = testing::scratch_dir("root-outside");
  const auto root = dir / "root";
  std::filesystem::create_directories(root);
  const auto source = dir / "paper.json";
  std::filesystem::copy_file(testing::source_dir() / "sessions" / "paper.json", source);
  bench->open(load_session(source), source);
  bench->confine_files(OutDir(root, "--root"));
  EXPECT_EQ(bench->path(), root / "paper.json");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace felis::workbench
