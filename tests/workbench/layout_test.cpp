// The workbench's layout (issue 12, defect 10): at the minimum window, the default window and a
// large one at UI scale 1.5, on every tab, scrolled from top to bottom, with a run's result and
// with the file prompts open, no widget and no text is cut off. Checked from ImGui's own item
// rectangles (each named widget inside its clip rectangle, its label inside its frame) and from the
// frame's glyph quads (none reaching past its clip rectangle).
#include <gtest/gtest.h>

#include "felis/workbench/recovery.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {

struct LayoutCase {
  int width;
  int height;
  double scale;
};

class LayoutTest : public ::testing::TestWithParam<LayoutCase> {
 protected:
  void SetUp() override {
    ui::RendererOptions options;
    options.backend.kind = ui::BackendKind::kHeadless;
    options.backend.width = GetParam().width;
    options.backend.height = GetParam().height;
    renderer = std::make_unique<ui::Renderer>(options);
    bench = testing::short_run_workbench(*renderer, GetParam().scale);
  }
  void TearDown() override {
    bench.reset();
    renderer.reset();
  }

  // One frame; what it drew must all fit (the left panel's tab body scrolls: text may be cut at
  // its top and bottom there, never at its sides).
  // `push` gives the frame's input (testing::input's).
  void expect_frame_fits(const std::string& where,
                         const std::function<void(ui::InputQueue&)>& push = {}) {
    if (push) push(renderer->input());
    bench->frame();
    const std::string problems = testing::layout_problems(*bench);
    EXPECT_EQ(problems, "") << GetParam().width << "x" << GetParam().height << " at scale "
                            << GetParam().scale << ", " << where;
    bench->end_frame();
  }

  static void scroll(ui::InputQueue& q, ImVec2 at, float notches) {
    q.move(at.x, at.y);
    ui::InputEvent turn;
    turn.kind = ui::InputKind::kWheel;
    turn.y = notches;
    q.push(turn);
  }

  std::unique_ptr<ui::Renderer> renderer;
  std::unique_ptr<Workbench> bench;
};

TEST_P(LayoutTest, EveryWidgetAndTextFitsOnEveryTabAndPrompt) {
  testing::optimise_and_show(*bench);
  ASSERT_TRUE(bench->run().has_run());

  for (Tab tab : kTabs) {
    const std::string label = std::string("tab:") + tab_label(tab);
    testing::input(*bench, {});
    testing::click(*bench, label);
    expect_frame_fits(label);
    // Down the tab's rows: every row shows once.
    const ImVec2 over = testing::centre_of(*bench, label);
    for (int k = 0; k < 12; ++k) {
      expect_frame_fits(
          label + ", scrolled " + std::to_string(k + 1) + " times",
          [&](ui::InputQueue& q) { scroll(q, ImVec2(over.x, over.y + 120.0f), -3.0f); });
    }
  }
  // The prompts: Open (with the recent list), and the unsaved-changes question on quit.
  testing::press(*bench, 'O', true);
  expect_frame_fits("the Open prompt");
  testing::press(*bench, keys::kEscape);
  testing::input(*bench, {});
  ASSERT_TRUE(bench->modified());
  EXPECT_FALSE(bench->request_quit());
  testing::input(*bench, {});
  expect_frame_fits("the unsaved-changes prompt");
}

// The "Recovered changes" prompt, with a long file name, the stale warning and two recoveries
// waiting, fits at every size; so does Open with eight recent files and the recovered work listed.
TEST_P(LayoutTest, TheRecoveryPromptFits) {
  const auto dir = testing::scratch_dir("layout-recovery-" + std::to_string(GetParam().width));
  const auto file = dir / "a-session-with-a-long-name.json";
  const Session session = load_session(testing::source_dir() / "sessions" / "paper.json");
  save_session_atomic(session, file);
  for (int k = 1; k <= 2; ++k) {
    Session recovered = session;
    recovered.problem.penalty = 100 + k;
    RecoveryHeader header;
    header.of = file;
    header.original = FileStamp{1, 1};  // not the file's now: stale
    header.saved_ms = 1710250325000 + k;
    put_recovery_header(recovered, header);
    save_new_session(recovered, recovery_beside(file));
  }
  // And Open, listing the per-user folder's recovered work under the recent files.
  const auto folder = dir / "state";
  std::filesystem::create_directories(folder);
  for (int k = 1; k <= 5; ++k) {
    save_session_atomic(session, folder / ("unsaved-20250312-14320" + std::to_string(k) +
                                           "-a-long-name-for-the-list.recovery.json"));
  }
  WorkbenchOptions options;
  options.presets_dir = testing::source_dir() / "sessions";
  options.recent_file = dir / "recent.txt";
  options.window = true;
  options.recovery.enabled = true;
  options.recovery.folder = folder;
  for (int k = 0; k < 8; ++k) {
    RecentFiles(options.recent_file)
        .add(dir / ("a-recent-session-with-a-long-name-" + std::to_string(k) + ".json"));
  }
  bench = std::make_unique<Workbench>(*renderer, options);
  bench->set_scale(GetParam().scale);
  bench->open(load_session(file), file);
  testing::input(*bench, {});
  testing::input(*bench, {});
  ASSERT_EQ(bench->recovery_offers(), 2u) << bench->status();
  ASSERT_FALSE(bench->recovery_offer()->stale.empty());
  expect_frame_fits("the recovery prompt");
  EXPECT_NE(bench->widgets().find("Restore"), nullptr);
  testing::click(*bench, "Later");
  testing::press(*bench, 'O', true);
  testing::input(*bench, {});
  expect_frame_fits("the Open prompt with recovered work");
  EXPECT_NE(bench->widgets().find("recovered:unsaved-20250312-143205-a-long-name-for-the-list."
                                  "recovery.json"),
            nullptr);
  bench.reset();
  std::filesystem::remove_all(dir);
}

// The Run tab's settings stay where they are when the first run starts (they jumped up 64 px
// when the hint above the buttons went away), at every size.
TEST_P(LayoutTest, TheFirstRunMovesNoRowOfTheRunTab) {
  testing::input(*bench, {});
  const WidgetRegistry::Rect before = *bench->widgets().find("param:optimizer.iterations");
  const WidgetRegistry::Rect stop_before = *bench->widgets().find("Stop");
  testing::click(*bench, "Optimise");
  bench->runner().wait_idle(60.0);
  bench->take_up_run_now();
  testing::input(*bench, {});
  ASSERT_TRUE(bench->run().has_run());
  const WidgetRegistry::Rect* after = bench->widgets().find("param:optimizer.iterations");
  ASSERT_NE(after, nullptr);
  EXPECT_EQ(after->min.y, before.min.y);
  EXPECT_EQ(bench->widgets().find("Stop")->min.y, stop_before.min.y);
}

// The polish's settings are rows of the Run tab for a method that polishes, each algorithm's own
// only with it, and they fit like every other row (scrolled down to them).
TEST_P(LayoutTest, ThePolishSettingsShowForAMethodThatPolishes) {
  testing::input(*bench, {});
  testing::input(*bench, {});
  testing::click(*bench, "tab:Run");
  testing::input(*bench, {});
  const ImVec2 over = testing::centre_of(*bench, "tab:Run");
  // Whether the row shows anywhere from the top of the tab to its bottom.
  const auto shown = [&](const char* key) {
    const std::string name = std::string("param:optimizer.polish.") + key;
    bool seen = false;
    for (int k = 0; k < 12 && !seen; ++k) {
      testing::wheel_at(*bench, ImVec2(over.x, over.y + 120.0f), -3.0f);
      seen = bench->widgets().find(name) != nullptr;
    }
    for (int k = 0; k < 12; ++k) {  // back to the top
      testing::wheel_at(*bench, ImVec2(over.x, over.y + 120.0f), 3.0f);
    }
    return seen;
  };
  EXPECT_FALSE(shown("max_rounds"));  // pso: no polish
  ASSERT_TRUE(bench->set_parameter(*find_parameter("optimizer.method"), std::string("pso+polish")));
  EXPECT_TRUE(shown("max_rounds"));
  EXPECT_TRUE(shown("memory"));
  EXPECT_TRUE(shown("candidates"));
  EXPECT_TRUE(shown("handover_window"));  // the stagnation hand-over: pso+polish only
  EXPECT_TRUE(shown("handover_min"));
  EXPECT_FALSE(shown("constraint_tol"));
  ASSERT_TRUE(
      bench->set_parameter(*find_parameter("optimizer.polish.algorithm"), std::string("slsqp")));
  EXPECT_TRUE(shown("constraint_tol"));
  EXPECT_FALSE(shown("memory"));
  ASSERT_TRUE(bench->set_parameter(*find_parameter("optimizer.method"), std::string("polish")));
  EXPECT_FALSE(shown("candidates"));    // one start: the controls
  EXPECT_FALSE(shown("handover_rel"));  // no PSO phase to end
  EXPECT_TRUE(shown("max_evaluations"));
  for (int k = 0; k < 12; ++k) {
    expect_frame_fits(
        "the Run tab with the polish rows, scrolled " + std::to_string(k + 1) + " times",
        [&](ui::InputQueue& q) { scroll(q, ImVec2(over.x, over.y + 120.0f), -3.0f); });
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, LayoutTest,
                         ::testing::Values(LayoutCase{800, 600, 1.0}, LayoutCase{1280, 800, 1.0},
                                           LayoutCase{1920, 1080, 1.5}),
                         [](const ::testing::TestParamInfo<LayoutCase>& param_info) {
                           return std::to_string(param_info.param.width) + "x" +
                                  std::to_string(param_info.param.height) + "_scale" +
                                  std::to_string(static_cast<int>(param_info.param.scale * 100));
                         });

}  // namespace
}  // namespace felis::workbench
