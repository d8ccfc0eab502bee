// The rendering context: backend + ImGui + fonts + GL table + scene renderer, set up and torn down
// in one place.
#include "felis/ui/renderer.hpp"

#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "felis/ui/input.hpp"
#include "felis/ui/keys.hpp"
#include "felis/ui/scene.hpp"
#include "gl_api.hpp"
#include "imgui_opengl3.hpp"
#include "layer_textures.hpp"

namespace felis::ui {

namespace {

// A word-at-a-time hash of what ImGui drew (not cryptographic: it tells a frame from the last).
class DrawHash {
 public:
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= size; i += 8) {
      std::uint64_t word = 0;
      std::memcpy(&word, p + i, 8);
      mix(word);
    }
    std::uint64_t tail = 0;
    if (i < size) std::memcpy(&tail, p + i, size - i);
    mix(tail ^ (static_cast<std::uint64_t>(size) << 56));
  }
  void mix(std::uint64_t word) {
    h_ = (h_ ^ word) * 0x9E3779B97F4A7C15ull;
    h_ ^= h_ >> 29;
  }
  [[nodiscard]] std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xCBF29CE484222325ull;
};

std::uint64_t hash_draw_data(const ImDrawData& data) {
  DrawHash hash;
  hash.mix(static_cast<std::uint64_t>(data.CmdListsCount));
  for (int n = 0; n < data.CmdListsCount; ++n) {
    const ImDrawList& list = *data.CmdLists[n];
    hash.bytes(list.VtxBuffer.Data,
               static_cast<std::size_t>(list.VtxBuffer.Size) * sizeof(ImDrawVert));
    hash.bytes(list.IdxBuffer.Data,
               static_cast<std::size_t>(list.IdxBuffer.Size) * sizeof(ImDrawIdx));
    for (const ImDrawCmd& cmd : list.CmdBuffer) {
      hash.bytes(&cmd.ClipRect, sizeof cmd.ClipRect);
      hash.mix(reinterpret_cast<std::uintptr_t>(cmd.TextureId));
      hash.mix((static_cast<std::uint64_t>(cmd.VtxOffset) << 32) ^ cmd.IdxOffset);
      hash.mix((static_cast<std::uint64_t>(cmd.ElemCount) << 1) ^ (cmd.UserCallback != nullptr));
    }
  }
  return hash.value();
}

}  // namespace

Renderer::Renderer(const RendererOptions& options)
    : interactive_(options.interactive), background_(options.background) {
  BackendChoice choice = create_backend(options.backend);
  backend_ = std::move(choice.backend);
  backend_reason_ = std::move(choice.reason);
  if (interactive_ && backend_->native_window() == nullptr) interactive_ = false;

  gl_ = std::make_unique<GlApi>();
  gl_->load(backend_->getproc());
  if (!load_imgui_opengl3(backend_->getproc())) {
    throw std::runtime_error("the OpenGL context is older than 3.0");
  }

  imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // a frame must not depend on a file left by an earlier run
  io.LogFilename = nullptr;

  // Latin, combining marks (the dot of ψ̇), Greek (ψ θ χ φ π τ), punctuation, sub/superscripts,
  // arrows, mathematical operators.
  glyph_ranges_ = {0x0020, 0x00FF, 0x0370, 0x03FF, 0x2000, 0x206F, 0x2070, 0x209F,
                   0x2190, 0x21FF, 0x2200, 0x22FF, 0x25A0, 0x25FF, 0};
  font_path_ = options.font_path;
  font_size_ = options.font_size;
  load_fonts(font_size_);
  ImGui::StyleColorsLight();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 0.0f;
  style.ChildRounding = 3.0f;
  style.WindowBorderSize = 0.0f;
  style.ChildBorderSize = 1.0f;
  base_style_ = style;

  // Every key ImGui names, by the codes every producer of input uses (keys.hpp, GLFW's).
  const std::pair<ImGuiKey, int> map[] = {{ImGuiKey_Tab, keys::kTab},
                                          {ImGuiKey_LeftArrow, keys::kLeft},
                                          {ImGuiKey_RightArrow, keys::kRight},
                                          {ImGuiKey_UpArrow, keys::kUp},
                                          {ImGuiKey_DownArrow, keys::kDown},
                                          {ImGuiKey_PageUp, keys::kPageUp},
                                          {ImGuiKey_PageDown, keys::kPageDown},
                                          {ImGuiKey_Home, keys::kHome},
                                          {ImGuiKey_End, keys::kEnd},
                                          {ImGuiKey_Insert, keys::kInsert},
                                          {ImGuiKey_Delete, keys::kDelete},
                                          {ImGuiKey_Backspace, keys::kBackspace},
                                          {ImGuiKey_Space, keys::kSpace},
                                          {ImGuiKey_Enter, keys::kEnter},
                                          {ImGuiKey_Escape, keys::kEscape},
                                          {ImGuiKey_KeyPadEnter, keys::kKeypadEnter},
                                          {ImGuiKey_A, 'A'},
                                          {ImGuiKey_C, 'C'},
                                          {ImGuiKey_V, 'V'},
                                          {ImGuiKey_X, 'X'},
                                          {ImGuiKey_Y, 'Y'},
                                          {ImGuiKey_Z, 'Z'}};
  for (const auto& [key, index] : map) io.KeyMap[key] = index;
  io.BackendPlatformName = "felis";
  io.GetClipboardTextFn = &Renderer::get_clipboard;
  io.SetClipboardTextFn = &Renderer::set_clipboard;
  io.ClipboardUserData = this;
  real_time_ = interactive_ || options.real_time;
  io.ConfigInputTextCursorBlink = options.cursor_blink && !interactive_;
  if (interactive_) {
    io.BackendFlags |= ImGuiBackendFlags_HasMouseCursors;
    backend_->attach_input(&input_);
  }
  if (!ImGui_ImplOpenGL3_Init("#version 330 core")) {
    throw std::runtime_error("the ImGui OpenGL3 backend could not start");
  }
  scene_ = std::make_unique<SceneRenderer>(*gl_, options.msaa_samples);
  layers_ = std::make_unique<LayerTextures>(*gl_);
}

Renderer::~Renderer() {
  ImGui::SetCurrentContext(imgui_);
  backend_->begin_frame();  // the GL objects below belong to this context
  scene_.reset();
  layers_.reset();
  ImGui_ImplOpenGL3_Shutdown();
  if (interactive_) backend_->attach_input(nullptr);
  ImGui::DestroyContext(imgui_);
}

void Renderer::load_fonts(float size) {
  ImGuiIO& io = ImGui::GetIO();
  io.Fonts->Clear();
  fonts_ = {};
  std::error_code ec;
  if (!font_path_.empty() && std::filesystem::is_regular_file(font_path_, ec)) {
    fonts_.body =
        io.Fonts->AddFontFromFileTTF(font_path_.c_str(), size, nullptr, glyph_ranges_.data());
    fonts_.heading = io.Fonts->AddFontFromFileTTF(font_path_.c_str(), size * 1.35f, nullptr,
                                                  glyph_ranges_.data());
  }
  if (fonts_.body == nullptr || fonts_.heading == nullptr) {
    io.Fonts->Clear();
    ImFontConfig config;
    config.SizePixels = std::round(13.0f * size / 15.0f);  // ImGui's own font is 13 px at 1×
    fonts_.body = io.Fonts->AddFontDefault(&config);
    fonts_.heading = fonts_.body;
    fonts_.fallback = true;
  }
}

void Renderer::set_scale(float scale) {
  requested_scale_ = scale;
}

void Renderer::apply_scale() {
  if (requested_scale_ == scale_) return;
  scale_ = requested_scale_;
  // The fonts are rasterised again at the new size (crisp, not a stretched atlas), and every
  // padding, spacing and rounding scales from the unscaled style.
  load_fonts(font_size_ * scale_);
  ImGui_ImplOpenGL3_DestroyFontsTexture();
  ImGui_ImplOpenGL3_CreateFontsTexture();
  ImGuiStyle& style = ImGui::GetStyle();
  style = base_style_;
  style.ScaleAllSizes(scale_);
}

const char* Renderer::get_clipboard(void* self) {
  auto* renderer = static_cast<Renderer*>(self);
  renderer->clipboard_text_ = renderer->backend_->clipboard();
  return renderer->clipboard_text_.c_str();
}

void Renderer::set_clipboard(void* self, const char* text) {
  auto* renderer = static_cast<Renderer*>(self);
  const std::string copied = text != nullptr ? text : "";
  renderer->backend_->set_clipboard(copied);
  renderer->copied_ = copied;
}

void Renderer::new_frame() {
  ImGui::SetCurrentContext(imgui_);
  backend_->begin_frame();
  apply_scale();
  ImGui_ImplOpenGL3_NewFrame();
  ImGuiIO& io = ImGui::GetIO();
  const std::array<int, 2> window = backend_->window_size();
  io.DisplaySize = ImVec2(static_cast<float>(window[0]), static_cast<float>(window[1]));
  io.DisplayFramebufferScale =
      window[0] > 0 && window[1] > 0
          ? ImVec2(static_cast<float>(backend_->width()) / static_cast<float>(window[0]),
                   static_cast<float>(backend_->height()) / static_cast<float>(window[1]))
          : ImVec2(1.0f, 1.0f);
  io.DeltaTime = 1.0f / 60.0f;
  if (real_time_) {
    const double now =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    // A person's time: double clicks, key repeat and the animation's speed (a frame after a rest
    // counts as at most half a second).
    if (last_time_ >= 0.0)
      io.DeltaTime = static_cast<float>(std::clamp(now - last_time_, 1e-4, 0.5));
    last_time_ = now;
  }
  // The one place input reaches ImGui: before NewFrame, a frame's worth, so nothing (the
  // modifiers above all) changes while the frame is drawn.
  frame_input_ = input_.next_frame();
  const FrameInput& in = frame_input_;
  if (in.clipboard) backend_->set_clipboard(*in.clipboard);
  io.MousePos = ImVec2(in.mouse_x, in.mouse_y);
  for (int b = 0; b < kInputButtons; ++b) io.MouseDown[b] = in.buttons[static_cast<std::size_t>(b)];
  io.MouseWheel = in.wheel_y;
  io.MouseWheelH = in.wheel_x;
  for (int k = 0; k < kInputKeys; ++k) io.KeysDown[k] = in.keys.test(static_cast<std::size_t>(k));
  io.KeyCtrl = in.ctrl;
  io.KeyShift = in.shift;
  io.KeyAlt = in.alt;
  io.KeySuper = in.super;
  if (!in.text.empty()) io.AddInputCharactersUTF8(in.text.c_str());
  ImGui::NewFrame();
}

LayerCache& Renderer::layers() {
  return *layers_;
}

void Renderer::render() {
  ImGui::Render();
  drawn_hash_ = hash_draw_data(*ImGui::GetDrawData());
  layers_->end_frame();
  gl_->BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl_->Viewport(0, 0, backend_->width(), backend_->height());
  gl_->Disable(GL_SCISSOR_TEST);
  gl_->ClearColor(background_[0], background_[1], background_[2], 1.0f);
  gl_->Clear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  backend_->set_mouse_cursor(ImGui::GetMouseCursor());
}

}  // namespace felis::ui
