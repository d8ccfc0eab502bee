// The workbench in a real window (GLFW under Xvfb), issue 12: at the minimum window (800x600),
// the default (1280x800) and a large one at UI scale 1.5 (1920x1080), after a run, on every tab,
// nothing is cut off (the same check as layout_test.cpp, from ImGui's rectangles and glyphs), and
// each is kept as a screenshot to look at. A key tapped between two frames (press and release
// before the next frame, as a fast typist's tap arrives) still reaches the workbench.
#include <gtest/gtest.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdlib>

#include "felis/ui/snapshot.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {

struct WindowCase {
  int width;
  int height;
  double scale;
};

class WindowLayout : public ::testing::TestWithParam<WindowCase> {
 protected:
  void SetUp() override {
    const char* display = std::getenv("DISPLAY");
    if (display == nullptr || *display == '\0') GTEST_SKIP() << "no DISPLAY: run under xvfb-run";
    ui::RendererOptions options;
    options.backend.kind = ui::BackendKind::kWindow;
    options.backend.width = GetParam().width;
    options.backend.height = GetParam().height;
    options.backend.min_width = 800;
    options.backend.min_height = 600;
    options.interactive = true;  // the window's input into the queue, as `felis gui` has it
    renderer = std::make_unique<ui::Renderer>(options);
    bench = testing::short_run_workbench(*renderer, GetParam().scale);
  }
  void TearDown() override {
    bench.reset();
    renderer.reset();
  }
  std::string name() const {
    return std::to_string(GetParam().width) + "x" + std::to_string(GetParam().height) + "-scale" +
           std::to_string(static_cast<int>(GetParam().scale * 100));
  }

  std::unique_ptr<ui::Renderer> renderer;
  std::unique_ptr<Workbench> bench;
};

TEST_P(WindowLayout, EveryTabFitsAndIsKeptAsAScreenshot) {
  ASSERT_FALSE(renderer->backend().is_headless());
  ASSERT_EQ(renderer->backend().width(), GetParam().width);
  testing::optimise_and_show(*bench);
  ASSERT_TRUE(bench->run().has_run());
  for (Tab tab : kTabs) {
    const std::string label = std::string("tab:") + tab_label(tab);
    testing::click(*bench, label);
    bench->frame();
    EXPECT_EQ(testing::layout_problems(*bench), "") << name() << ", " << label;
    const ui::Image shot = renderer->read_pixels();
    bench->end_frame();
    ui::write_png(std::filesystem::path(FELIS_SHOT_DIR) /
                      ("window-" + name() + "-" + std::to_string(static_cast<int>(tab)) + ".png"),
                  shot);
  }
}

TEST_P(WindowLayout, AKeyTappedBetweenTwoFramesIsSeen) {
  auto* window = static_cast<GLFWwindow*>(renderer->backend().native_window());
  // The callback the window has (the renderer's), taken and put back as it was.
  const GLFWkeyfun callback = glfwSetKeyCallback(window, nullptr);
  glfwSetKeyCallback(window, callback);
  ASSERT_NE(callback, nullptr);
  testing::input(*bench, {});
  ASSERT_NE(bench->view_settings().tab, Tab::kHelp);
  // F1 (the help) pressed and released before the next frame.
  callback(window, GLFW_KEY_F1, 0, GLFW_PRESS, 0);
  callback(window, GLFW_KEY_F1, 0, GLFW_RELEASE, 0);
  testing::input(*bench, {});
  testing::input(*bench, {});
  EXPECT_EQ(bench->view_settings().tab, Tab::kHelp);
  // The release arrived: the key is up again, and a second tap is a second press.
  EXPECT_FALSE(ImGui::GetIO().KeysDown[GLFW_KEY_F1]);
}

INSTANTIATE_TEST_SUITE_P(Sizes, WindowLayout,
                         ::testing::Values(WindowCase{800, 600, 1.0}, WindowCase{1280, 800, 1.0},
                                           WindowCase{1920, 1080, 1.5}),
                         [](const ::testing::TestParamInfo<WindowCase>& param_info) {
                           return std::to_string(param_info.param.width) + "x" +
                                  std::to_string(param_info.param.height);
                         });

}  // namespace
}  // namespace felis::workbench
