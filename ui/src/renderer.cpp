// The rendering context: backend + ImGui + fonts + GL table + scene renderer, set up and torn down
// in one place.
#include "felis/ui/renderer.hpp"

#include <imgui.h>
#include <imgui_impl_glfw.h>

#define GLFW_INCLUDE_NONE  // the GL declarations come from gl_api.hpp
#include <GLFW/glfw3.h>
#include <imgui_impl_opengl3.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "felis/ui/key_taps.hpp"
#include "felis/ui/keys.hpp"
#include "felis/ui/scene.hpp"
#include "gl_api.hpp"
#include "imgui_opengl3.hpp"
#include "layer_textures.hpp"

namespace felis::ui {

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

  if (interactive_) {
    auto* window = static_cast<GLFWwindow*>(backend_->native_window());
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    // Keys go through KeyTaps first (a tap shorter than a frame is seen); ImGui's callback, which
    // this one replaces, gets every event, some a frame later.
    key_taps_ = std::make_unique<KeyTaps>();
    glfwSetWindowUserPointer(window, key_taps_.get());
    glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int scancode, int action, int mods) {
      auto* taps = static_cast<KeyTaps*>(glfwGetWindowUserPointer(w));
      if (taps == nullptr || taps->arrive({key, scancode, action, mods})) {
        ImGui_ImplGlfw_KeyCallback(w, key, scancode, action, mods);
      }
    });
  } else {
    // Without ImGui's GLFW backend nobody maps the keys: the same codes it uses (keys.hpp), so
    // scripted input and shortcuts name the keys a window would.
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
  if (interactive_) {
    glfwSetWindowUserPointer(static_cast<GLFWwindow*>(backend_->native_window()), nullptr);
    ImGui_ImplGlfw_Shutdown();
  }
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

void Renderer::new_frame() {
  new_frame({});
}

void Renderer::new_frame(const std::function<void(ImGuiIO&)>& feed_input) {
  ImGui::SetCurrentContext(imgui_);
  backend_->begin_frame();
  apply_scale();
  ImGui_ImplOpenGL3_NewFrame();
  ImGuiIO& io = ImGui::GetIO();
  if (interactive_) {
    ImGui_ImplGlfw_NewFrame();
  } else {
    io.DisplaySize =
        ImVec2(static_cast<float>(backend_->width()), static_cast<float>(backend_->height()));
    io.DisplayFramebufferScale = ImVec2(1.0f, 1.0f);
    io.DeltaTime = 1.0f / 60.0f;
    io.MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
  }
  if (feed_input) feed_input(io);
  ImGui::NewFrame();
  if (key_taps_) {
    auto* window = static_cast<GLFWwindow*>(backend_->native_window());
    for (const KeyEvent& e : key_taps_->frame_started()) {
      ImGui_ImplGlfw_KeyCallback(window, e.key, e.scancode, e.action, e.mods);
    }
  }
}

LayerCache& Renderer::layers() {
  return *layers_;
}

void Renderer::render() {
  ImGui::Render();
  layers_->end_frame();
  gl_->BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl_->Viewport(0, 0, backend_->width(), backend_->height());
  gl_->Disable(GL_SCISSOR_TEST);
  gl_->ClearColor(background_[0], background_[1], background_[2], 1.0f);
  gl_->Clear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace felis::ui
