// The window path: a frame rendered in a real GLFW window (under Xvfb) matches the headless
// (OSMesa) frame of the same view model. Skipped when there is no display.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"
#include "test_support.hpp"

namespace felis::ui {
namespace {

TEST(WindowBackend, FrameMatchesTheHeadlessFrame) {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    GTEST_SKIP() << "no DISPLAY: run under xvfb-run to test the window path";
  }
  const ViewModel view = test::paper_view({3000.0, 900.0, 400.0, 120.0});
  SnapshotOptions options;
  options.width = 1024;
  options.height = 640;

  RendererOptions window_options;
  window_options.backend.kind = BackendKind::kWindow;
  window_options.backend.width = options.width;
  window_options.backend.height = options.height;
  Image window_frame;
  {
    Renderer window(window_options);
    ASSERT_FALSE(window.backend().is_headless());
    ASSERT_EQ(window.backend().width(), options.width);
    ASSERT_EQ(window.backend().height(), options.height);
    window_frame = render_snapshot(window, view, options);
  }
  const Image headless_frame = render_snapshot(view, options);
  test::keep(window_frame, "window.png");
  ASSERT_EQ(window_frame.width, headless_frame.width);
  ASSERT_EQ(window_frame.height, headless_frame.height);

  // Both are llvmpipe, but through GLX and OSMesa: allow rounding, not a different picture.
  double total = 0.0;
  std::size_t different = 0;
  for (std::size_t i = 0; i < window_frame.rgba.size(); ++i) {
    const int d = std::abs(window_frame.rgba[i] - headless_frame.rgba[i]);
    total += d;
    if (d > 48) ++different;
  }
  const double mean = total / static_cast<double>(window_frame.rgba.size());
  EXPECT_LT(mean, 1.0);
  EXPECT_LT(different, window_frame.rgba.size() / 500);
  std::printf(
      "window vs headless: mean |Δ| = %.4f per channel, %zu channel values differ by > 48\n", mean,
      different);
}

}  // namespace
}  // namespace felis::ui
