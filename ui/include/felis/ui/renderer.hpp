// The application's rendering context: one backend, one ImGui context with Felis's fonts, the GL
// function table and the 3D scene renderer. main (or a test) owns exactly one; nothing is global.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>

#include "felis/ui/backend.hpp"

#include <imgui.h>

struct ImGuiContext;
struct ImGuiIO;
struct ImFont;

namespace felis::ui {

struct GlApi;
class SceneRenderer;
class LayerCache;
class LayerTextures;
class KeyTaps;

inline constexpr const char* kDefaultFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct RendererOptions {
  BackendRequest backend;
  // Use ImGui's GLFW input backend (mouse, keyboard, real frame time): the interactive workbench.
  // Off, frames are driven with a fixed time step and no input, so a frame is a pure function of
  // what is drawn: snapshots are reproducible and the window frame matches the headless one.
  bool interactive = false;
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

  // Starts a frame: backend, then ImGui (display size = framebuffer size).
  void new_frame();
  // The same, with feed_input setting this frame's mouse, keys and characters in ImGui's IO just
  // before ImGui::NewFrame (scripted input on a non-interactive renderer).
  void new_frame(const std::function<void(ImGuiIO&)>& feed_input);
  // Ends the ImGui frame and draws it over a cleared framebuffer. Pixels can be read after this.
  void render();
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
  std::unique_ptr<KeyTaps> key_taps_;  // a window's keys (short taps last a frame)
};

}  // namespace felis::ui
