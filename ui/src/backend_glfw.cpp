// The window backend: a GLFW window with an OpenGL 3.3 core context (needs a display, e.g. Xvfb).
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <stdexcept>
#include <string>

#include "felis/ui/backend.hpp"

namespace felis::ui {
namespace {

// GLFW reports errors through a process-wide callback; keeping the last message in the window
// object would need it before the window exists, so the message is fetched with glfwGetError.
std::string glfw_error() {
  const char* description = nullptr;
  const int code = glfwGetError(&description);
  if (code == GLFW_NO_ERROR || description == nullptr) return "unknown GLFW error";
  return description;
}

class GlfwBackend final : public RenderBackend {
 public:
  GlfwBackend(int width, int height, const std::string& title, bool visible, int min_width,
              int min_height) {
    if (glfwInit() == GLFW_FALSE) {
      throw std::runtime_error("GLFW could not initialise: " + glfw_error());
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    // ImGui draws without depth or stencil, and the 3D view has its own depth buffer: none here.
    glfwWindowHint(GLFW_DEPTH_BITS, 0);
    glfwWindowHint(GLFW_STENCIL_BITS, 0);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (window_ == nullptr) {
      const std::string message = glfw_error();
      glfwTerminate();
      throw std::runtime_error("GLFW could not open a " + std::to_string(width) + "x" +
                               std::to_string(height) + " OpenGL 3.3 window: " + message);
    }
    if (min_width > 0 && min_height > 0) {
      glfwSetWindowSizeLimits(window_, min_width, min_height, GLFW_DONT_CARE, GLFW_DONT_CARE);
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(0);
  }
  ~GlfwBackend() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  GlfwBackend(const GlfwBackend&) = delete;
  GlfwBackend& operator=(const GlfwBackend&) = delete;

  [[nodiscard]] bool is_headless() const override { return false; }
  [[nodiscard]] GlGetProc getproc() const override { return &glfwGetProcAddress; }
  [[nodiscard]] int width() const override {
    int w = 0;
    int h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return w;
  }
  [[nodiscard]] int height() const override {
    int w = 0;
    int h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return h;
  }
  [[nodiscard]] void* native_window() const override { return window_; }
  [[nodiscard]] bool should_close() const override { return glfwWindowShouldClose(window_) != 0; }
  void keep_open() override { glfwSetWindowShouldClose(window_, GLFW_FALSE); }
  void begin_frame() override {
    glfwMakeContextCurrent(window_);
    glfwPollEvents();
  }
  void end_frame() override { glfwSwapBuffers(window_); }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace

std::unique_ptr<RenderBackend> create_window_backend(int width, int height,
                                                     const std::string& title, bool visible,
                                                     int min_width, int min_height) {
  return std::make_unique<GlfwBackend>(width, height, title, visible, min_width, min_height);
}

}  // namespace felis::ui
