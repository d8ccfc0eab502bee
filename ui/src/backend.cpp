// Choosing a backend, and reading back pixels the same way for both.
#include "felis/ui/backend.hpp"

#include <GL/glcorearb.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace felis::ui {

const char* to_string(BackendKind kind) {
  switch (kind) {
    case BackendKind::kAuto:
      return "auto";
    case BackendKind::kWindow:
      return "window";
    case BackendKind::kHeadless:
      return "headless";
  }
  return "auto";
}

BackendKind parse_backend(const std::string& name) {
  if (name == "auto") return BackendKind::kAuto;
  if (name == "window") return BackendKind::kWindow;
  if (name == "headless") return BackendKind::kHeadless;
  throw std::invalid_argument("backend must be auto, window or headless, got '" + name + "'");
}

Image RenderBackend::read_pixels() const {
  const GlGetProc proc = getproc();
  const auto read = reinterpret_cast<PFNGLREADPIXELSPROC>(proc("glReadPixels"));
  const auto store = reinterpret_cast<PFNGLPIXELSTOREIPROC>(proc("glPixelStorei"));
  const auto bind = reinterpret_cast<PFNGLBINDFRAMEBUFFERPROC>(proc("glBindFramebuffer"));
  const auto finish = reinterpret_cast<PFNGLFINISHPROC>(proc("glFinish"));
  if (read == nullptr || store == nullptr || bind == nullptr || finish == nullptr) {
    throw std::runtime_error("the OpenGL context cannot read back pixels");
  }
  Image image;
  image.width = width();
  image.height = height();
  const std::size_t row = static_cast<std::size_t>(image.width) * 4;
  std::vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(image.height));
  bind(GL_FRAMEBUFFER, 0);
  finish();
  store(GL_PACK_ALIGNMENT, 1);
  read(0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  image.rgba.resize(bottom_up.size());
  for (int y = 0; y < image.height; ++y) {
    std::memcpy(image.rgba.data() + row * static_cast<std::size_t>(y),
                bottom_up.data() + row * static_cast<std::size_t>(image.height - 1 - y), row);
  }
  for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
  return image;
}

namespace {
void check_size(int width, int height);
}  // namespace

void RenderBackend::attach_input(InputQueue* queue) {
  (void)queue;
}

void RenderBackend::wait_events(double seconds) {
  if (seconds > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

void RenderBackend::resize(int width, int height) {
  (void)width;
  (void)height;
  throw std::logic_error("a window's size is chosen by its user, not by the program");
}

namespace {

void check_size(int width, int height) {
  if (width < 16 || width > 8192 || height < 16 || height > 8192) {
    throw std::invalid_argument("image size must be between 16 and 8192 pixels a side, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
}

bool has_display() {
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x11 != nullptr && *x11 != '\0') || (wayland != nullptr && *wayland != '\0');
}

}  // namespace

BackendChoice create_backend(const BackendRequest& request) {
  check_size(request.width, request.height);
  BackendChoice choice;
  switch (request.kind) {
    case BackendKind::kHeadless:
      choice.backend = create_headless_backend(request.width, request.height);
      choice.reason = "headless (OSMesa), as requested";
      return choice;
    case BackendKind::kWindow:
      choice.backend =
          create_window_backend(request.width, request.height, request.title, request.visible,
                                request.min_width, request.min_height);
      choice.reason = "window (GLFW), as requested";
      return choice;
    case BackendKind::kAuto:
      break;
  }
  if (!has_display()) {
    choice.backend = create_headless_backend(request.width, request.height);
    choice.reason = "auto: no DISPLAY or WAYLAND_DISPLAY is set, using headless (OSMesa)";
    return choice;
  }
  try {
    choice.backend = create_window_backend(request.width, request.height, request.title,
                                           request.visible, request.min_width, request.min_height);
    choice.reason = "auto: a display is available, using a window (GLFW)";
  } catch (const std::exception& e) {
    choice.backend = create_headless_backend(request.width, request.height);
    choice.reason = std::string("auto: the window could not be opened (") + e.what() +
                    "), using headless (OSMesa)";
  }
  return choice;
}

}  // namespace felis::ui
