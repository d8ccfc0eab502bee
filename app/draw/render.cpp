// `felis render`'s body, in the draw library: a session's result drawn headless (or in a window) to
// a PNG — the dashboard, the 3D robot or one of the paper's figures — or animated to PNG frames, a
// GIF or an MP4. Every PNG carries the session it shows (felis/ui/snapshot.hpp), so it opens again
// as that session. Its options are registered by commands/render.cpp.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "cli_support.hpp"
#include "draw/commands.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/session.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"

namespace felis::app::draw {

namespace {

// The most RGBA frame bytes a GIF may make ffmpeg hold (its palette is computed from all frames):
// 2 GB are 488 frames of 1280x800.
constexpr double kMaxGifFrameBytes = 2e9;

std::pair<int, int> parse_size(const std::string& text) {
  const std::size_t x = text.find('x');
  int w = 0;
  int h = 0;
  const char* end = text.data() + text.size();
  const bool ok = x != std::string::npos &&
                  std::from_chars(text.data(), text.data() + x, w).ptr == text.data() + x &&
                  std::from_chars(text.data() + x + 1, end, h).ptr == end;
  if (!ok || w < 16 || h < 16 || w > 8192 || h > 8192) {
    throw SessionError("--size", "",
                       "expected WIDTHxHEIGHT with each side 16…8192 pixels, got '" + text + "'");
  }
  return {w, h};
}

// View settings stored in the session's free-form "ui" object (the workbench writes them).
void apply_session_ui(const Session& session, const std::string& source,
                      ui::DashboardState& state) {
  const Json ui = session_ui(session);
  if (!ui.is_object()) return;
  try {
    if (ui.contains("angles")) {
      const std::string unit = ui.at("angles").get<std::string>();
      if (unit != "radians" && unit != "degrees") throw std::invalid_argument(unit);
      state.angle_unit = unit == "degrees" ? ui::AngleUnit::kDegrees : ui::AngleUnit::kRadians;
    }
  } catch (const std::exception&) {
    throw SessionError(source, "/ui/angles", "must be \"radians\" or \"degrees\"");
  }
  try {
    if (ui.contains("camera")) {
      state.camera = ui::camera_preset(ui::parse_camera_preset(ui.at("camera").get<std::string>()));
    }
  } catch (const std::exception&) {
    throw SessionError(source, "/ui/camera", "must be three-quarter, side, front, top or strip");
  }
}

}  // namespace

void run_render(const RenderOptions& options, Context& context) {
  Session session = load_session(options.session_path);
  apply_settings(session, options.settings, true);  // rendering writes no session file
  // The PNG carries the session it shows: as loaded, with --set applied (--time, --view, --camera
  // and --angles choose this picture only and leave its "ui" object as it was).
  const std::string session_text = dump_session(session);
  const auto [width, height] = parse_size(options.size);

  ui::SnapshotOptions snapshot;
  snapshot.width = width;
  snapshot.height = height;
  try {
    snapshot.view = ui::parse_view(options.view);
  } catch (const std::invalid_argument& e) {
    throw SessionError("--view", "", e.what());
  }
  apply_session_ui(session, options.session_path, snapshot.state);
  if (!options.angles.empty()) {
    snapshot.state.angle_unit =
        options.angles == "degrees" ? ui::AngleUnit::kDegrees : ui::AngleUnit::kRadians;
  }
  if (!options.camera.empty()) {
    snapshot.state.camera = ui::camera_preset(ui::parse_camera_preset(options.camera));
  }
  const double duration = session.problem.duration;
  if (options.time) {
    if (!(*options.time >= 0.0 && *options.time <= duration)) {
      throw SessionError(
          "--time", "",
          format("must be within [0, T] = [0, %g] s, got %g", duration, *options.time));
    }
    snapshot.state.time = *options.time;
  }
  if (options.ghosts == 1 || options.ghosts < 0 || options.ghosts > 24) {
    throw SessionError("--ghosts", "",
                       format("must be 0 (off) or 2…24 poses, got %d", options.ghosts));
  }
  snapshot.state.ghosts = options.ghosts;

  const std::filesystem::path out = options.output;
  const io::Inputs inputs = inputs_of({options.session_path});
  const ui::AnimationFormat format_kind = ui::animation_format(out);
  if (options.animate) {
    if (!(options.fps > 0.0 && options.fps <= 240.0)) {
      throw SessionError("--fps", "", format("must be in (0, 240], got %g", options.fps));
    }
    // The animation's size is checked before anything is simulated, rendered or written; T bounds
    // the motion's end (a motion leaving the domain ends sooner).
    int planned = 0;  // frames of a motion that lasts until T
    try {
      planned = ui::animation_frame_count(duration, options.fps);
    } catch (const std::invalid_argument& e) {
      throw SessionError("--fps", "", std::string(e.what()) + " (lower --fps or problem.T)");
    }
    // ffmpeg's palettegen keeps every RGBA frame of a GIF until the last one has arrived.
    const double gif_bytes = 4.0 * width * height * planned;
    if (format_kind == ui::AnimationFormat::kGif && gif_bytes > kMaxGifFrameBytes) {
      throw SessionError(
          out.string(), "",
          format("a GIF of %d frames of %dx%d holds %.1f GB of frames in ffmpeg, more than the "
                 "limit of %.0f GB: write an MP4, or lower --fps or --size",
                 planned, width, height, gif_bytes / 1e9, kMaxGifFrameBytes / 1e9));
    }
    ui::check_animation_output(out, inputs);
    if (format_kind != ui::AnimationFormat::kFrames && ui::find_ffmpeg().empty()) {
      throw SessionError(out.string(), "",
                         "a GIF or MP4 needs ffmpeg, which is not on PATH: install it (Debian "
                         "package ffmpeg), or give a directory to -o for PNG frames");
    }
  } else {
    if (out.extension() != ".png" && out.extension() != ".PNG") {
      throw SessionError(out.string(), "",
                         "the output of a snapshot is a .png file (use --animate for a GIF, an "
                         "MP4 or a folder of frames)");
    }
    check_writable(out, inputs);
  }

  const FlipProblem problem = make_problem(session);
  std::vector<double> history;
  if (session.result) history = session.result->history;
  ui::ViewModel view = ui::make_view_model(
      problem, decision_vector(session), std::move(history),
      std::filesystem::path(options.session_path).filename().string(), session.description);
  if (is_table_one(session)) view.reference_cost = kPaperCost;
  if (session.result) {
    if (session.result->run_best && !session.result->run_best->at_controls) {
      view.run_best_cost = session.result->run_best->cost;
    }
    view.polish_history = polish_cost_history(method_state(session, options.session_path),
                                              session.optimizer.polish.algorithm);
    // Drawn as its own phase: the PSO's curve is the swarm's (result.history ends with the
    // polished J).
    if (!view.polish_history.empty() && session.result->swarm) {
      view.cost_history = session.result->swarm->history;
      view.convergence_cache.reset();
    }
  }

  ui::RendererOptions renderer_options;
  try {
    renderer_options.backend.kind = ui::parse_backend(options.backend);
  } catch (const std::invalid_argument& e) {
    throw SessionError("--backend", "", e.what());
  }
  renderer_options.backend.width = width;
  renderer_options.backend.height = height;
  renderer_options.backend.title = "felis render " + options.session_path;
  // The dashboard is laid out for 1280×800 at 15 px; other sizes scale the text with the picture's
  // area. A single view has room to spare, so its text stays readable (≥ 13 px) when small.
  const float smallest = snapshot.view == ui::View::kDashboard ? 9.0f : 13.0f;
  renderer_options.font_size = std::clamp(
      15.0f *
          std::sqrt(static_cast<float>(width) * static_cast<float>(height) / (1280.0f * 800.0f)),
      smallest, 36.0f);
  std::unique_ptr<ui::Renderer> renderer;
  try {
    renderer = std::make_unique<ui::Renderer>(renderer_options);
  } catch (const std::runtime_error& e) {
    throw SessionError("--backend " + options.backend, "", e.what());
  }
  *context.err << "felis render: backend " << renderer->backend_reason() << '\n';
  if (session.result && session.result->stale_on_load) {
    *context.err << "felis render: " << options.session_path << ": "
                 << stale_result_text(*session.result->stale_on_load, *session.result)
                 << " — the picture shows the recomputed numbers\n";
  }
  if (renderer->fonts().fallback) {
    *context.err << "felis render: " << ui::kDefaultFontPath
                 << " is missing (package fonts-dejavu-core): using ImGui's built-in font, "
                    "without Greek letters\n";
  }
  if (renderer->backend().width() != width || renderer->backend().height() != height) {
    throw SessionError(
        "--size", "",
        format("the window's framebuffer is %dx%d, not %dx%d: use --backend headless",
               renderer->backend().width(), renderer->backend().height(), width, height));
  }

  if (!options.animate) {
    ui::write_png(out, ui::render_snapshot(*renderer, view, snapshot), inputs, session_text);
    *context.out << format("wrote %s (%dx%d, %s view)\n", out.c_str(), width, height,
                           ui::to_string(snapshot.view));
    return;
  }
  ui::AnimationOptions animation;
  animation.fps = options.fps;
  animation.snapshot = snapshot;
  animation.session = session_text;  // in each PNG frame
  const int total = ui::animation_frame_count(view.end_time(), options.fps);
  int last_decile = -1;
  // Ctrl-C or SIGTERM stops between frames: the temporary file or folder is removed, ffmpeg ends
  // with us, and nothing is written.
  const InterruptGuard interrupt;
  const int frames =
      ui::write_animation(*renderer, view, animation, out, inputs, [&](int done, int n) {
        const int decile = done * 10 / n;
        if (decile != last_decile) {
          *context.err << format("\rfelis render: frame %d/%d", done, n)
                       << (context.err_is_terminal ? "" : "\n") << std::flush;
          last_decile = decile;
        }
        return !interrupt.requested();
      });
  if (context.err_is_terminal) *context.err << '\n';
  if (interrupt.requested()) {
    *context.err << format("felis render: interrupted after %d of %d frames; nothing written\n",
                           frames, total);
    context.exit_code = interrupt.exit_code();
    return;
  }
  *context.out << format("wrote %s (%d frames of %d at %g fps, %dx%d, %s view)\n", out.c_str(),
                         frames, total, options.fps, width, height, ui::to_string(snapshot.view));
}

}  // namespace felis::app::draw
