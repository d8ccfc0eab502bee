// Headless output: a view of a result rendered to an RGBA image, PNG files written atomically, a
// figure alone as PNG, and animations (PNG frames, or GIF/MP4 through ffmpeg).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "felis/io/files.hpp"

#include "felis/ui/backend.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/ui/plot_spec.hpp"
#include "felis/ui/view_model.hpp"

namespace felis::ui {

class Renderer;

struct SnapshotOptions {
  int width = 1280;  // used when the snapshot makes its own renderer
  int height = 800;
  View view = View::kDashboard;
  DashboardState state;
};

// Builds one ImGui frame: a borderless full-screen window holding the view.
void draw_frame(Renderer& renderer, const ViewModel& view, View which, DashboardState& state);

// Renders two frames (auto-sized ImGui items settle on the second) at the renderer's size and
// returns the second: a pure function of (view model, options) for a non-interactive renderer.
Image render_snapshot(Renderer& renderer, const ViewModel& view, const SnapshotOptions& options);
// The same with a headless renderer of options.width × options.height made for the call.
Image render_snapshot(const ViewModel& view, const SnapshotOptions& options);

// PNG bytes of an image (stb_image_write), and a PNG written through the one safe writer
// (felis/io/files.hpp: never over a link, a device, a folder or one of `inputs`; a SessionError
// naming the path on failure). A non-empty `session` (a session's JSON, as saving it writes it) is
// carried in the PNG's "felis-session" iTXt chunk (felis/io/png_text.hpp), compressed, so the
// picture opens as that session; the pixels are the same either way.
std::vector<std::uint8_t> encode_png(const Image& image, std::string_view session = {});
void write_png(const std::filesystem::path& path, const Image& image, const io::Inputs& inputs = {},
               std::string_view session = {});

// A figure alone — one plot filling a 900×520 frame, drawn by the plot widget on a headless
// renderer made for the call — written as write_png writes a picture (carrying `session` when it
// is not empty). A study's figures are written this way.
inline constexpr int kPlotPngWidth = 900;
inline constexpr int kPlotPngHeight = 520;
void write_plot_png(const std::filesystem::path& path, const PlotSpec& spec,
                    const io::Inputs& inputs = {}, std::string_view session = {});

enum class AnimationFormat { kFrames, kGif, kMp4 };
// .gif and .mp4 by extension; anything else is a directory of PNG frames.
AnimationFormat animation_format(const std::filesystem::path& out);
// ffmpeg's path from PATH, or empty.
std::string find_ffmpeg();

struct AnimationOptions {
  double fps = 25.0;  // frames per second of motion time (the motion is played in real time)
  SnapshotOptions snapshot;
  // The session each PNG frame carries (as in write_png; empty: none). A GIF or MP4 carries none.
  std::string session;
};

// The most frames an animation may have: 10,000 frames are 400 s of motion at 25 fps, and hours of
// rendering or gigabytes of PNG frames beyond that.
inline constexpr int kMaxAnimationFrames = 10'000;

// Number of frames for a motion of `duration` seconds: one every 1/fps s, both ends included.
// Throws std::invalid_argument when fps is outside (0, 1000] or the count exceeds
// kMaxAnimationFrames (the message names the limit).
int animation_frame_count(double duration, double fps);

// Checks, before anything is rendered, that write_animation could write `out` (felis/io/files.hpp's
// rules for a file or a frame folder). Throws SessionError.
void check_animation_output(const std::filesystem::path& out, const io::Inputs& inputs = {});

// Renders the motion from t = 0 to its end and writes it: frame_00000.png … into a folder that
// replaces `out` whole (which must be absent, empty or hold only an earlier run's frames), or
// raw frames piped to ffmpeg for a GIF or MP4 written through the safe writer (never over one of
// `inputs`). Failures are SessionErrors naming `out` (ffmpeg missing, its exit status); nothing
// is left at `out` then. progress(k, n) is called after each frame; when it returns false the
// animation stops, nothing is written, and the frames done so far are returned. Returns the
// number of frames.
int write_animation(Renderer& renderer, const ViewModel& view, const AnimationOptions& options,
                    const std::filesystem::path& out, const io::Inputs& inputs = {},
                    const std::function<bool(int, int)>& progress = {});

}  // namespace felis::ui
