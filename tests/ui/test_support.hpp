// Shared fixtures of the UI tests: the paper's replay as a view model (the printed optimum of
// Sec. V.A through this model, MODEL.md inconsistency 2) and pixel helpers.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "felis/problem.hpp"
#include "felis/ui/backend.hpp"
#include "felis/ui/input.hpp"
#include "felis/ui/snapshot.hpp"
#include "felis/ui/view_model.hpp"

namespace felis::ui::test {

inline FlipProblem paper_problem() {
  return FlipProblem(ModelParams{}, ProblemSettings{},
                     std::make_shared<CubicSplineBasis>(2.5, 5, true));
}

inline ViewModel paper_view(std::vector<double> history = {}) {
  ViewModel view = make_view_model(paper_problem(), paper_printed_optimum(), std::move(history),
                                   "paper replay", "the printed optimum of Sec. V.A");
  view.reference_cost = 64.81;
  return view;
}

// Pixels whose colour is within `tolerance` (max channel difference) of rgb.
inline int count_colour(const Image& image, std::uint32_t rgb, int tolerance) {
  const int r = static_cast<int>((rgb >> 16) & 0xFF);
  const int g = static_cast<int>((rgb >> 8) & 0xFF);
  const int b = static_cast<int>(rgb & 0xFF);
  int count = 0;
  for (std::size_t i = 0; i + 3 < image.rgba.size(); i += 4) {
    if (std::abs(image.rgba[i] - r) <= tolerance && std::abs(image.rgba[i + 1] - g) <= tolerance &&
        std::abs(image.rgba[i + 2] - b) <= tolerance) {
      ++count;
    }
  }
  return count;
}

// Pushes the events that bring the input to this state: the pointer at `at`, only `button` held
// (−1: none), only `key` down (−1: none), `typed` typed. Frames are then drawn until the queue is
// empty (the queue's rules may need more than one: a press after a move waits a frame).
inline void reach(InputQueue& queue, ImVec2 at, int button = -1, int key = -1,
                  const std::string& typed = "") {
  const FrameInput& now = queue.state();
  if (now.mouse_x != at.x || now.mouse_y != at.y) queue.move(at.x, at.y);
  for (int b = 0; b < kInputButtons; ++b) {
    const bool want = b == button;
    if (now.buttons[static_cast<std::size_t>(b)] != want) queue.button(b, want);
  }
  for (int k = 0; k < kInputKeys; ++k) {
    const bool want = k == key;
    if (now.keys.test(static_cast<std::size_t>(k)) != want) queue.key(k, want);
  }
  if (!typed.empty()) queue.text(typed);
}

// When FELIS_UI_TEST_OUTPUT names a directory, the tests leave their pictures there to look at.
inline void keep(const Image& image, const std::string& name) {
  const char* dir = std::getenv("FELIS_UI_TEST_OUTPUT");
  if (dir == nullptr || *dir == '\0') return;
  std::filesystem::create_directories(dir);
  write_png(std::filesystem::path(dir) / name, image);
}

}  // namespace felis::ui::test
