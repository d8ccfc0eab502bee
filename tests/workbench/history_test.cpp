// Undo/redo round trips (the history alone and through the workbench), the unsaved marker, the
// recent-files list, and the view settings kept in the session's ui object.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <array>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"
#include "felis/workbench/document.hpp"
#include "felis/workbench/history.hpp"
#include "felis/workbench/script.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {

using testing::WorkbenchFixture;

// Shows a tab of the left panel the way a person does (a click on it).
void player_tab(Workbench& bench, ui::Renderer& renderer, const std::string& tab) {
  ScriptPlayer player(bench, renderer, {std::filesystem::temp_directory_path(), 30.0, "tab.json"});
  player.run(parse_script("[{\"click\": \"tab:" + tab + "\"}, {\"frames\": 2}]", "tab.json"));
}

double penalty(const Session& s) {
  return s.problem.penalty;
}

TEST(Document, UndoRedoRoundTrip) {
  Session s;
  Document document(s);
  EXPECT_FALSE(document.can_undo());
  EXPECT_FALSE(document.modified());
  Session a = s;
  a.problem.penalty = 10;
  document.commit(a, {}, "τ = 10");
  Session b = a;
  b.problem.penalty = 20;
  document.commit(b, {}, "τ = 20");
  EXPECT_TRUE(document.modified());
  EXPECT_EQ(penalty(document.session()), 20);
  EXPECT_EQ(document.undo_label(), "τ = 20");
  EXPECT_EQ(penalty(document.undo().session), 10);
  EXPECT_EQ(penalty(document.session()), 10);
  EXPECT_EQ(penalty(document.undo().session), s.problem.penalty);
  EXPECT_FALSE(document.can_undo());
  EXPECT_FALSE(document.modified());  // back at what was saved
  EXPECT_EQ(document.redo_label(), "τ = 10");
  EXPECT_EQ(penalty(document.redo().session), 10);
  EXPECT_EQ(penalty(document.redo().session), 20);
  EXPECT_FALSE(document.can_redo());

  // A new edit after an undo drops the redo branch.
  document.undo();
  Session c = a;
  c.problem.penalty = 30;
  document.commit(c, {}, "τ = 30");
  EXPECT_FALSE(document.can_redo());
  EXPECT_EQ(penalty(document.current().session), 30);
  EXPECT_EQ(penalty(document.undo().session), 10);
}

TEST(Document, SavedMarkerOnAnAbandonedBranchStaysModified) {
  Session s;
  Document document(s);
  Session a = s;
  a.problem.penalty = 10;
  document.commit(a, {}, "a");
  document.mark_saved("a.json");
  EXPECT_FALSE(document.modified());
  EXPECT_EQ(document.path(), "a.json");
  document.undo();
  EXPECT_TRUE(document.modified());
  document.commit(s, {}, "b");  // the saved state is gone from the history
  EXPECT_TRUE(document.modified());
  document.undo();
  EXPECT_TRUE(document.modified());
}

// A run's outcome is a state: undo goes back to the run before it with the knots before it, redo
// brings the run back, and an edit after the run keeps it (issue 12, defect 1).
TEST(Document, ARunsOutcomeIsAStateOfItsOwn) {
  Session s;
  Document document(s);
  const auto first = std::make_shared<const MethodState>();
  Session best = s;
  best.controls.coefficients[0][1] = 1.5;  // the run's best knots
  document.live() = best;                  // shown while it ran: no state yet
  EXPECT_EQ(document.size(), 1u);
  EXPECT_TRUE(document.modified());
  document.record_run(best, RunRecord{first, 2.0}, "optimisation to iteration 40");
  EXPECT_EQ(document.size(), 2u);
  EXPECT_EQ(document.current().run.state, first);
  // An edit after the run keeps the run with it.
  Session edited = document.session();
  edited.problem.penalty = 100;
  document.commit(edited, document.current().run, "τ = 100");
  EXPECT_EQ(document.current().run.state, first);
  // Undo the edit: the run is still there, with its knots.
  const DocumentState& after_run = document.undo();
  EXPECT_EQ(after_run.run.state, first);
  EXPECT_EQ(after_run.session.controls.coefficients[0][1], 1.5);
  // Undo the run: no run, the knots before it.
  const DocumentState& before = document.undo();
  EXPECT_EQ(before.run.state, nullptr);
  EXPECT_EQ(before.session.controls.coefficients[0][1], 0.0);
  EXPECT_EQ(document.redo().run.state, first);
  // The same run and knots again make no new state.
  document.record_run(best, RunRecord{first, 2.0}, "again");
  EXPECT_EQ(document.size(), 3u);
  EXPECT_EQ(document.undo_label(), "optimisation to iteration 40");
}

TEST(RecentFiles, NewestFirstWithoutDuplicatesAndPersistent) {
  const auto dir = testing::scratch_dir("recent");
  const auto storage = dir / "sub" / "recent.txt";
  {
    RecentFiles recent(storage, 3);
    EXPECT_TRUE(recent.paths().empty());
    EXPECT_EQ(recent.add(dir / "a.json"), "");
    recent.add(dir / "b.json");
    recent.add(dir / "a.json");
    recent.add(dir / "c.json");
    recent.add(dir / "d.json");
    ASSERT_EQ(recent.paths().size(), 3u);
    EXPECT_EQ(recent.paths()[0], (dir / "d.json").string());
    EXPECT_EQ(recent.paths()[1], (dir / "c.json").string());
    EXPECT_EQ(recent.paths()[2], (dir / "a.json").string());
  }
  RecentFiles reloaded(storage, 3);
  ASSERT_EQ(reloaded.paths().size(), 3u);
  EXPECT_EQ(reloaded.paths()[0], (dir / "d.json").string());
  std::filesystem::remove_all(dir);
}

std::string bytes_of(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// /dev/zero is an endless line: read unbounded it grew to 8 GB. Not a regular file: not read, and
// never written either (as root, replacing it would replace a device node).
TEST(RecentFiles, ADeviceIsNeitherReadNorWritten) {
  RecentFiles recent("/dev/zero");
  EXPECT_TRUE(recent.paths().empty());
  EXPECT_EQ(recent.warning(), "recent files: /dev/zero is not a regular file; it is not used");
  EXPECT_TRUE(recent.storage().empty());
  EXPECT_EQ(recent.add("/tmp/a.json"), "");
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/zero"));
}

// A FIFO with no writer would block the start for ever; it is ignored like a device.
TEST(RecentFiles, AFifoDoesNotBlockTheStart) {
  const auto dir = testing::scratch_dir("recent-fifo");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);
  RecentFiles recent(dir / "fifo");
  EXPECT_TRUE(recent.paths().empty());
  EXPECT_NE(recent.warning().find("is not a regular file"), std::string::npos) << recent.warning();
  std::filesystem::remove_all(dir);
}

// Files that are not a recent list are left alone: too big, too many lines, too long a line, or
// not absolute paths (such as a session given as --recent by mistake, which add() replaced).
TEST(RecentFiles, AFileThatIsNoListIsIgnoredAndKept) {
  const auto dir = testing::scratch_dir("recent-big");
  const std::string long_line(RecentFiles::kMaxRecentFileBytes + 10, '/');
  std::string many_lines;
  for (std::size_t i = 0; i <= RecentFiles::kMaxRecentLines; ++i) many_lines += "/a.json\n";
  const std::pair<std::string, std::string> cases[] = {
      {long_line, "is larger than 1 MiB"},
      {many_lines, "has more than 256 lines"},
      {"/a.json\n" + std::string(PATH_MAX, 'a') + "\n", "has a line longer than PATH_MAX (line 2)"},
      {bytes_of(testing::source_dir() / "sessions" / "paper.json"),
       "is not a list of absolute paths (line 1)"}};
  for (const auto& [content, why] : cases) {
    const auto storage = dir / "recent.txt";
    { std::ofstream(storage, std::ios::binary) << content; }
    RecentFiles recent(storage);
    EXPECT_TRUE(recent.paths().empty()) << why;
    EXPECT_EQ(recent.warning(),
              "recent files: " + storage.string() + " " + why + "; it is not used");
    recent.add(dir / "b.json");
    EXPECT_EQ(bytes_of(storage), content) << why;
  }
  // Up to the caps, with empty lines, a list is read.
  std::string list;
  for (std::size_t i = 2; i < RecentFiles::kMaxRecentLines; ++i) list += "\n";
  list += "/x/a.json\n/x/b.json";
  { std::ofstream(dir / "recent.txt", std::ios::binary) << list; }
  RecentFiles recent(dir / "recent.txt");
  EXPECT_EQ(recent.warning(), "");
  EXPECT_EQ(recent.paths(), (std::vector<std::string>{"/x/a.json", "/x/b.json"}));
  // A name with a line break is not remembered: it would read back as two lines that are no paths.
  recent.add(dir / "new\nline.json");
  EXPECT_EQ(RecentFiles(dir / "recent.txt").warning(), "");
  std::filesystem::remove_all(dir);
}

TEST(ViewSettings, JsonRoundTripAndTolerance) {
  ViewSettings s;
  s.tab = Tab::kControls;
  s.time = 1.25;
  s.playing = true;
  s.speed = 0.5;
  s.loop = false;
  s.angle_unit = ui::AngleUnit::kDegrees;
  s.camera.yaw = 1.1;
  s.camera.target = Eigen::Vector3d(1, 2, 3);
  Json ui = Json::object();
  ui["workbench"] = view_settings_to_json(s);
  EXPECT_TRUE(view_settings_from_json(ui) == s);
  // The ui object is free-form: junk keeps the defaults instead of failing.
  ui["workbench"]["speed"] = "fast";
  ui["workbench"]["camera"] = 3;
  const ViewSettings tolerant = view_settings_from_json(ui);
  EXPECT_EQ(tolerant.speed, ViewSettings{}.speed);
  EXPECT_TRUE(tolerant.camera == ui::Camera{});
  EXPECT_TRUE(view_settings_from_json(Json()) == ViewSettings{});
}

TEST_F(WorkbenchFixture, UndoRedoOfParameterAndKnotEdits) {
  bench->open(load_session(testing::source_dir() / "sessions" / "paper.json"), {});
  frames(2);
  const Session original = bench->session();
  ASSERT_TRUE(bench->set_parameter(*find_parameter("problem.penalty"), 100.0));
  ASSERT_TRUE(bench->set_knot(1, 3, 1.5));
  ASSERT_TRUE(bench->set_parameter(*find_parameter("controls.intervals"), std::int64_t{7}));
  EXPECT_EQ(bench->session().controls.intervals, 7);
  EXPECT_EQ(bench->session().controls.coefficients[1].size(), 8u);
  EXPECT_TRUE(bench->modified());

  bench->undo();
  EXPECT_EQ(bench->session().controls.intervals, 5);
  EXPECT_EQ(bench->session().controls.coefficients[1][3], 1.5);
  bench->undo();
  EXPECT_EQ(bench->session().controls.coefficients[1][3], 0.0);
  EXPECT_EQ(bench->session().problem.penalty, 100.0);
  bench->undo();
  EXPECT_EQ(dump_session(bench->session()), dump_session(original));
  EXPECT_FALSE(bench->document().can_undo());
  bench->redo();
  bench->redo();
  bench->redo();
  EXPECT_EQ(bench->session().controls.intervals, 7);
  EXPECT_EQ(bench->session().problem.penalty, 100.0);
  // The view follows: the evaluation is of the session's controls, as re-simulated.
  frames(1);
  const FlipProblem problem = make_problem(bench->session());
  EXPECT_DOUBLE_EQ(bench->view_model().evaluation.cost,
                   problem.evaluate(decision_vector(bench->session())).cost);
}

TEST_F(WorkbenchFixture, RefusedEditsChangeNothingAndSayWhy) {
  frames(1);
  const std::string before = dump_session(bench->session());
  EXPECT_FALSE(bench->set_parameter(*find_parameter("problem.dt"), 0.07));
  EXPECT_NE(bench->edit_error().find("problem.dt"), std::string::npos) << bench->edit_error();
  EXPECT_FALSE(bench->set_knot(0, 0, 1.0));  // a fixed end
  EXPECT_NE(bench->edit_error().find("fixed"), std::string::npos);
  EXPECT_FALSE(bench->set_knot(0, 9, 1.0));
  EXPECT_FALSE(bench->set_parameter(*find_parameter("model.I1"), -1.0));
  EXPECT_EQ(dump_session(bench->session()), before);
  EXPECT_FALSE(bench->document().can_undo());
  EXPECT_FALSE(bench->modified());
}

}  // namespace
}  // namespace felis::workbench

namespace felis::workbench {
namespace {

using testing::WorkbenchFixture;

// New from a preset with unsaved changes asks first; Discard replaces the session, Cancel keeps it.
TEST_F(WorkbenchFixture, UnsavedChangesArePromptedBeforeTheyAreLost) {
  const auto out = testing::scratch_dir("prompt");
  frames(1);
  ScriptPlayer player(*bench, *renderer, {out, 60.0, "prompt.json"});
  player.run(parse_script(R"([{"set": "problem.penalty", "value": 42}, {"click": "New"},
                              {"click": "preset:fourier.json"}, {"frames": 2}, {"click": "Cancel"}])",
                          "prompt.json"));
  EXPECT_EQ(bench->session().problem.penalty, 42.0);
  EXPECT_TRUE(bench->modified());
  player.run(parse_script(R"([{"click": "New"}, {"click": "preset:fourier.json"}, {"frames": 2},
                              {"click": "Discard"}, {"frames": 1}])",
                          "prompt.json"));
  EXPECT_EQ(bench->session().controls.basis, BasisKind::kFourier);
  EXPECT_TRUE(bench->path().empty());  // a new session: Save as gives it a file
  EXPECT_FALSE(bench->document().can_undo());
  std::filesystem::remove_all(out);
}

// A size change after a run asks for a restart, and Restart starts a run that fits.
// Issue 12, defect 1: run, step, edit, undo, redo — each state's J, knots and run agree, and no
// computed result is lost (undo used to drop the steps, or keep the run panel of a later state).
TEST_F(WorkbenchFixture, UndoAndRedoKeepEveryRunsResultWithItsKnots) {
  const auto out = testing::scratch_dir("undo-runs");
  frames(1);
  ScriptPlayer player(*bench, *renderer, {out, 120.0, "undo-runs.json"});
  struct Seen {
    int iteration;
    double best;
    double shown;  // J of the knots on screen
    std::array<std::vector<double>, kInputDim> knots;
    double penalty;
  };
  const auto seen = [&] {
    const auto run = bench->runner().snapshot();
    return Seen{run->iteration(), run->best_cost(), bench->view_model().evaluation.cost,
                bench->session().controls.coefficients, bench->session().problem.penalty};
  };
  player.run(parse_script(R"([{"set": "optimizer.iterations", "value": 30}, {"click": "Optimise"},
                              {"wait": "idle"}, {"frames": 2}])",
                          "undo-runs.json"));
  const Seen optimised = seen();
  player.run(
      parse_script(R"([{"click": "Step 10"}, {"wait": "idle"}, {"frames": 2}])", "undo-runs.json"));
  const Seen stepped = seen();
  ASSERT_EQ(optimised.iteration, 30);
  ASSERT_EQ(stepped.iteration, 40);
  EXPECT_LE(stepped.best, optimised.best);
  EXPECT_DOUBLE_EQ(stepped.shown, stepped.best);  // the knots shown are the run's best
  player.run(parse_script(R"([{"set": "problem.penalty", "value": 100}, {"frames": 2}])",
                          "undo-runs.json"));
  const Seen edited = seen();
  EXPECT_EQ(edited.penalty, 100);
  EXPECT_EQ(edited.iteration, 40);  // the edit kept the run
  // Undo the edit: the stepped state whole — its run (iteration 40), knots and J.
  player.run(parse_script(R"([{"key": "ctrl+z"}, {"frames": 2}])", "undo-runs.json"));
  Seen now = seen();
  EXPECT_EQ(now.iteration, 40);
  EXPECT_EQ(now.knots, stepped.knots);
  EXPECT_DOUBLE_EQ(now.shown, stepped.shown);
  EXPECT_EQ(now.penalty, stepped.penalty);
  // Undo the steps: the run at iteration 30 with its knots, the run panel agreeing.
  player.run(parse_script(R"([{"key": "ctrl+z"}, {"frames": 2}])", "undo-runs.json"));
  now = seen();
  EXPECT_EQ(now.iteration, 30);
  EXPECT_EQ(now.knots, optimised.knots);
  EXPECT_DOUBLE_EQ(now.shown, optimised.shown);
  EXPECT_DOUBLE_EQ(now.best, optimised.best);
  // Undo the optimisation: no run and the knots before it.
  player.run(parse_script(R"([{"key": "ctrl+z"}, {"frames": 2}])", "undo-runs.json"));
  now = seen();
  EXPECT_EQ(now.iteration, 0);
  EXPECT_FALSE(bench->runner().snapshot()->has_run());
  // Redo all three: each result comes back, nothing was recomputed or lost.
  player.run(parse_script(R"([{"key": "ctrl+shift+z"}, {"key": "ctrl+shift+z"},
                              {"key": "ctrl+shift+z"}, {"frames": 2}])",
                          "undo-runs.json"));
  now = seen();
  EXPECT_EQ(now.iteration, 40);
  EXPECT_EQ(now.knots, stepped.knots);
  EXPECT_EQ(now.penalty, 100);
  // And the run continues from the restored swarm exactly as from the original.
  player.run(parse_script(R"([{"key": "ctrl+z"}, {"click": "Step 1"}, {"wait": "idle"}])",
                          "undo-runs.json"));
  EXPECT_EQ(bench->runner().snapshot()->iteration(), 41);
  std::filesystem::remove_all(out);
}

// Issue 12, defect 6: a value typed into a field counts when the field is left by a click
// elsewhere, not only by Enter (20000 typed into iterations, then Optimise, ran 500); Escape
// gives the typed value up.
TEST_F(WorkbenchFixture, ATypedValueCountsWhenTheFieldIsLeft) {
  frames(2);
  testing::click(*bench, "param:optimizer.iterations");
  testing::type_text(*bench, "20000");
  EXPECT_EQ(bench->session().optimizer.iterations, 500);  // still typing
  testing::click(*bench, "Optimise");
  frames(1);
  EXPECT_EQ(bench->session().optimizer.iterations, 20000);
  OptimiserRunner& runner = bench->runner();
  for (int i = 0; i < 2000 && runner.snapshot()->commands_done < runner.commands_sent(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(runner.snapshot()->goal, 20000) << "the run did not use the typed value";
  testing::click(*bench, "Stop");
  // Escape gives up what was typed.
  testing::click(*bench, "param:optimizer.iterations");
  testing::type_text(*bench, "7");
  testing::press(*bench, keys::kEscape);
  EXPECT_EQ(bench->session().optimizer.iterations, 20000);
}

// Issue 12, defect 8: a knot cell shows the digits that fit, and editing starts from all of them
// (End, Backspace, Enter on 1.2345678901234567 gives 1.234567890123456, not a cut-off display);
// a value typed into a cell counts when the cell is left.
TEST_F(WorkbenchFixture, AKnotCellIsEditedFromItsFullValue) {
  ASSERT_TRUE(bench->set_knot(0, 2, 1.2345678901234567));
  frames(2);
  player_tab(*bench, *renderer, "Controls");
  for (const char* cell : {"knot-value:1:2", "knot-value:2:3", "knot-value:3:3"}) {
    ASSERT_NE(bench->widgets().find(cell), nullptr) << cell;
  }
  testing::click(*bench, "knot-value:1:2");
  testing::press(*bench, keys::kEnd);
  testing::press(*bench, keys::kBackspace);
  testing::press(*bench, keys::kEnter);
  frames(1);
  EXPECT_EQ(bench->session().controls.coefficients[0][2], 1.234567890123456)
      << format_value(bench->session().controls.coefficients[0][2]);
  // Typed and left by a click on another cell.
  testing::click(*bench, "knot-value:2:3");
  testing::type_text(*bench, "2.5");
  testing::click(*bench, "knot-value:3:3");
  frames(1);
  EXPECT_EQ(bench->session().controls.coefficients[1][3], 2.5);
}

// Issue 12, defect 7: a refused value is shown at its field and moves nothing ("abc" in the
// penalty printed the error above the fields and pushed every row down, so the next click set dt
// to −5).
TEST_F(WorkbenchFixture, ARefusedValueIsShownAtItsFieldWithoutMovingTheRows) {
  player_tab(*bench, *renderer, "Model & problem");
  frames(1);
  const auto rect = [&](const std::string& name) {
    const WidgetRegistry::Rect* r = bench->widgets().find(name);
    return r != nullptr ? *r : WidgetRegistry::Rect{ImVec2(-1, -1), ImVec2(-1, -1)};
  };
  const std::vector<std::string> rows = {"param:model.I1", "param:problem.penalty",
                                         "param:problem.dt", "param:problem.T"};
  std::vector<float> before;
  for (const std::string& name : rows) before.push_back(rect(name).min.y);
  ASSERT_GE(before[1], 0.0f);
  const ImVec2 field = rect("param:problem.penalty").centre();
  testing::click_at(*bench, field);
  testing::type_text(*bench, "abc");
  testing::press(*bench, keys::kEnter);
  frames(2);
  EXPECT_FALSE(bench->edit_error().empty());
  EXPECT_EQ(bench->session().problem.penalty, Session().problem.penalty);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rect(rows[i]).min.y, before[i]) << rows[i] << " moved";
  }
  if (const char* dir = std::getenv("FELIS_UI_TEST_OUTPUT"); dir != nullptr && *dir != '\0') {
    bench->frame();
    ui::write_png(std::filesystem::path(dir) / "refused_value.png", renderer->read_pixels());
    bench->end_frame();
  }
  // The reason is drawn just below the refused field.
  const WidgetRegistry::Rect error = rect("field-error");
  EXPECT_NEAR(error.min.y, rect("param:problem.penalty").max.y, 4.0f);
  // A good value clears it.
  testing::click_at(*bench, field);
  testing::type_text(*bench, "120");
  testing::press(*bench, keys::kEnter);
  frames(2);
  EXPECT_EQ(bench->session().problem.penalty, 120.0);
  EXPECT_EQ(bench->widgets().find("field-error"), nullptr);
}

// Issue 12, defect 11: the file given on the command line is in Open's recent list, and Ctrl+Q
// quits — at once when nothing is unsaved, through the unsaved-changes prompt otherwise.
TEST_F(WorkbenchFixture, TheStartFileIsRecentAndCtrlQQuits) {
  const auto dir = testing::scratch_dir("quit");
  const auto file = dir / "paper.json";
  std::filesystem::copy_file(testing::source_dir() / "sessions" / "paper.json", file);
  WorkbenchOptions options;
  options.presets_dir = testing::source_dir() / "sessions";
  options.recent_file = dir / "recent.txt";
  options.window = true;
  {
    Workbench window(*renderer, options);
    window.open(load_session(file), file);
    ASSERT_EQ(window.recent_files().paths().size(), 1u);
    EXPECT_EQ(window.recent_files().paths()[0], std::filesystem::absolute(file).string());
    ASSERT_TRUE(window.set_parameter(*find_parameter("problem.penalty"), 120.0));
    testing::press(window, 'Q', true);
    EXPECT_FALSE(window.quit_confirmed());  // unsaved: the prompt asks first
    EXPECT_NE(window.widgets().find("Discard"), nullptr);
    window.undo();
    testing::press(window, keys::kEscape);  // closes the prompt
    testing::press(window, 'Q', true);
    EXPECT_TRUE(window.quit_confirmed());
  }
  std::filesystem::remove_all(dir);
}

// Issue 12, defect 5 in the workbench: after pso+polish the convergence plot's polish phase ends
// at the J the headline shows.
TEST_F(WorkbenchFixture, ThePolishPhaseEndsAtTheShownJ) {
  const auto out = testing::scratch_dir("polish-curve");
  frames(1);
  ScriptPlayer player(*bench, *renderer, {out, 120.0, "p.json"});
  player.run(parse_script(R"([{"set": "optimizer.method", "value": "pso+polish"},
                              {"set": "optimizer.iterations", "value": 40}, {"click": "Optimise"},
                              {"wait": "idle"}, {"frames": 2}])",
                          "p.json"));
  const ui::ViewModel& view = bench->view_model();
  ASSERT_FALSE(view.polish_history.empty());
  EXPECT_NEAR(view.polish_history.back(), view.evaluation.cost, 1e-9 * view.evaluation.cost);
  EXPECT_LT(view.polish_history.back(), view.cost_history.back());
  std::filesystem::remove_all(out);
}

TEST_F(WorkbenchFixture, SizeChangeAfterARunAsksForARestart) {
  const auto out = testing::scratch_dir("restart");
  frames(1);
  ScriptPlayer player(*bench, *renderer, {out, 120.0, "restart.json"});
  player.run(parse_script(R"([{"set": "optimizer.iterations", "value": 5}, {"click": "Optimise"},
                              {"wait": "idle"}, {"set": "controls.intervals", "value": 6},
                              {"click": "Step 1"}, {"wait": "idle"}])",
                          "restart.json"));
  auto run = bench->runner().snapshot();
  EXPECT_EQ(run->iteration(), 5);
  EXPECT_FALSE(run->restart_reason.empty());
  // The saved session leaves the old run out rather than writing one that does not fit.
  EXPECT_FALSE(bench->session_with_run().result.has_value());
  player.run(parse_script(R"([{"click": "Restart"}, {"wait": "idle"}])", "restart.json"));
  run = bench->runner().snapshot();
  EXPECT_TRUE(run->restart_reason.empty());
  ASSERT_TRUE(run->has_swarm());
  EXPECT_EQ(run->swarm()->dimension(), 15);
  EXPECT_EQ(run->iteration(), 5);
  EXPECT_TRUE(bench->session_with_run().result.has_value());
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace felis::workbench
