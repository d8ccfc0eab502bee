// The rendering context: backend + ImGui + fonts + GL table + scene renderer, set up and torn down
// in one place.
#include "felis/ui/renderer.hpp"

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <filesystem>
#include <stdexcept>
#include <utility>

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
  std::error_code ec;
  if (!options.font_path.empty() && std::filesystem::is_regular_file(options.font_path, ec)) {
    fonts_.body = io.Fonts->AddFontFromFileTTF(options.font_path.c_str(), options.font_size,
                                               nullptr, glyph_ranges_.data());
    fonts_.heading = io.Fonts->AddFontFromFileTTF(
        options.font_path.c_str(), options.font_size * 1.35f, nullptr, glyph_ranges_.data());
  }
  if (fonts_.body == nullptr || fonts_.heading == nullptr) {
    io.Fonts->Clear();
    fonts_.body = io.Fonts->AddFontDefault();
    fonts_.heading = fonts_.body;
    fonts_.fallback = true;
  }

  ImGui::StyleColorsLight();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 0.0f;
  style.ChildRounding = 3.0f;
  style.WindowBorderSize = 0.0f;
  style.ChildBorderSize = 1.0f;

  if (interactive_) {
    ImGui_ImplGlfw_InitForOpenGL(static_cast<GLFWwindow*>(backend_->native_window()), true);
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
  if (interactive_) ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext(imgui_);
}

void Renderer::new_frame() {
  new_frame({});
}

void Renderer::new_frame(const std::function<void(ImGuiIO&)>& feed_input) {
  ImGui::SetCurrentContext(imgui_);
  backend_->begin_frame();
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
