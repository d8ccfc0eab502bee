// The application's rendering context: one backend, one ImGui context with Felis's fonts, the GL
// function table and the 3D scene renderer. main (or a test) owns exactly one; nothing is global.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "felis/ui/backend.hpp"
#include "felis/ui/input.hpp"

#include <imgui.h>

struct ImGuiContext;
struct ImGuiIO;
struct ImFont;

namespace felis::ui {

struct GlApi;
class SceneRenderer;
class LayerCache;
class LayerTextures;

inline constexpr const char* kDefaultFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct RendererOptions {
  BackendRequest backend;
  // A person's window: its keyboard, pointer and focus feed the input queue (input()), frames run
  // on real time, and the text cursor does not blink (a window that rests draws no frames for it).
  // Off, frames advance a fixed 1/60 s and input comes only from what others push into the queue
  // (a script, a test), so a frame is a pure function of its input: snapshots are reproducible
  // and the window frame matches the headless one.
  bool interactive = false;
  // Frames on real time without a window's input (`felis serve`: a page's double clicks, key
  // repeat and the animation's speed are a person's).
  bool real_time = false;
  bool cursor_blink = true;
  std::string font_path = kDefaultFontPath;  // falls back to ImGui's built-in font when missing
  float font_size = 15.0f;                   // [px]
  // Multisampling of the 3D view: 4 for pictures; 0 halves the cost of a frame on llvmpipe.
  int msaa_samples = 4;
  // The frame is cleared to this colour and full-screen views draw no window background over it
  // (a full-screen blend is a large share of a frame on llvmpipe).
  std::array<float, 3> background = {1.0f, 1.0f, 1.0f};
};

struct Fonts {
  ImFont* body = nullptr;
  ImFont* heading = nullptr;
  bool fallback = false;  // true when the TTF was missing and ImGui's default font is used
};

class Renderer {
 public:
  explicit Renderer(const RendererOptions& options);  // throws std::runtime_error
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  [[nodiscard]] RenderBackend& backend() { return *backend_; }
  [[nodiscard]] const std::string& backend_reason() const { return backend_reason_; }
  [[nodiscard]] SceneRenderer& scene() { return *scene_; }
  [[nodiscard]] const Fonts& fonts() const { return fonts_; }
  [[nodiscard]] const GlApi& gl() const { return *gl_; }
  // The colour frames are cleared to from the next render() on.
  void set_background(const std::array<float, 3>& rgb) { background_ = rgb; }
  // The UI scale from the next frame on: fonts rasterised at font_size × scale and ImGui's style
  // (padding, spacing, rounding) scaled; 1 is the default. Callers scale their own sizes by
  // scale().
  void set_scale(float scale);
  [[nodiscard]] float scale() const { return requested_scale_; }
  // Where plots keep their still layers between frames (see LayerCache).
  [[nodiscard]] LayerCache& layers();

  // Where every producer of input pushes it (felis/ui/input.hpp); drained by new_frame alone.
  [[nodiscard]] InputQueue& input() { return input_; }
  // The input the current (or last) frame started with.
  [[nodiscard]] const FrameInput& frame_input() const { return frame_input_; }
  // What the UI copied (Ctrl+C in a field) since the last call; nullopt when nothing.
  std::optional<std::string> take_copied() { return std::exchange(copied_, std::nullopt); }

  // Starts a frame: the backend (a window's events go into the queue), then ImGui's IO gets the
  // display size, the frame time and one frame's input from the queue — the only place ImGui
  // receives input — and ImGui::NewFrame.
  void new_frame();
  // Ends the ImGui frame and draws it over a cleared framebuffer. Pixels can be read after this.
  void render();
  // A hash of what the last render() drew (ImGui's vertices, indices, textures and clip
  // rectangles): two frames with the same hash drew the same picture, but for the content of
  // textures drawn into (the 3D view), which their owners account for.
  [[nodiscard]] std::uint64_t drawn_hash() const { return drawn_hash_; }
  [[nodiscard]] Image read_pixels() const { return backend_->read_pixels(); }
  // Presents (swap) or completes the frame.
  void end_frame() { backend_->end_frame(); }

 private:
  std::unique_ptr<RenderBackend> backend_;
  std::string backend_reason_;
  std::unique_ptr<GlApi> gl_;
  ImGuiContext* imgui_ = nullptr;
  bool interactive_ = false;
  std::array<float, 3> background_{};
  void load_fonts(float size);
  void apply_scale();  // at the start of a frame, when set_scale asked for another scale
  Fonts fonts_;
  std::string font_path_;
  float font_size_ = 15.0f;
  float scale_ = 1.0f;
  float requested_scale_ = 1.0f;
  ImGuiStyle base_style_;
  std::array<unsigned short, 17> glyph_ranges_{};
  std::unique_ptr<SceneRenderer> scene_;
  std::unique_ptr<LayerTextures> layers_;
  InputQueue input_;
  FrameInput frame_input_;
  std::uint64_t drawn_hash_ = 0;
  std::optional<std::string> copied_;
  std::string clipboard_text_;  // what ImGui was last given to paste (it keeps the pointer)
  bool real_time_ = false;
  double last_time_ = -1.0;  // [s] on the steady clock, the last frame's start
  static const char* get_clipboard(void* self);
  static void set_clipboard(void* self, const char* text);
};

}  // namespace felis::ui
