// The workbench's view settings (issue 12): the UI scale (Ctrl+= / Ctrl+- / Ctrl+0, the largest
// that fits a small window) and the splitters, both kept in the session's ui block and read back
// from it; malformed values fall back without failing the load.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {

using testing::WorkbenchFixture;

TEST(ViewSettings, ScaleAndSplittersRoundTripThroughTheUiBlock) {
  ViewSettings s;
  s.scale = 1.5;
  s.layout.left_width = 512.0;
  s.layout.row_a = 0.5;
  s.layout.row_b = 0.2;
  s.layout.robot = 0.4;
  s.layout.results = 0.6;
  s.follow = true;
  Json ui = Json::object();
  ui["workbench"] = view_settings_to_json(s);
  EXPECT_EQ(view_settings_from_json(ui), s);
  // Through the session file's text too.
  EXPECT_EQ(view_settings_from_json(Json::parse(ui.dump())), s);
}

TEST(ViewSettings, OutOfRangeScaleAndLayoutFallBack) {
  Json ui = Json::parse(R"({"workbench": {"scale": 7, "layout": {"left_width": -3, "row_a": 5,
                           "row_b": 0.5, "robot": "wide", "results": 0.02}}})");
  const ViewSettings s = view_settings_from_json(ui);
  EXPECT_EQ(s.scale, 3.0);  // the largest scale
  // row_a clamps to 0.9, and with row_b the rows would leave the results no room: defaults.
  EXPECT_EQ(s.layout, ViewSettings::Layout{});
  ui["workbench"]["layout"] = Json::parse(R"({"left_width": 0, "row_a": 0.3, "results": 0.02})");
  const ViewSettings t = view_settings_from_json(ui);
  EXPECT_EQ(t.layout.left_width, 0.0);  // automatic
  EXPECT_EQ(t.layout.row_a, 0.3);
  EXPECT_EQ(t.layout.results, 0.1);  // clamped
  EXPECT_EQ(view_settings_from_json(Json::parse(R"({"workbench": {"scale": 1.3}})")).scale, 1.25);
}

TEST(ViewSettings, ScalesStepThroughTheListAndFitTheWindow) {
  EXPECT_EQ(step_scale(1.0, 1), 1.1);
  EXPECT_EQ(step_scale(1.0, -1), 0.9);
  EXPECT_EQ(step_scale(3.0, 1), 3.0);
  EXPECT_EQ(step_scale(0.8, -1), 0.8);
  EXPECT_EQ(step_scale(1.3, 0), 1.25);
  EXPECT_EQ(fitting_scale(1.5, ImVec2(1920, 1080)), 1.5);
  EXPECT_EQ(fitting_scale(2.0, ImVec2(1920, 1080)), 1.75);  // 1080 px hold 600 × 1.8
  EXPECT_EQ(fitting_scale(1.5, ImVec2(800, 600)), 1.0);
  EXPECT_EQ(fitting_scale(1.0, ImVec2(400, 300)), 0.8);  // never below the smallest
}

TEST_F(WorkbenchFixture, CtrlPlusAndMinusScaleTheFontsAndTheSessionKeepsIt) {
  frames(1);
  const float base = ImGui::GetFontSize();
  testing::press(*bench, keys::kEqual, true);
  frames(1);
  EXPECT_EQ(bench->view_settings().scale, 1.1);
  EXPECT_NEAR(ImGui::GetFontSize(), base * 1.1f, 0.01f);
  EXPECT_NE(bench->status().find("UI scale 110 %"), std::string::npos) << bench->status();
  testing::press(*bench, keys::kEqual, true);
  testing::press(*bench, keys::kMinus, true);
  EXPECT_EQ(bench->view_settings().scale, 1.1);
  // Saved and opened again, the session brings its scale.
  const Session saved = bench->session_with_run();
  EXPECT_EQ(session_ui(saved)["workbench"]["scale"], 1.1);
  testing::press(*bench, '0', true);
  EXPECT_EQ(bench->view_settings().scale, 1.0);
  bench->open(saved, {});
  frames(1);
  EXPECT_EQ(bench->view_settings().scale, 1.1);
  EXPECT_NEAR(ImGui::GetFontSize(), base * 1.1f, 0.01f);
  // The 1280x800 frame holds at most 1.25 (800 px / 600): 2 is asked for, 1.25 is shown.
  bench->set_scale(2.0);
  frames(1);
  EXPECT_EQ(bench->view_settings().scale, 2.0);
  EXPECT_NEAR(ImGui::GetFontSize(), base * 1.25f, 0.01f);
  EXPECT_NE(bench->status().find("too small"), std::string::npos) << bench->status();
}

TEST_F(WorkbenchFixture, DraggingASplitterResizesThePanelsAndTheSessionKeepsIt) {
  frames(1);
  const WidgetRegistry::Rect before = *bench->widgets().find("splitter:left");
  const ImVec2 from = before.centre();
  const ImVec2 to(from.x + 100.0f, from.y);
  testing::drag(*bench, from, to);
  frames(1);
  const WidgetRegistry::Rect after = *bench->widgets().find("splitter:left");
  EXPECT_NEAR(after.min.x - before.min.x, 100.0f, 1.0f);
  const double left_width = bench->view_settings().layout.left_width;
  EXPECT_NEAR(left_width, after.min.x - 6.0f, 2.0f);  // the panel ends where the splitter starts
  // The figures' row splitter moves the first row's height.
  const double row_a = bench->view_settings().layout.row_a;
  const WidgetRegistry::Rect row = *bench->widgets().find("splitter:row_a");
  testing::drag(*bench, row.centre(), ImVec2(row.centre().x, row.centre().y + 40.0f), 2);
  frames(1);
  EXPECT_GT(bench->view_settings().layout.row_a, row_a);
  // Kept by the session; a double click puts the left splitter back.
  const Session saved = bench->session_with_run();
  EXPECT_EQ(view_settings_from_json(session_ui(saved)).layout, bench->view_settings().layout);
  const ImVec2 at = bench->widgets().find("splitter:left")->centre();
  for (int k = 0; k < 2; ++k) testing::click_at(*bench, at);
  EXPECT_EQ(bench->view_settings().layout.left_width, 0.0);
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// Issue 12, export: the trajectory CSV is what `felis simulate --csv` writes for the saved
// session; the pictures carry the session; nothing is written over the session's own file.
TEST_F(WorkbenchFixture, ExportsWriteWhatTheCommandsWriteAndCarryTheSession) {
  const auto dir = testing::scratch_dir("export");
  Session session = load_session(testing::source_dir() / "sessions" / "paper.json");
  session.controls.coefficients[1][2] = 1.25;  // a motion, not zero torques
  session.problem.duration = 0.5;              // a short animation
  save_session_atomic(session, dir / "s.json");
  bench->open(load_session(dir / "s.json"), dir / "s.json");
  frames(1);

  bench->export_to(ExportKind::kTrajectoryCsv, dir / "t.csv");
  const std::string command = std::string(FELIS_BINARY) + " simulate " + (dir / "s.json").string() +
                              " --csv " + (dir / "cli.csv").string() + " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_EQ(file_text(dir / "t.csv"), file_text(dir / "cli.csv"));
  EXPECT_EQ(file_text(dir / "t.csv").rfind("t,psi", 0), 0u)
      << file_text(dir / "t.csv").substr(0, 40);

  bench->export_to(ExportKind::kDashboardPng, dir / "d.png");
  bench->export_to(ExportKind::kViewPng, dir / "v.png", ui::View::kRobot);
  for (const char* name : {"d.png", "v.png"}) {
    // The picture opens as the session the workbench would save.
    EXPECT_EQ(session_text(file_text(dir / name), name), dump_session(bench->session_with_run()))
        << name;
  }
  int w = 0, h = 0;
  {
    std::ifstream in(dir / "d.png", std::ios::binary);
    in.seekg(16);
    unsigned char size[8];
    in.read(reinterpret_cast<char*>(size), 8);
    w = (size[0] << 24) | (size[1] << 16) | (size[2] << 8) | size[3];
    h = (size[4] << 24) | (size[5] << 16) | (size[6] << 8) | size[7];
  }
  EXPECT_EQ(w, 1280);
  EXPECT_EQ(h, 800);

  bench->export_to(ExportKind::kAnimation, dir / "frames");
  EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "frame_00000.png"));

  // Never over the session's own file; the file is as it was.
  const std::string before = file_text(dir / "s.json");
  EXPECT_THROW(bench->export_to(ExportKind::kTrajectoryCsv, dir / "s.json"), SessionError);
  EXPECT_EQ(file_text(dir / "s.json"), before);
  // From the menu: a failure goes to the status line.
  bench->request_export(ExportKind::kTrajectoryCsv, dir / "s.json");
  frames(1);
  EXPECT_EQ(bench->status().rfind("could not export", 0), 0u) << bench->status();
  std::filesystem::remove_all(dir);
}

// A plot's menu asks; the workbench gives a maximised plot the right side, saves a plot's PNG
// through the export box, and keeps a range the user chose when new data comes.
TEST_F(WorkbenchFixture, PlotsMaximiseSaveThemselvesAndKeepAChosenRange) {
  const auto dir = testing::scratch_dir("plots");
  save_session_atomic(load_session(testing::source_dir() / "sessions" / "paper.json"),
                      dir / "s.json");
  bench->open(load_session(dir / "s.json"), dir / "s.json");
  frames(2);
  ASSERT_NE(bench->widgets().find("3D view"), nullptr);
  bench->dashboard().angles.maximised = true;
  frames(1);
  EXPECT_EQ(bench->widgets().find("3D view"), nullptr);  // the figure has the right side
  EXPECT_EQ(bench->widgets().find("knot:2:1"), nullptr);
  bench->dashboard().euler.maximised = true;  // another asked for: it takes the place
  frames(1);
  EXPECT_FALSE(bench->dashboard().angles.maximised);
  bench->dashboard().euler.maximised = false;  // restored
  frames(1);
  EXPECT_NE(bench->widgets().find("3D view"), nullptr);

  bench->dashboard().rates.save_requested = true;
  frames(2);
  EXPECT_FALSE(bench->dashboard().rates.save_requested);
  ASSERT_NE(bench->widgets().find("path"), nullptr);  // the export box, at s-rates.png
  testing::click(*bench, "OK");
  frames(1);
  EXPECT_TRUE(std::filesystem::exists(dir / "s-rates.png")) << bench->status();

  // A chosen range stays through an edit; an untouched plot refits to the new data.
  ui::PlotState& angles = bench->dashboard().angles;
  angles.x_min = 0.5;
  angles.x_max = 1.0;
  angles.user_range = true;
  const double euler_max = bench->dashboard().euler.x_max;
  bench->dashboard().euler.x_max = 99.0;
  ASSERT_TRUE(bench->set_parameter(*find_parameter("problem.penalty"), 150.0));
  frames(1);
  EXPECT_EQ(angles.x_min, 0.5);
  EXPECT_EQ(angles.x_max, 1.0);
  EXPECT_EQ(bench->dashboard().euler.x_max, euler_max);
  std::filesystem::remove_all(dir);
}

// Compare (issue 12): a pinned result or another session is drawn as ghosts in every figure and as
// a faded robot beside this one, with the differences; clearing it takes them away.
TEST_F(WorkbenchFixture, AReferenceIsDrawnAsGhostsWithItsDifferences) {
  Session session = load_session(testing::source_dir() / "sessions" / "paper.json");
  session.controls.coefficients[1][2] = 1.25;
  bench->open(session, {});
  frames(1);
  bench->pin_reference();
  const double pinned_cost = bench->view_model().evaluation.cost;
  ASSERT_TRUE(bench->set_knot(1, 2, -2.0));
  frames(1);
  ASSERT_NE(bench->reference(), nullptr);
  EXPECT_EQ(bench->reference()->evaluation.cost, pinned_cost);
  ui::DashboardState& d = bench->dashboard();
  ASSERT_EQ(d.reference, bench->reference());
  for (ui::View view :
       {ui::View::kTorques, ui::View::kAngles, ui::View::kEuler, ui::View::kRates}) {
    const ui::PlotSpec with = ui::figure(view, bench->view_model(), d);
    // The reference's curves are the ghosts: the same samples as its own figure's.
    const ui::PlotSpec own = ui::figure(view, *bench->reference(), ui::DashboardState{});
    std::size_t ghosts = 0;
    for (const ui::PlotSeries& s : with.series) {
      if (s.shown_with != "reference") continue;
      EXPECT_EQ(s.y, own.series[ghosts].y) << ui::to_string(view);
      ++ghosts;
    }
    EXPECT_EQ(ghosts, 3u) << ui::to_string(view);
  }
  // The robot and its faded reference at the same instant.
  const ui::SceneSpec scene = ui::scene_for(bench->view_model(), d, 1.5);
  ASSERT_EQ(scene.poses.size(), 2u);
  EXPECT_GT(scene.poses[1].fade, 0.0f);
  EXPECT_NE(scene.poses[0].state, scene.poses[1].state);
  EXPECT_NE(bench->status().find("reference"), std::string::npos);
  bench->clear_reference();
  frames(1);
  EXPECT_EQ(ui::scene_for(bench->view_model(), bench->dashboard(), 1.5).poses.size(), 1u);
  // Compare ▸ Load asks for the file in its own box (what it asks read past its table before).
  testing::click(*bench, "Compare ▾");
  frames(1);
  testing::click(*bench, "compare:load");
  frames(2);
  EXPECT_NE(bench->widgets().find("path"), nullptr);
  EXPECT_NE(bench->widgets().find("browser"), nullptr);
  testing::press(*bench, keys::kEscape);
  // Another session as the reference; a file that is not one says why.
  bench->load_reference(testing::source_dir() / "sessions" / "paper.json");
  EXPECT_EQ(bench->reference_name(), "paper.json");
  EXPECT_THROW(bench->load_reference(testing::source_dir() / "missing.json"), SessionError);
}

// The View menu: degrees for every angle shown, and a 3D view that follows the robot (its
// orientation taken out of the pose, its shape kept).
TEST_F(WorkbenchFixture, TheViewMenuSwitchesToDegreesAndFollowsTheRobot) {
  Session session = load_session(testing::source_dir() / "sessions" / "paper.json");
  session.controls.coefficients[1][2] = 1.25;
  bench->open(session, {});
  frames(1);
  testing::click(*bench, "View ▾");
  frames(1);  // the menu opens
  testing::click(*bench, "view:degrees");
  frames(1);
  EXPECT_EQ(bench->view_settings().angle_unit, ui::AngleUnit::kDegrees);
  EXPECT_EQ(ui::figure(ui::View::kAngles, bench->view_model(), bench->dashboard()).angle_unit,
            ui::AngleUnit::kDegrees);
  bench->view().time = 2.0;
  frames(1);
  const ui::SceneSpec still = ui::scene_for(bench->view_model(), bench->dashboard(), 1.5);
  testing::click(*bench, "View ▾");
  frames(1);
  testing::click(*bench, "view:follow");
  frames(1);
  ASSERT_TRUE(bench->view_settings().follow);
  const ui::SceneSpec followed = ui::scene_for(bench->view_model(), bench->dashboard(), 1.5);
  ASSERT_EQ(followed.poses.size(), 1u);
  for (int i = 0; i < kStateDim; ++i) {
    const bool orientation = i == kEuler1 || i == kEuler2 || i == kEuler3;
    EXPECT_EQ(followed.poses[0].state[i], orientation ? 0.0 : still.poses[0].state[i]) << i;
  }
  EXPECT_NE(still.poses[0].state[kEuler2], 0.0);  // it had turned: following changes the view
}

}  // namespace
}  // namespace felis::workbench
