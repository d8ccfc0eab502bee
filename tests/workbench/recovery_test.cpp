// Autosave and recovery (issue 22, item 5; docs/recovery.md) in the workbench, on a fake clock: an
// edit reaches NAME.recovery.json after the interval and a run's end at once, never on every
// frame; Save and Discard remove it; reopening the session offers it and Restore brings the edit
// back as unsaved changes; a damaged, stale or foreign file is reported or left alone, never fatal;
// a session with no file keeps its recovery in the per-user folder.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "felis/io/files.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/workbench/recovery.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The files of a folder whose names are recovery files' (any session's).
std::vector<fs::path> recovery_files(const fs::path& dir) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (is_recovery_name(entry.path().filename().string())) found.push_back(entry.path());
  }
  std::sort(found.begin(), found.end());
  return found;
}

class RecoveryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ui::RendererOptions options;
    options.backend.kind = ui::BackendKind::kHeadless;
    options.backend.width = 1280;
    options.backend.height = 800;
    renderer = std::make_unique<ui::Renderer>(options);
    dir = testing::scratch_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    folder = dir / "state";
    file = dir / "paper.json";
    // A short run: 4 iterations of 8 particles.
    Session session = load_session(testing::source_dir() / "sessions" / "paper.json");
    session.optimizer.iterations = 4;
    session.optimizer.pso.particles = 8;
    save_session_atomic(session, file);
  }
  void TearDown() override {
    bench.reset();
    renderer.reset();
    fs::remove_all(dir);
  }

  // A workbench with recovery on the fake clock (a new one stands for felis started again).
  Workbench& start(bool window = false) {
    bench.reset();
    WorkbenchOptions options;
    options.presets_dir = testing::source_dir() / "sessions";
    options.window = window;
    options.recovery.enabled = true;
    options.recovery.folder = folder;
    options.recovery.clock = [this] { return now; };
    bench = std::make_unique<Workbench>(*renderer, options);
    return *bench;
  }
  Workbench& start_on_file(bool window = false) {
    start(window);
    bench->open(load_session(file), file);
    frame();
    return *bench;
  }
  void frame() { testing::input(*bench, {}); }
  void frames(int n) {
    for (int k = 0; k < n; ++k) frame();
  }
  void advance(std::chrono::milliseconds by) { now += by; }
  void set_penalty(double value) {
    ASSERT_TRUE(bench->set_parameter(*find_parameter("problem.penalty"), value))
        << bench->edit_error();
  }
  [[nodiscard]] fs::path beside() const { return dir / "paper.recovery.json"; }

  std::unique_ptr<ui::Renderer> renderer;
  std::unique_ptr<Workbench> bench;
  fs::path dir, folder, file;
  Clock::time_point now = Clock::time_point{} + std::chrono::hours(1);
};

TEST_F(RecoveryTest, AnEditReachesTheRecoveryFileAfterTheIntervalAndNotOnEveryFrame) {
  start_on_file();
  EXPECT_EQ(bench->next_deadline(), std::nullopt);  // nothing unsaved: nothing to wake for
  set_penalty(100);
  frame();
  ASSERT_EQ(bench->next_deadline(), now + kAutosaveInterval);
  advance(kAutosaveInterval - std::chrono::milliseconds(1));
  frame();
  EXPECT_FALSE(fs::exists(beside())) << "written before the interval";
  advance(std::chrono::milliseconds(1));
  frame();
  ASSERT_TRUE(fs::exists(beside())) << bench->status();
  EXPECT_EQ(bench->recovery_file(), beside());
  // What Save would write, with the header that says what it recovers.
  Session kept = load_session(beside());
  EXPECT_EQ(kept.problem.penalty, 100.0);
  const std::optional<RecoveryHeader> header = take_recovery_header(kept, "kept");
  ASSERT_TRUE(header.has_value());
  EXPECT_EQ(header->of, fs::absolute(file));
  EXPECT_EQ(header->original, file_stamp(file));
  EXPECT_EQ(header->writer, this_process());
  Session saved_form = bench->session_with_run();
  EXPECT_EQ(dump_session(kept), dump_session(saved_form));

  // Nothing changed since: frames and time pass, the file is not written again.
  EXPECT_EQ(bench->next_deadline(), std::nullopt);
  // (Each write has a new saved_ms, and frames take milliseconds: a rewrite changes the text.)
  const std::string written = read_text(beside());
  for (int k = 0; k < 4; ++k) {
    advance(kAutosaveInterval);
    frame();
  }
  EXPECT_EQ(read_text(beside()), written) << "rewritten with nothing new";
  // A second edit is written one interval after it, into the same file.
  set_penalty(7);
  frame();
  advance(kAutosaveInterval);
  frame();
  EXPECT_EQ(load_session(beside()).problem.penalty, 7.0);
  EXPECT_EQ(recovery_files(dir), std::vector<fs::path>{beside()});
}

TEST_F(RecoveryTest, ARunsEndIsWrittenAtOnce) {
  start_on_file();
  testing::optimise_and_show(*bench);
  frame();  // the clock has not moved: only the run's end can have written it
  ASSERT_TRUE(fs::exists(beside())) << bench->status();
  const Session kept = load_session(beside());
  ASSERT_TRUE(kept.result.has_value());
  EXPECT_EQ(kept.result->iterations, 4);
  EXPECT_EQ(kept.controls.coefficients, bench->session().controls.coefficients);
}

TEST_F(RecoveryTest, SaveRemovesTheRecoveryFile) {
  start_on_file();
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  ASSERT_TRUE(fs::exists(beside()));
  // The toolbar's Save: gone at once, not only at the next tick (a crash right after a save must
  // not offer what the file already holds).
  ASSERT_TRUE(bench->save_from_ui(file)) << bench->status();
  EXPECT_EQ(load_session(file).problem.penalty, 100.0) << bench->status();
  EXPECT_FALSE(fs::exists(beside()));
  EXPECT_TRUE(bench->recovery_file().empty());
  advance(kAutosaveInterval);
  frame();
  EXPECT_TRUE(recovery_files(dir).empty()) << "saved, yet autosaved again";
}

TEST_F(RecoveryTest, DiscardingTheChangesRemovesTheRecoveryFile) {
  start_on_file(true);
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  ASSERT_TRUE(fs::exists(beside()));
  // Quit, and Discard in the unsaved-changes prompt.
  const double in_file = load_session(file).problem.penalty;
  EXPECT_FALSE(bench->request_quit());
  frames(2);
  testing::click(*bench, "Discard");
  EXPECT_TRUE(bench->quit_confirmed());
  EXPECT_FALSE(fs::exists(beside()));
  EXPECT_EQ(load_session(file).problem.penalty, in_file);  // the file untouched

  // Undo back to the file: nothing is unsaved, so nothing is kept either.
  start_on_file();
  set_penalty(50);
  frame();
  advance(kAutosaveInterval);
  frame();
  ASSERT_TRUE(fs::exists(beside()));
  bench->undo();
  frame();
  EXPECT_FALSE(fs::exists(beside()));
}

TEST_F(RecoveryTest, ReopeningOffersItAndRestoreBringsTheEditBackUnsaved) {
  start_on_file();
  set_penalty(100);
  ASSERT_TRUE(bench->set_knot(1, 3, 2.5));
  frame();
  advance(kAutosaveInterval);
  frame();
  ASSERT_TRUE(fs::exists(beside()));
  const auto knots = bench->session().controls.coefficients;
  // felis ends without saving (killed: nothing runs after the last autosave), and starts again.
  start_on_file();
  ASSERT_NE(bench->recovery_offer(), nullptr) << bench->status();
  EXPECT_EQ(bench->recovery_offer()->file, beside());
  EXPECT_EQ(bench->recovery_offer()->stale, "");
  EXPECT_FALSE(bench->modified());  // the file as it is, until the answer
  frames(2);                        // the prompt opens
  ASSERT_NE(bench->widgets().find("Restore"), nullptr);
  testing::click(*bench, "Restore");
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  EXPECT_EQ(bench->session().problem.penalty, 100.0);
  EXPECT_EQ(bench->session().controls.coefficients, knots);
  EXPECT_TRUE(bench->modified());
  EXPECT_EQ(bench->path(), fs::absolute(file));
  // Its autosaves go on in the file it came from, and Save writes the session's own file.
  EXPECT_EQ(bench->recovery_file(), beside());
  bench->save();
  const Session saved = load_session(file);
  EXPECT_EQ(saved.problem.penalty, 100.0);
  EXPECT_EQ(session_ui(saved).contains("recovery"), false) << "the header went into the session";
  EXPECT_TRUE(recovery_files(dir).empty());
}

TEST_F(RecoveryTest, LaterKeepsItAndDiscardDeletesIt) {
  start_on_file();
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  start_on_file();
  frames(2);
  testing::click(*bench, "Later");
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  EXPECT_TRUE(fs::exists(beside()));
  EXPECT_EQ(bench->session().problem.penalty, load_session(file).problem.penalty);
  // New edits are kept beside it, never over it.
  set_penalty(3);
  frame();
  advance(kAutosaveInterval);
  frame();
  EXPECT_EQ(bench->recovery_file(), dir / "paper.recovery-2.json");
  EXPECT_EQ(load_session(beside()).problem.penalty, 100.0);
  // Started again: both are offered, the newest first; Discard deletes it and offers the next.
  start_on_file();
  ASSERT_EQ(bench->recovery_offers(), 2u);
  frames(2);
  testing::click(*bench, "Discard");
  frames(2);
  ASSERT_EQ(bench->recovery_offers(), 1u);
  EXPECT_FALSE(fs::exists(dir / "paper.recovery-2.json")) << "the newest was not offered first";
  ASSERT_NE(bench->widgets().find("Discard"), nullptr) << "the next one is not asked about";
  testing::click(*bench, "Discard");
  EXPECT_TRUE(recovery_files(dir).empty());
  EXPECT_FALSE(bench->modified());
}

TEST_F(RecoveryTest, ADamagedRecoveryFileIsKeptAsideAndNamed) {
  const std::string damaged = "{\"format\": \"felis-session\", \"version\": 1,,}";
  write_text(beside(), damaged);
  start_on_file();
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  EXPECT_NE(bench->status().find("paper.recovery.json is not a recovery file Felis can read ("),
            std::string::npos)
      << bench->status();
  EXPECT_NE(bench->status().find("paper.recovery.json: invalid JSON at line 1"), std::string::npos)
      << bench->status();
  EXPECT_NE(bench->status().find("kept aside as paper.recovery-damaged.json"), std::string::npos)
      << bench->status();
  EXPECT_EQ(read_text(dir / "paper.recovery-damaged.json"), damaged);
  EXPECT_FALSE(fs::exists(beside()));

  // A valid session whose header is not one: named by its JSON path.
  Session with_bad_header = load_session(file);
  set_session_ui(with_bad_header, Json::parse(R"({"recovery": {"of": "paper.json",
      "saved_ms": "yesterday", "writer": {"pid": 1, "started": 0, "host": "h"}}})"));
  save_session_atomic(with_bad_header, beside());
  start_on_file();
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  EXPECT_NE(bench->status().find("paper.recovery.json: /ui/recovery/saved_ms: expected an "
                                 "integer"),
            std::string::npos)
      << bench->status();
  EXPECT_TRUE(fs::exists(dir / "paper.recovery-damaged-2.json")) << bench->status();

  // JSON, but not a valid session: the loader's pointer.
  write_text(beside(), R"({"format": "felis-session", "version": 1, "model": {"I1": "heavy"}})");
  start_on_file();
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  EXPECT_NE(bench->status().find("/model/I1: expected a number"), std::string::npos)
      << bench->status();
  EXPECT_NE(bench->status().find("kept aside as paper.recovery-damaged-3.json"), std::string::npos)
      << bench->status();

  // Too large to read (a sparse file past the 64 MiB cap): it cannot be copied aside either, and
  // stays where it is, said so.
  write_text(beside(), "");
  fs::resize_file(beside(), io::kMaxSessionBytes + 1);
  start_on_file();
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  EXPECT_NE(bench->status().find("could not be kept aside"), std::string::npos) << bench->status();
  EXPECT_NE(bench->status().find("left where it is"), std::string::npos) << bench->status();
  EXPECT_TRUE(fs::exists(beside()));
  fs::remove(beside());
  // Working on goes as always.
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  EXPECT_EQ(load_session(beside()).problem.penalty, 100.0);
}

TEST_F(RecoveryTest, ASessionThatOnlyHasTheNameIsLeftAlone) {
  // Someone's own session called paper.recovery.json: not offered, not moved, never replaced.
  fs::copy_file(file, beside());
  const std::string theirs = read_text(beside());
  // And a link of the next name, to a file that is not a session: not followed, not kept aside.
  write_text(dir / "notes.txt", "not a session\n");
  fs::create_symlink("notes.txt", dir / "paper.recovery-2.json");
  start_on_file();
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  EXPECT_EQ(bench->status().find("recovery"), std::string::npos) << bench->status();
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  EXPECT_EQ(read_text(beside()), theirs);
  EXPECT_TRUE(fs::is_symlink(dir / "paper.recovery-2.json"));
  EXPECT_EQ(read_text(dir / "notes.txt"), "not a session\n");
  EXPECT_EQ(bench->recovery_file(), dir / "paper.recovery-3.json");
}

TEST_F(RecoveryTest, ARecoveryOlderThanItsSessionFileIsOfferedWithAWarning) {
  start_on_file();
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  // Meanwhile the session file is saved by something else.
  Session other = load_session(file);
  other.description += " (changed elsewhere)";
  save_session_atomic(other, file);
  start_on_file();
  ASSERT_NE(bench->recovery_offer(), nullptr);
  EXPECT_NE(bench->recovery_offer()->stale.find("paper.json was changed ("), std::string::npos)
      << bench->recovery_offer()->stale;
  EXPECT_NE(bench->recovery_offer()->stale.find("after these changes began"), std::string::npos);
  frames(2);
  // The prompt says it (drawn, and fits), and Restore still brings the changes back.
  EXPECT_EQ(testing::layout_problems(*bench), "");
  testing::click(*bench, "Restore");
  EXPECT_EQ(bench->session().problem.penalty, 100.0);
  EXPECT_TRUE(bench->modified());
}

TEST_F(RecoveryTest, AnotherRunningFelissRecoveryIsNotOffered) {
  // A recovery file whose writer still runs (here: the process that started this test).
  Session theirs = load_session(file);
  theirs.problem.penalty = 77;
  RecoveryHeader header;
  header.of = fs::absolute(file);
  header.original = file_stamp(file);
  header.saved_ms = 1;
  header.writer = ProcessMark{static_cast<int>(::getppid()), 0, this_process().host};
  put_recovery_header(theirs, header);
  save_session_atomic(theirs, beside());
  start_on_file();
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  EXPECT_NE(bench->status().find("paper.recovery.json belongs to felis process " +
                                 std::to_string(::getppid()) + ", which still runs"),
            std::string::npos)
      << bench->status();
  EXPECT_EQ(load_session(beside()).problem.penalty, 77.0);
}

TEST_F(RecoveryTest, AnUnsavedSessionsRecoveryIsInThePerUserFolder) {
  const char* old = std::getenv("XDG_STATE_HOME");
  const std::string kept_env = old != nullptr ? old : "";
  ::setenv("XDG_STATE_HOME", (dir / "xdg").c_str(), 1);
  folder = default_recovery_folder();
  if (old != nullptr) {
    ::setenv("XDG_STATE_HOME", kept_env.c_str(), 1);
  } else {
    ::unsetenv("XDG_STATE_HOME");
  }
  EXPECT_EQ(folder, dir / "xdg" / "felis" / "recovery");
  start();
  bench->open(load_session(testing::source_dir() / "sessions" / "paper.json"), {});  // New
  frame();
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  const std::vector<fs::path> kept = recovery_files(folder);
  ASSERT_EQ(kept.size(), 1u) << bench->status();
  EXPECT_EQ(kept[0].filename().string().rfind("unsaved-", 0), 0u) << kept[0];
  EXPECT_TRUE(recovery_files(testing::source_dir() / "sessions").empty());
  // felis started again with no session offers it; Restore gives an unsaved, modified session.
  start();
  bench->open(Session(), {});
  frame();
  ASSERT_NE(bench->recovery_offer(), nullptr);
  EXPECT_TRUE(bench->recovery_offer()->header.of.empty());
  frames(2);
  testing::click(*bench, "Restore");
  EXPECT_EQ(bench->session().problem.penalty, 100.0);
  EXPECT_TRUE(bench->path().empty());
  EXPECT_TRUE(bench->modified());  // quitting asks first
  // Save as gives it a file, and the recovery goes.
  bench->save_as(dir / "mine.json");
  EXPECT_TRUE(recovery_files(folder).empty());
}

TEST_F(RecoveryTest, AFailedAutosaveSaysSoOnceAndWorkGoesOn) {
  folder = dir / "not-a-folder";
  write_text(folder, "a file where the folder would be\n");
  start();
  bench->open(load_session(file), {});  // no file of its own: it would go to the folder
  frame();
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  EXPECT_EQ(bench->status().rfind("could not autosave: ", 0), 0u) << bench->status();
  EXPECT_NE(bench->status().find("not-a-folder"), std::string::npos) << bench->status();
  bench->set_status("");
  for (int k = 0; k < 3; ++k) {
    advance(kAutosaveInterval);
    frame();
  }
  EXPECT_EQ(bench->status(), "") << "said more than once";
  EXPECT_EQ(bench->session().problem.penalty, 100.0);
  EXPECT_TRUE(bench->modified());
  // Once it can be written, it is, and says so.
  fs::remove(folder);
  set_penalty(101);
  frame();
  advance(kAutosaveInterval);
  frame();
  ASSERT_EQ(recovery_files(folder).size(), 1u) << bench->status();
  EXPECT_EQ(bench->status().rfind("autosaved again", 0), 0u) << bench->status();
}

TEST_F(RecoveryTest, ARecoveryFileOpenedByNameIsItsSessionsUnsavedChanges) {
  start_on_file();
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  // `felis gui paper.recovery.json`, or Open on it.
  start();
  bench->open(load_session(beside()), beside());
  frame();
  EXPECT_EQ(bench->path(), fs::absolute(file));
  EXPECT_TRUE(bench->modified());
  EXPECT_EQ(bench->session().problem.penalty, 100.0);
  EXPECT_EQ(bench->recovery_offer(), nullptr);
  bench->save();
  EXPECT_EQ(load_session(file).problem.penalty, 100.0);
  EXPECT_FALSE(fs::exists(beside()));
}

TEST_F(RecoveryTest, ServedItStaysInsideTheRoot) {
  // `felis serve outside/paper.json --root root`: Save writes root/paper.json, and the recovery
  // goes beside that, never beside the file outside.
  const fs::path root = dir / "root";
  fs::create_directories(root);
  folder = root;
  start();
  bench->open(load_session(file), file);
  bench->confine_files(OutDir(root, "--root"));
  frame();
  set_penalty(100);
  frame();
  advance(kAutosaveInterval);
  frame();
  EXPECT_EQ(bench->recovery_file(), root / "paper.recovery.json") << bench->status();
  EXPECT_TRUE(fs::exists(root / "paper.recovery.json"));
  EXPECT_FALSE(fs::exists(beside()));
  // Stopping keeps it up to date: the last edit is in it at once.
  set_penalty(5);
  EXPECT_EQ(bench->autosave_now(), root / "paper.recovery.json");
  EXPECT_EQ(load_session(root / "paper.recovery.json").problem.penalty, 5.0);
}

TEST_F(RecoveryTest, AScriptsRunIsNotAutosaved) {
  // The default options (a script, the tests): no recovery is looked for or written.
  WorkbenchOptions options;
  options.presets_dir = testing::source_dir() / "sessions";
  bench = std::make_unique<Workbench>(*renderer, options);
  bench->open(load_session(file), file);
  set_penalty(100);
  bench->tick(now + std::chrono::hours(1));
  frame();
  EXPECT_EQ(bench->next_deadline(), std::nullopt);
  EXPECT_TRUE(recovery_files(dir).empty());
}

}  // namespace
}  // namespace felis::workbench
