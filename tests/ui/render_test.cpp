// Headless rendering tests that look at what was drawn: size, the robot turning over, the torque
// plot's colours, reproducible bytes, animation frames, and the view model behind the pictures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include <stb_image.h>

#include "felis/io/files.hpp"
#include "felis/io/png_text.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/ui/plot.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"
#include "test_support.hpp"

namespace felis::ui {
namespace {

using test::count_colour;
using test::keep;
using test::paper_view;

std::uint32_t rgb_of(ImU32 c) {
  return ((c >> IM_COL32_R_SHIFT) & 0xFF) << 16 | ((c >> IM_COL32_G_SHIFT) & 0xFF) << 8 |
         ((c >> IM_COL32_B_SHIFT) & 0xFF);
}

Renderer headless(int width, int height) {
  RendererOptions options;
  options.backend.kind = BackendKind::kHeadless;
  options.backend.width = width;
  options.backend.height = height;
  return Renderer(options);
}

TEST(Snapshot, HasTheRequestedSizeAndIsOpaque) {
  const ViewModel view = paper_view();
  SnapshotOptions options;
  options.width = 640;
  options.height = 360;
  const Image image = render_snapshot(view, options);
  EXPECT_EQ(image.width, 640);
  EXPECT_EQ(image.height, 360);
  ASSERT_EQ(image.rgba.size(), 640u * 360u * 4u);
  for (std::size_t i = 3; i < image.rgba.size(); i += 4) ASSERT_EQ(image.rgba[i], 255);
  // Not a blank frame: the white background covers well under all of it, and the 3D view's
  // shading gives many distinct colours.
  EXPECT_LT(count_colour(image, 0xFFFFFF, 0), 640 * 360 * 85 / 100);
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    colours.insert(static_cast<std::uint32_t>(image.rgba[i]) << 16 |
                   static_cast<std::uint32_t>(image.rgba[i + 1]) << 8 | image.rgba[i + 2]);
  }
  EXPECT_GT(colours.size(), 500u);
}

TEST(Snapshot, TheRobotTurnsOverBetweenStartAndEnd) {
  const ViewModel view = paper_view();
  SnapshotOptions options;
  options.width = 480;
  options.height = 360;
  options.view = View::kRobot;
  options.state.time = 0.0;
  const Image start = render_snapshot(view, options);
  options.state.time = view.duration();
  const Image end = render_snapshot(view, options);
  keep(start, "robot_t0.png");
  keep(end, "robot_tT.png");
  ASSERT_EQ(start.rgba.size(), end.rgba.size());
  std::size_t changed = 0;
  for (std::size_t i = 0; i < start.rgba.size(); i += 4) {
    const int d = std::abs(start.rgba[i] - end.rgba[i]) +
                  std::abs(start.rgba[i + 1] - end.rgba[i + 1]) +
                  std::abs(start.rgba[i + 2] - end.rgba[i + 2]);
    if (d > 60) ++changed;
  }
  // The bodies, their legs and their shadow move: several percent of the picture changes.
  EXPECT_GT(changed, start.rgba.size() / 4 / 25);
  // The front body's orange is visible in both pictures.
  EXPECT_GT(count_colour(start, 0xE08C33, 60), 200);
  EXPECT_GT(count_colour(end, 0xE08C33, 60), 200);
}

TEST(Snapshot, OneRendererRedrawsWhenTheInstantChanges) {
  // The 3D view reuses its texture only for an identical scene: a new instant must be drawn.
  const ViewModel view = paper_view();
  Renderer renderer = headless(320, 240);
  SnapshotOptions options;
  options.view = View::kRobot;
  options.state.time = 0.0;
  const Image start = render_snapshot(renderer, view, options);
  options.state.time = view.duration();
  const Image end = render_snapshot(renderer, view, options);
  options.state.time = 0.0;
  const Image again = render_snapshot(renderer, view, options);
  EXPECT_NE(start, end);
  EXPECT_EQ(start, again);
  options.state.camera = camera_preset(CameraPreset::kTop);
  EXPECT_NE(render_snapshot(renderer, view, options), start);
}

TEST(Snapshot, PlaybackKeepsTheBackgroundAndShowsWhatASingleFrameShows) {
  // Poses moving in front of a still camera: from the second instant on the sky, ground and axes
  // are copied, not drawn; every frame must equal the same instant drawn whole by a new renderer.
  const ViewModel view = paper_view();
  Renderer renderer = headless(320, 240);
  SnapshotOptions options;
  options.width = 320;
  options.height = 240;
  options.view = View::kRobot;
  const auto same_as_single_frame = [&](const char* what) {
    const Image played = render_snapshot(renderer, view, options);
    EXPECT_EQ(played, render_snapshot(view, options)) << what;
  };
  options.state.time = 0.0;
  same_as_single_frame("first instant");
  EXPECT_FALSE(renderer.scene().keeps_background(0));
  for (const double t : {0.3, 0.5, 1.0}) {
    options.state.time = t * view.duration();
    same_as_single_frame("later instant");
    EXPECT_TRUE(renderer.scene().keeps_background(0));
  }
  // A new camera is a new background: drawn whole, kept again once the poses move under it.
  options.state.camera = camera_preset(CameraPreset::kSide);
  same_as_single_frame("new camera");
  EXPECT_FALSE(renderer.scene().keeps_background(0));
  options.state.time = 0.2 * view.duration();
  same_as_single_frame("new camera, next instant");
  EXPECT_TRUE(renderer.scene().keeps_background(0));
}

TEST(Snapshot, TorquePlotShowsItsThreeSeriesColours) {
  const ViewModel view = paper_view();
  SnapshotOptions options;
  options.width = 640;
  options.height = 400;
  options.view = View::kTorques;
  const Image image = render_snapshot(view, options);
  keep(image, "torques.png");
  for (ImU32 colour : {kBendColour, kFrontColour, kRearColour}) {
    EXPECT_GT(count_colour(image, rgb_of(colour), 12), 150) << std::hex << rgb_of(colour);
  }
  // A colour no series uses is absent: the count above is not a property of any picture.
  EXPECT_EQ(count_colour(image, 0x00FF00, 12), 0);
}

TEST(Snapshot, SameSessionGivesIdenticalBytesTwice) {
  const ViewModel view = paper_view({3000.0, 900.0, 400.0, 120.0, 80.0});
  SnapshotOptions options;
  options.width = 800;
  options.height = 500;
  const std::vector<std::uint8_t> first = encode_png(render_snapshot(view, options));
  const std::vector<std::uint8_t> second = encode_png(render_snapshot(view, options));
  EXPECT_EQ(first, second);
  // And within one renderer, frame after frame.
  Renderer renderer = headless(800, 500);
  const Image a = render_snapshot(renderer, view, options);
  const Image b = render_snapshot(renderer, view, options);
  EXPECT_EQ(a, b);
  EXPECT_EQ(encode_png(a), first);
}

// One full-screen plot of the torques at instant t, drawn straight or through the renderer's
// layer cache; the second of two frames (auto-sized items settle on the second).
Image plot_frame(Renderer& renderer, const PlotSpec& spec, double t, bool cached) {
  PlotState state;
  Image image;
  for (int frame = 0; frame < 2; ++frame) {
    renderer.new_frame();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
    ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground);
    double cursor = t;
    draw_plot("torques", spec, state, ImGui::GetContentRegionAvail(), &cursor,
              cached ? &renderer.layers() : nullptr);
    ImGui::End();
    renderer.render();
    image = renderer.read_pixels();
    renderer.end_frame();
  }
  return image;
}

int largest_channel_difference(const Image& a, const Image& b) {
  int largest = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    largest = std::max(largest, std::abs(a.rgba[i] - b.rgba[i]));
  }
  return largest;
}

TEST(PlotLayers, ACachedPlotLooksLikeOneDrawnStraight) {
  const ViewModel view = paper_view();
  const PlotSpec spec = torque_figure(view);
  Renderer renderer = headless(640, 400);
  const Image straight = plot_frame(renderer, spec, 1.0, false);
  const Image cached = plot_frame(renderer, spec, 1.0, true);
  keep(cached, "plot_cached.png");
  ASSERT_EQ(straight.rgba.size(), cached.rgba.size());
  // The premultiplied texture rounds every layer drawn into it to 8 bits: a few steps apart at most
  // (a wrong blend of its edges is tens of steps off).
  EXPECT_LE(largest_channel_difference(straight, cached), 3);
  // Not vacuous: the series are there.
  EXPECT_GT(count_colour(cached, rgb_of(kBendColour), 12), 150);
}

TEST(PlotLayers, ReusedWhileOnlyTheCursorMovesRedrawnWhenTheDataChange) {
  const ViewModel view = paper_view();
  PlotSpec spec = torque_figure(view);
  Renderer renderer = headless(640, 400);
  const int before = renderer.layers().renders();
  plot_frame(renderer, spec, 1.0, true);
  const int first = renderer.layers().renders();
  EXPECT_GE(first, before + 1);
  // The cursor is drawn over the layer: moving it renders no layer, and it is seen to move.
  const Image at_1 = plot_frame(renderer, spec, 1.0, true);
  const Image at_2 = plot_frame(renderer, spec, 2.0, true);
  EXPECT_EQ(renderer.layers().renders(), first);
  EXPECT_NE(at_1, at_2);
  EXPECT_LE(largest_channel_difference(at_2, plot_frame(renderer, spec, 2.0, false)), 3);
  // New data (a knot dragged): the layer is rendered again and shows it, not the old picture.
  for (double& y : spec.series[0].y) y *= 0.5;
  const int reused = renderer.layers().renders();
  const Image changed = plot_frame(renderer, spec, 2.0, true);
  EXPECT_GT(renderer.layers().renders(), reused);
  EXPECT_GT(largest_channel_difference(changed, at_2), 40);
  EXPECT_LE(largest_channel_difference(changed, plot_frame(renderer, spec, 2.0, false)), 3);
}

TEST(PlotLayers, TwoPlotsUnderOneIdKeepTheirOwnPictures) {
  const ViewModel view = paper_view();
  PlotSpec halved = torque_figure(view);
  for (double& y : halved.series[0].y) y *= 0.5;
  const PlotSpec specs[2] = {torque_figure(view), halved};
  Renderer renderer = headless(640, 400);
  Image images[2][2];  // [cached][frame]
  for (int cached = 0; cached < 2; ++cached) {
    PlotState states[2];
    for (int frame = 0; frame < 2; ++frame) {
      renderer.new_frame();
      ImGui::SetNextWindowPos(ImVec2(0, 0));
      ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
      ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground);
      for (int k = 0; k < 2; ++k) {  // side by side, the same id
        ImGui::SetCursorPos(ImVec2(static_cast<float>(k) * 320.0f, 0.0f));
        draw_plot("same", specs[k], states[k], ImVec2(310.0f, 390.0f), nullptr,
                  cached == 1 ? &renderer.layers() : nullptr);
      }
      ImGui::End();
      renderer.render();
      images[cached][frame] = renderer.read_pixels();
      renderer.end_frame();
    }
  }
  EXPECT_LE(largest_channel_difference(images[0][1], images[1][1]), 3);
}

// [SECTION] Plots of any length

// A best-J history of n iterations falling from 3060 towards 60, with a single-iteration spike
// (×4) every 20011 iterations: what a per-column envelope must keep and a stride would lose.
std::vector<double> long_history(std::size_t n) {
  std::vector<double> history(n);
  for (std::size_t i = 0; i < n; ++i) {
    history[i] = 60.0 + 3000.0 / (1.0 + static_cast<double>(i) / 50.0);
    if (i % 20011 == 5000) history[i] *= 4.0;
  }
  return history;
}

bool is_curve(const Image& image, int x, int y) {
  const std::size_t p = (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) +
                         static_cast<std::size_t>(x)) *
                        4;
  const std::uint32_t rgb = rgb_of(kCostColour);
  const int want[3] = {static_cast<int>(rgb >> 16), static_cast<int>((rgb >> 8) & 0xFF),
                       static_cast<int>(rgb & 0xFF)};
  for (int c = 0; c < 3; ++c) {
    if (std::abs(image.rgba[p + static_cast<std::size_t>(c)] - want[c]) > 60) return false;
  }
  return true;
}

// The convergence figure alone, full screen; the second of two frames, and the state it left.
Image convergence_frame(Renderer& renderer, const PlotSpec& spec, PlotState& state, bool cached) {
  Image image;
  for (int frame = 0; frame < 2; ++frame) {
    renderer.new_frame();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
    ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground);
    draw_plot("convergence", spec, state, ImGui::GetContentRegionAvail(), nullptr,
              cached ? &renderer.layers() : nullptr);
    ImGui::End();
    renderer.render();
    image = renderer.read_pixels();
    renderer.end_frame();
  }
  return image;
}

// Checks the picture column by column against the data: every column of the plot area has curve
// pixels, none lie outside the rows the data of that column and its neighbours span (so no line
// runs back to iteration 0), and a column with a spike reaches the spike's row.
void expect_the_curve_is_the_data(const Image& image, const PlotState& state,
                                  const std::vector<double>& history) {
  const double xr = state.x_max - state.x_min;
  const double yr = state.y_max - state.y_min;
  const float w = state.area_max.x - state.area_min.x;
  const float h = state.area_max.y - state.area_min.y;
  auto px = [&](double x) {
    return state.area_min.x + static_cast<float>((x - state.x_min) / xr) * w;
  };
  auto py = [&](double j) {
    return state.area_max.y - static_cast<float>((std::log10(j) - state.y_min) / yr) * h;
  };
  const int x0 = static_cast<int>(std::ceil(state.area_min.x)) + 1;
  const int x1 = static_cast<int>(std::floor(state.area_max.x)) - 1;
  const int y0 = static_cast<int>(std::ceil(state.area_min.y)) + 1;
  const int y1 = static_cast<int>(std::floor(state.area_max.y)) - 1;
  // Rows the data of each pixel column reach: top (smallest row) and bottom.
  std::vector<float> top(static_cast<std::size_t>(image.width), 1e9f);
  std::vector<float> bottom(static_cast<std::size_t>(image.width), -1e9f);
  std::vector<float> spike(static_cast<std::size_t>(image.width), 1e9f);
  for (std::size_t i = 0; i < history.size(); ++i) {
    const int c = static_cast<int>(std::floor(px(static_cast<double>(i))));
    if (c < 0 || c >= image.width) continue;
    const auto k = static_cast<std::size_t>(c);
    const float row = py(history[i]);
    top[k] = std::min(top[k], row);
    bottom[k] = std::max(bottom[k], row);
    if (i % 20011 == 5000) spike[k] = std::min(spike[k], row);
  }
  // The legend's box sits over the top left corner of the area.
  const float legend_right = state.area_min.x + 100.0f;
  const float legend_bottom = state.area_min.y + 26.0f;
  int columns_without_curve = 0, stray_pixels = 0, spikes_missing = 0, spikes = 0;
  for (int x = x0; x <= x1; ++x) {
    float lo = 1e9f, hi = -1e9f;
    for (int c = std::max(x - 1, 0); c <= std::min(x + 1, image.width - 1); ++c) {
      lo = std::min(lo, top[static_cast<std::size_t>(c)]);
      hi = std::max(hi, bottom[static_cast<std::size_t>(c)]);
    }
    bool any = false;
    for (int y = y0; y <= y1; ++y) {
      if (static_cast<float>(x) < legend_right && static_cast<float>(y) < legend_bottom) continue;
      if (!is_curve(image, x, y)) continue;
      any = true;
      const auto row = static_cast<float>(y);
      if (row < lo - 3.0f || row > hi + 3.0f) ++stray_pixels;
    }
    if (!any) ++columns_without_curve;
    // A spike's tip: curve pixels within a pixel or two of its row, in its column or beside it.
    const float spike_row = spike[static_cast<std::size_t>(x)];
    if (spike_row > 1e8f) continue;
    ++spikes;
    bool tip = false;
    for (int c = x - 1; c <= x + 1; ++c) {
      for (int y = static_cast<int>(std::floor(spike_row - 2.0f));
           y <= static_cast<int>(std::ceil(spike_row + 2.0f)); ++y) {
        tip = tip || (y >= y0 && y <= y1 && is_curve(image, c, y));
      }
    }
    if (!tip) ++spikes_missing;
  }
  EXPECT_EQ(columns_without_curve, 0);
  EXPECT_EQ(stray_pixels, 0);
  EXPECT_GT(spikes, 0);  // not vacuous: spikes are in the picture's columns
  EXPECT_EQ(spikes_missing, 0);
  // The right-hand end: the last column holds the final J's row.
  bool final_j = false;
  const float final_row = py(history.back());
  for (int y = y0; y <= y1; ++y) {
    final_j =
        final_j || (is_curve(image, x1, y) && std::abs(static_cast<float>(y) - final_row) <= 2.5f);
  }
  EXPECT_TRUE(final_j) << "no curve at the final J's height in the last column";
}

TEST(LongPlots, A40000IterationHistoryIsDrawnToTheEnd) {
  // Past 32,768 points one polyline's vertices outran ImGui's 16-bit indices: the curve stopped
  // there and a line ran back to iteration 0.
  const std::vector<double> history = long_history(40000);
  const PlotSpec spec = convergence_figure(paper_view(history));
  Renderer renderer = headless(800, 500);
  PlotState state;
  const Image image = convergence_frame(renderer, spec, state, false);
  keep(image, "convergence_40k.png");
  expect_the_curve_is_the_data(image, state, history);
}

TEST(LongPlots, A400000IterationHistoryIsDrawnStraightAndThroughTheLayerCache) {
  // 400,000 points overflowed the stack inside ImGui's AddPolyline (SIGSEGV).
  const std::vector<double> history = long_history(400000);
  const PlotSpec spec = convergence_figure(paper_view(history));
  Renderer renderer = headless(800, 500);
  PlotState straight_state;
  const Image straight = convergence_frame(renderer, spec, straight_state, false);
  keep(straight, "convergence_400k.png");
  expect_the_curve_is_the_data(straight, straight_state, history);
  PlotState cached_state;
  const Image cached = convergence_frame(renderer, spec, cached_state, true);
  EXPECT_LE(largest_channel_difference(straight, cached), 3);
  // Unchanged data: the next frames reuse the layer.
  const int renders = renderer.layers().renders();
  convergence_frame(renderer, spec, cached_state, true);
  EXPECT_EQ(renderer.layers().renders(), renders);
}

TEST(LongPlots, ALongTrajectoryWithMarkersDrawsABoundedPicture) {
  // A dopri5 trajectory can bring hundreds of thousands of samples to Figs. 2-5, and a series
  // with markers drew two circles per sample (over 10^8 vertices here).
  PlotSpec spec;
  spec.title = "long";
  spec.y_format = ValueFormat::kAngle;
  spec.angle_unit = AngleUnit::kDegrees;
  PlotSeries s;
  s.label = "ψ";
  s.colour = kBendColour;
  s.markers = true;
  const std::size_t n = 400000;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 2.5 * static_cast<double>(i) / static_cast<double>(n - 1);
    s.x.push_back(t);
    s.y.push_back(std::sin(7.0 * t) + (i % 9973 == 0 ? 1.5 : 0.0));
  }
  spec.series.push_back(std::move(s));
  Renderer renderer = headless(800, 500);
  PlotState state;
  int vertices = 0;
  for (int frame = 0; frame < 2; ++frame) {
    renderer.new_frame();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
    ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground);
    draw_plot("long", spec, state, ImGui::GetContentRegionAvail());
    ImGui::End();
    renderer.render();
    vertices = ImGui::GetDrawData()->TotalVtxCount;
    renderer.end_frame();
  }
  // At most four samples per column of an 800-pixel plot, some 35 vertices for a sample's two
  // circles and line (98k here): far under a million, and at least a sample per column.
  EXPECT_LT(vertices, 1000000);
  EXPECT_GT(vertices, 700 * 30);
}

TEST(LongPlots, EveryViewOfA400000IterationSessionRenders) {
  const ViewModel view = paper_view(long_history(400000));
  Renderer renderer = headless(640, 400);
  for (View which : {View::kDashboard, View::kConvergence}) {
    SnapshotOptions options;
    options.view = which;
    const Image image = render_snapshot(renderer, view, options);
    EXPECT_GT(count_colour(image, rgb_of(kCostColour), 12), 100) << to_string(which);
  }
}

// The heading's description is cut to its room in one pass: cutting a character at a time and
// measuring again took 17 s a frame for a 50 KB description; a 4 MB one here is measured once.
TEST(FitText, CutsAtACharacterBoundaryToTheRoomAndStopsAtTheFirstLineBreak) {
  Renderer renderer = headless(320, 200);
  renderer.new_frame();
  EXPECT_EQ(fit_text("short", 1000.0f), "short");
  std::string long_text;
  for (int i = 0; i < 1 << 20; ++i) long_text += i % 2 == 0 ? "é" : "x";  // 2- and 1-byte
  long_text += "\nsecond line";
  const std::string cut = fit_text(long_text, 200.0f);
  const std::string ellipsis = "…";
  ASSERT_GT(cut.size(), ellipsis.size());
  EXPECT_EQ(cut.substr(cut.size() - ellipsis.size()), ellipsis);
  const std::string kept = cut.substr(0, cut.size() - ellipsis.size());
  EXPECT_EQ(long_text.compare(0, kept.size(), kept), 0);  // a prefix of the text
  EXPECT_NE(static_cast<unsigned char>(long_text[kept.size()]) & 0xC0, 0x80);  // at a boundary
  EXPECT_LE(ImGui::CalcTextSize(cut.c_str()).x, 200.0f);
  // Not cut short: one more character would not have fitted.
  const std::size_t next = kept.size() + (long_text[kept.size()] == 'x' ? 1 : 2);
  EXPECT_GT(ImGui::CalcTextSize((long_text.substr(0, next) + ellipsis).c_str()).x, 200.0f);
  // A first line that fits is shown whole, and the "…" says that more follows.
  EXPECT_EQ(fit_text("first\nsecond", 1000.0f), "first…");
  renderer.render();
  renderer.end_frame();
}

// A number in a narrow cell shows the digits that fit (issue 12, defect 8: knot cells showed 9–10
// digits cut off): the longest such text, close to the value; the whole value where it fits.
TEST(FitText, ANumberKeepsTheDigitsThatFit) {
  Renderer renderer = headless(320, 200);
  renderer.new_frame();
  const double v = -1.2345678901234567;
  EXPECT_EQ(fit_number(v, 1000.0f), "-1.2345678901234567");
  EXPECT_EQ(fit_number(150.0, 1000.0f), "150");
  const float room = ImGui::CalcTextSize("-1.23456").x + 1.0f;
  const std::string cut = fit_number(v, room);
  EXPECT_LE(ImGui::CalcTextSize(cut.c_str()).x, room);
  EXPECT_EQ(cut, "-1.23457");  // the longest %g that fits, rounded
  EXPECT_NEAR(std::strtod(cut.c_str(), nullptr), v, 1e-5);
  renderer.render();
  renderer.end_frame();
}

// Issue 12, defect 11: the 3D view pans with the right button (the scene follows the mouse in the
// view plane) and turns with the left; it could only turn and zoom.
TEST(RobotView, RightDragPansInTheViewPlaneAndLeftDragTurns) {
  const ViewModel view = paper_view();
  Renderer renderer = headless(640, 400);
  DashboardState state;
  state.interactive = true;
  const auto frame = [&](ImVec2 mouse, int button, bool down) {
    test::reach(renderer.input(), mouse, down ? button : -1);
    do {
      renderer.new_frame();
      ImGui::SetNextWindowPos(ImVec2(0, 0));
      ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
      ImGui::Begin("view", nullptr, ImGuiWindowFlags_NoDecoration);
      draw_view(renderer, view, state, View::kRobot, ImGui::GetContentRegionAvail());
      ImGui::End();
      renderer.render();
      renderer.end_frame();
    } while (!renderer.input().empty());
  };
  const auto drag = [&](int button) {
    frame(ImVec2(300, 250), button, false);
    frame(ImVec2(300, 250), button, true);
    frame(ImVec2(312, 250), button, true);
    frame(ImVec2(340, 230), button, true);
    frame(ImVec2(340, 230), button, false);
  };
  const Camera before = state.camera;
  drag(1);
  const Eigen::Vector3d moved = state.camera.target - before.target;
  const Eigen::Vector3d forward(std::cos(before.pitch) * std::cos(before.yaw),
                                std::cos(before.pitch) * std::sin(before.yaw),
                                std::sin(before.pitch));
  const Eigen::Vector3d right(-std::sin(before.yaw), std::cos(before.yaw), 0.0);
  EXPECT_GT(moved.norm(), 0.1);
  EXPECT_NEAR(moved.dot(forward), 0.0, 1e-9 * moved.norm());  // in the view plane
  EXPECT_LT(moved.dot(right), 0.0);  // the mouse went right: the scene followed it
  EXPECT_LT(moved.z(), 0.0);         // and up: the target went down
  EXPECT_EQ(state.camera.yaw, before.yaw);
  EXPECT_EQ(state.camera.distance, before.distance);
  const Eigen::Vector3d panned = state.camera.target;
  drag(0);
  EXPECT_NE(state.camera.yaw, before.yaw);
  EXPECT_EQ(state.camera.target, panned);
}

TEST(Snapshot, DashboardAtFullSize) {
  const ViewModel view = paper_view({3000.0, 900.0, 400.0, 120.0, 80.0, 70.0});
  SnapshotOptions options;
  const Image image = render_snapshot(view, options);
  keep(image, "dashboard.png");
  EXPECT_EQ(image.width, 1280);
  EXPECT_EQ(image.height, 800);
  // All four figures' first series and the 3D view's bodies are on the page.
  for (ImU32 colour : {kBendColour, kFrontColour, kRearColour, kEulerColours[1]}) {
    EXPECT_GT(count_colour(image, rgb_of(colour), 12), 100) << std::hex << rgb_of(colour);
  }
  options.state.ghosts = 5;
  options.view = View::kRobot;
  keep(render_snapshot(view, options), "ghosts.png");
}

TEST(Snapshot, AMotionThatLeavesTheDomainStillRenders) {
  // Huge torques straighten the robot (ψ → π) early: the motion stops there, and the figures and
  // the 3D view show what exists up to the violation instead of failing.
  const ViewModel view =
      make_view_model(test::paper_problem(), Eigen::VectorXd::Constant(12, 60.0), {}, "infeasible");
  ASSERT_FALSE(view.evaluation.feasible());
  EXPECT_LT(view.end_time(), view.duration());
  EXPECT_FALSE(landed(view));
  EXPECT_DOUBLE_EQ(view.time.back(), view.end_time());
  SnapshotOptions options;
  options.width = 640;
  options.height = 400;
  options.state.time = view.duration();  // beyond the end of the motion: clamped
  const Image image = render_snapshot(view, options);
  EXPECT_EQ(image.width, 640);
  EXPECT_GT(count_colour(image, rgb_of(kFrontColour), 12), 20);
}

TEST(Png, WritesAtomicallyAndReportsBadPaths) {
  Image image;
  image.width = 16;
  image.height = 16;
  image.rgba.assign(16 * 16 * 4, 200);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "felis_png_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "a.png";
  write_png(file, image);
  EXPECT_TRUE(std::filesystem::exists(file));
  const std::vector<std::uint8_t> png = encode_png(image);
  EXPECT_EQ(std::filesystem::file_size(file), png.size());
  EXPECT_EQ(png[1], 'P');
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().rfind(".a.png", 0), std::string::npos);
  }
  EXPECT_THROW(write_png(dir / "missing" / "b.png", image), std::runtime_error);
  EXPECT_THROW(encode_png(Image{}), std::runtime_error);
  std::filesystem::remove_all(dir);
}

// What a PNG with a session decodes to: stb_image's pixels (RGBA), for comparison with the Image.
std::vector<std::uint8_t> decoded_pixels(const std::string& png, int& width, int& height) {
  int channels = 0;
  stbi_uc* pixels =
      stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(png.data()),
                            static_cast<int>(png.size()), &width, &height, &channels, 4);
  if (pixels == nullptr) return {};
  std::vector<std::uint8_t> out(pixels, pixels + static_cast<std::size_t>(width) * height * 4);
  stbi_image_free(pixels);
  return out;
}

std::string read_png(const std::filesystem::path& path) {
  return io::read_file(path, io::kMaxSessionBytes, "a picture").text;
}

std::string as_text(const std::vector<std::uint8_t>& bytes) {
  return {bytes.begin(), bytes.end()};
}

// Issue 12: a PNG carries its session; the UI passes the text through without knowing JSON.
TEST(Png, CarriesItsSessionAndTheSamePixels) {
  const ViewModel view = paper_view();
  SnapshotOptions options;
  options.width = 320;
  options.height = 200;
  const Image image = render_snapshot(view, options);
  std::string session = "{\n  \"format\": \"felis-session\",\n  \"description\": \"π/2\"\n}\n";
  session += std::string(100000, ' ');  // larger than one inflate step
  const std::string plain = as_text(encode_png(image));
  const std::string png = as_text(encode_png(image, session));
  EXPECT_GT(png.size(), plain.size());
  EXPECT_EQ(io::find_png_text(png, io::kSessionPngKeyword, io::kMaxSessionBytes, "a.png"), session);
  EXPECT_EQ(io::find_png_text(plain, io::kSessionPngKeyword, io::kMaxSessionBytes, "a.png"),
            std::nullopt);
  for (const std::string* bytes : {&plain, &png}) {
    int width = 0;
    int height = 0;
    EXPECT_EQ(decoded_pixels(*bytes, width, height), image.rgba);
    EXPECT_EQ(width, 320);
    EXPECT_EQ(height, 200);
  }
  // write_png writes those bytes through the safe writer.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "felis_png_session";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_png(dir / "a.png", image, {}, session);
  EXPECT_EQ(read_png(dir / "a.png"), png);
  write_png(dir / "b.png", image);
  EXPECT_EQ(read_png(dir / "b.png"), plain);

  // Each frame of an animation carries it too.
  Renderer renderer = headless(160, 120);
  AnimationOptions animation;
  animation.fps = 2.0;
  animation.snapshot.view = View::kRobot;
  animation.session = session;
  ASSERT_EQ(write_animation(renderer, view, animation, dir / "frames"), 6);
  for (const char* frame : {"frame_00000.png", "frame_00005.png"}) {
    EXPECT_EQ(io::find_png_text(read_png(dir / "frames" / frame), io::kSessionPngKeyword,
                                io::kMaxSessionBytes, frame),
              session)
        << frame;
  }
  std::filesystem::remove_all(dir);
}

TEST(Animation, WritesOneFramePerStepBothEndsIncluded) {
  EXPECT_EQ(animation_frame_count(2.5, 2.0), 6);
  EXPECT_EQ(animation_frame_count(2.5, 25.0), 63);
  EXPECT_THROW(animation_frame_count(2.5, 0.0), std::invalid_argument);
  EXPECT_THROW(animation_frame_count(2.5, -3.0), std::invalid_argument);
  // At most kMaxAnimationFrames: T = 1000 s at 240 fps planned 240,001 frames.
  EXPECT_EQ(animation_frame_count(9999.0, 1.0), kMaxAnimationFrames);
  EXPECT_THROW(animation_frame_count(10000.0, 1.0), std::invalid_argument);
  try {
    (void)animation_frame_count(1000.0, 240.0);
    ADD_FAILURE() << "240001 frames accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "1000 s of motion at 240 fps is 240001 frames, more than the limit of 10000");
  }
  EXPECT_EQ(animation_format("a.gif"), AnimationFormat::kGif);
  EXPECT_EQ(animation_format("a.mp4"), AnimationFormat::kMp4);
  EXPECT_EQ(animation_format("frames"), AnimationFormat::kFrames);

  const ViewModel view = paper_view();
  Renderer renderer = headless(160, 120);
  AnimationOptions options;
  options.fps = 2.0;
  options.snapshot.view = View::kRobot;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "felis_anim_test";
  std::filesystem::remove_all(dir);
  int calls = 0;
  EXPECT_EQ(write_animation(renderer, view, options, dir, {},
                            [&](int, int) {
                              ++calls;
                              return true;
                            }),
            6);
  EXPECT_EQ(calls, 6);
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_00000.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_00005.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "frame_00006.png"));
  std::filesystem::remove_all(dir);
}

TEST(Backend, ParsesNamesAndRejectsBadSizes) {
  EXPECT_EQ(parse_backend("headless"), BackendKind::kHeadless);
  EXPECT_EQ(parse_backend("window"), BackendKind::kWindow);
  EXPECT_EQ(parse_backend("auto"), BackendKind::kAuto);
  EXPECT_THROW(parse_backend("gpu"), std::invalid_argument);
  BackendRequest request;
  request.kind = BackendKind::kHeadless;
  request.width = 4;
  EXPECT_THROW(create_backend(request), std::invalid_argument);
  request.width = 64;
  request.height = 64;
  const BackendChoice choice = create_backend(request);
  EXPECT_TRUE(choice.backend->is_headless());
  EXPECT_EQ(choice.backend->width(), 64);
  EXPECT_NE(choice.reason.find("headless"), std::string::npos);
}

TEST(Backend, AutoWithoutADisplayChoosesHeadlessAndSaysWhy) {
  const char* display = std::getenv("DISPLAY");
  const std::string saved = display != nullptr ? display : "";
  unsetenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  const std::string saved_wayland = wayland != nullptr ? wayland : "";
  unsetenv("WAYLAND_DISPLAY");
  BackendRequest request;
  request.width = 64;
  request.height = 64;
  const BackendChoice choice = create_backend(request);
  EXPECT_TRUE(choice.backend->is_headless());
  EXPECT_NE(choice.reason.find("no DISPLAY"), std::string::npos) << choice.reason;
  if (display != nullptr) setenv("DISPLAY", saved.c_str(), 1);
  if (wayland != nullptr) setenv("WAYLAND_DISPLAY", saved_wayland.c_str(), 1);
}

TEST(ViewModel, InterpolationMatchesTheSamplesAndLanding) {
  const ViewModel view = paper_view();
  ASSERT_EQ(view.trajectory.time.size(), 51u);
  for (std::size_t i = 0; i < view.trajectory.time.size(); i += 7) {
    const State x = state_at(view, view.trajectory.time[i]);
    EXPECT_LT((x - view.trajectory.states[i]).norm(), 1e-12);
  }
  // Between samples, Hermite interpolation agrees with a finer simulation to well below a pixel.
  ProblemSettings fine;
  fine.dt = 0.005;
  const FlipProblem fine_problem(ModelParams{}, fine,
                                 std::make_shared<CubicSplineBasis>(2.5, 5, true));
  const Trajectory reference = fine_problem.simulate(paper_printed_optimum());
  const State mid = state_at(view, reference.time[55]);  // t = 0.275 s, between RK4 samples
  EXPECT_LT((mid - reference.states[55]).norm(), 2e-3);
  // χ2(T) = 3.038 on this replay, near π; but it has not landed as the cost counts it (MODEL.md,
  // inconsistency 2): θ1 is 1.21 short of −2π and the rates are off, φ̇1 most (−2.21).
  EXPECT_NEAR(view.evaluation.final_state[kEuler2], 3.038, 1e-3);
  EXPECT_FALSE(landed(view));
  EXPECT_EQ(landing(view.evaluation).worst, kMeanTwistRate);
  EXPECT_NEAR(landing(view.evaluation).worst_error, -2.211, 1e-3);
  // Zero torques do not land either.
  const ViewModel idle = make_view_model(test::paper_problem(), Eigen::VectorXd::Zero(12));
  EXPECT_FALSE(landed(idle));
  // Knots of Fig. 2: N + 1 with the fixed zero ends.
  ASSERT_EQ(view.knot_times.size(), 6u);
  EXPECT_EQ(view.knot_values[0].front(), 0.0);
  EXPECT_DOUBLE_EQ(view.knot_values[0][3], 6.3784);
}

TEST(Views, NamesRoundTripAndBadNamesAreRejected) {
  for (const char* name :
       {"dashboard", "robot", "torques", "angles", "euler", "rates", "convergence"}) {
    EXPECT_STREQ(to_string(parse_view(name)), name);
  }
  EXPECT_THROW(parse_view("fig2"), std::invalid_argument);
  EXPECT_THROW(parse_camera_preset("below"), std::invalid_argument);
  EXPECT_EQ(parse_camera_preset("side"), CameraPreset::kSide);
}

// Issue 12, defect 11: the world axes stood in the scene and drew over the robot whenever it
// passed them. They are a gizmo in the view's bottom-right corner now: a camera looking straight at
// where they stood sees no axis, and the corner shows the gizmo's red and green arms.
TEST(RobotView, TheWorldAxesAreACornerGizmoNotPartOfTheScene) {
  const ViewModel view = test::paper_view();
  SnapshotOptions options;
  options.width = 480;
  options.height = 360;
  options.view = View::kRobot;
  options.state.camera.target = Eigen::Vector3d(-8.0, 4.0, -6.5);  // where the axes stood
  options.state.camera.distance = 14.0;
  const Image image = render_snapshot(view, options);
  test::keep(image, "axes-gizmo.png");
  // Saturated red (x) and green (y): the axes' colours, found nowhere on the robot or the ground.
  const auto count = [&](int x0, int y0, int x1, int y1, bool red) {
    int n = 0;
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const std::uint8_t* p = &image.rgba[(static_cast<std::size_t>(y) * image.width + x) * 4];
        n += red ? (p[0] > 170 && p[1] < 90 && p[2] < 90) : (p[1] > 120 && p[0] < 90 && p[2] < 110);
      }
    }
    return n;
  };
  const int w = image.width, h = image.height;
  const int corner = 90;  // the gizmo's square
  EXPECT_EQ(count(0, 0, w - corner, h, true) + count(0, 0, w, h - corner, true), 0);
  EXPECT_EQ(count(0, 0, w - corner, h, false) + count(0, 0, w, h - corner, false), 0);
  EXPECT_GT(count(w - corner, h - corner, w, h, true), 10);
  EXPECT_GT(count(w - corner, h - corner, w, h, false), 10);
}

}  // namespace
}  // namespace felis::ui
