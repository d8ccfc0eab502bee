// The window backend: a GLFW window with an OpenGL 3.3 core context (needs a display, e.g. Xvfb).
// It owns the window's input: its callbacks turn keys, characters, the pointer, the wheel and the
// focus into events of the one input queue (felis/ui/input.hpp), which the renderer drains between
// frames — ImGui's own GLFW backend is not used, since it writes ImGui's IO from the callbacks, in
// the middle of a frame.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <array>
#include <stdexcept>
#include <string>

#include "felis/ui/backend.hpp"
#include "felis/ui/input.hpp"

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

// A code point as UTF-8 (GLFW's character callback gives code points).
std::string utf8(unsigned int c) {
  std::string out;
  if (c < 0x80) {
    out.push_back(static_cast<char>(c));
  } else if (c < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (c >> 6)));
    out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else if (c < 0x10000) {
    if (c >= 0xD800 && c <= 0xDFFF) return {};  // a lone surrogate is no character
    out.push_back(static_cast<char>(0xE0 | (c >> 12)));
    out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else if (c < 0x110000) {
    out.push_back(static_cast<char>(0xF0 | (c >> 18)));
    out.push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
  }
  return out;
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
    glfwSetWindowUserPointer(window_, this);
    // A window that was exposed or resized is drawn again, input or not.
    glfwSetWindowRefreshCallback(window_, [](GLFWwindow* w) { self(w).damaged_ = true; });
    glfwSetFramebufferSizeCallback(window_,
                                   [](GLFWwindow* w, int, int) { self(w).damaged_ = true; });
    // Missing cursor shapes (X11 themes may lack some) fall back to the arrow, without an error
    // printed for each.
    GLFWerrorfun previous = glfwSetErrorCallback(nullptr);
    cursors_[ImGuiMouseCursor_Arrow] = glfwCreateStandardCursor(GLFW_ARROW_CURSOR);
    cursors_[ImGuiMouseCursor_TextInput] = glfwCreateStandardCursor(GLFW_IBEAM_CURSOR);
    cursors_[ImGuiMouseCursor_ResizeNS] = glfwCreateStandardCursor(GLFW_VRESIZE_CURSOR);
    cursors_[ImGuiMouseCursor_ResizeEW] = glfwCreateStandardCursor(GLFW_HRESIZE_CURSOR);
    cursors_[ImGuiMouseCursor_Hand] = glfwCreateStandardCursor(GLFW_HAND_CURSOR);
    glfwSetErrorCallback(previous);
  }
  ~GlfwBackend() override {
    for (GLFWcursor* cursor : cursors_) {
      if (cursor != nullptr) glfwDestroyCursor(cursor);
    }
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  GlfwBackend(const GlfwBackend&) = delete;
  GlfwBackend& operator=(const GlfwBackend&) = delete;

  [[nodiscard]] bool is_headless() const override { return false; }
  [[nodiscard]] GlGetProc getproc() const override { return &glfwGetProcAddress; }
  [[nodiscard]] int width() const override { return framebuffer_size()[0]; }
  [[nodiscard]] int height() const override { return framebuffer_size()[1]; }
  [[nodiscard]] std::array<int, 2> window_size() const override {
    std::array<int, 2> size{};
    glfwGetWindowSize(window_, &size[0], &size[1]);
    return size;
  }
  [[nodiscard]] void* native_window() const override { return window_; }
  [[nodiscard]] bool should_close() const override { return glfwWindowShouldClose(window_) != 0; }
  void keep_open() override { glfwSetWindowShouldClose(window_, GLFW_FALSE); }
  void begin_frame() override {
    glfwMakeContextCurrent(window_);
    glfwPollEvents();
    damaged_ = false;  // this frame draws it all
  }
  void end_frame() override { glfwSwapBuffers(window_); }

  void attach_input(InputQueue* queue) override {
    queue_ = queue;
    if (queue == nullptr) {
      glfwSetKeyCallback(window_, nullptr);
      glfwSetCharCallback(window_, nullptr);
      glfwSetMouseButtonCallback(window_, nullptr);
      glfwSetCursorPosCallback(window_, nullptr);
      glfwSetCursorEnterCallback(window_, nullptr);
      glfwSetScrollCallback(window_, nullptr);
      glfwSetWindowFocusCallback(window_, nullptr);
      return;
    }
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int) {
      // A held key's repeats are ImGui's to make (from how long it is down).
      if (action == GLFW_REPEAT || key < 0) return;
      self(w).queue_->key(key, action == GLFW_PRESS);
    });
    glfwSetCharCallback(window_, [](GLFWwindow* w, unsigned int c) {
      if (std::string text = utf8(c); !text.empty()) self(w).queue_->text(std::move(text));
    });
    glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int) {
      GlfwBackend& backend = self(w);
      if (button >= 0 && button < kInputButtons) {
        backend.held_.at(static_cast<std::size_t>(button)) = action == GLFW_PRESS;
      }
      backend.queue_->button(button, action == GLFW_PRESS);
    });
    glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
      self(w).queue_->move(static_cast<float>(x), static_cast<float>(y));
    });
    glfwSetCursorEnterCallback(window_, [](GLFWwindow* w, int entered) {
      GlfwBackend& backend = self(w);
      // A drag that leaves the window goes on (X grabs the pointer while a button is held).
      bool dragging = false;
      for (const bool b : backend.held_) dragging = dragging || b;
      if (entered == GLFW_FALSE && !dragging) {
        InputEvent leave;
        leave.kind = InputKind::kLeave;
        backend.queue_->push(leave);
      }
    });
    glfwSetScrollCallback(window_, [](GLFWwindow* w, double dx, double dy) {
      InputEvent wheel;
      wheel.kind = InputKind::kWheel;
      wheel.x = static_cast<float>(dx);
      wheel.y = static_cast<float>(dy);
      self(w).queue_->push(wheel);
    });
    glfwSetWindowFocusCallback(window_, [](GLFWwindow* w, int focused) {
      // Keys released while another window has the focus never reach this one: let go of all.
      if (focused != GLFW_FALSE) return;
      GlfwBackend& backend = self(w);
      backend.held_ = {};
      InputEvent release;
      release.kind = InputKind::kRelease;
      backend.queue_->push(release);
    });
  }
  void wait_events(double seconds) override {
    if (seconds > 0.0) glfwWaitEventsTimeout(seconds);
    glfwPollEvents();
  }
  void wake() override { glfwPostEmptyEvent(); }
  [[nodiscard]] bool damaged() const override { return damaged_; }
  void set_mouse_cursor(int imgui_cursor) override {
    if (imgui_cursor == cursor_) return;
    cursor_ = imgui_cursor;
    GLFWcursor* shape = imgui_cursor >= 0 && imgui_cursor < ImGuiMouseCursor_COUNT
                            ? cursors_[static_cast<std::size_t>(imgui_cursor)]
                            : nullptr;
    glfwSetCursor(window_, shape != nullptr ? shape : cursors_[ImGuiMouseCursor_Arrow]);
  }
  [[nodiscard]] std::string clipboard() const override {
    const char* text = glfwGetClipboardString(window_);
    return text != nullptr ? text : "";
  }
  void set_clipboard(const std::string& text) override {
    glfwSetClipboardString(window_, text.c_str());
  }

 private:
  static GlfwBackend& self(GLFWwindow* window) {
    return *static_cast<GlfwBackend*>(glfwGetWindowUserPointer(window));
  }
  [[nodiscard]] std::array<int, 2> framebuffer_size() const {
    std::array<int, 2> size{};
    glfwGetFramebufferSize(window_, &size[0], &size[1]);
    return size;
  }

  GLFWwindow* window_ = nullptr;
  InputQueue* queue_ = nullptr;
  std::array<bool, kInputButtons> held_{};  // the buttons down, as the callbacks reported them
  bool damaged_ = true;
  int cursor_ = -1;
  std::array<GLFWcursor*, ImGuiMouseCursor_COUNT> cursors_{};
};

}  // namespace

std::unique_ptr<RenderBackend> create_window_backend(int width, int height,
                                                     const std::string& title, bool visible,
                                                     int min_width, int min_height) {
  return std::make_unique<GlfwBackend>(width, height, title, visible, min_width, min_height);
}

}  // namespace felis::ui
