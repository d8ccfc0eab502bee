// Headless rendering tests that look at what was drawn: size, the robot turning over, the torque
// plot's colours, reproducible bytes, animation frames, and the view model behind the pictures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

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
  EXPECT_EQ(write_animation(renderer, view, options, dir, [&](int, int) { ++calls; }), 6);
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
  // χ2(T) = 3.038 on this replay: within the landing tolerance of π; zero torques do not land.
  EXPECT_NEAR(view.evaluation.final_state[kEuler2], 3.038, 1e-3);
  EXPECT_TRUE(landed(view));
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

}  // namespace
}  // namespace felis::ui
