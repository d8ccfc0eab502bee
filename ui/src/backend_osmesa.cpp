// The off-screen backend: an OSMesa OpenGL 3.3 core context rendering into memory (no X server).
#include <GL/osmesa.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "felis/ui/backend.hpp"

namespace felis::ui {
namespace {

class OsMesaBackend final : public RenderBackend {
 public:
  OsMesaBackend(int width, int height)
      : width_(width), height_(height), buffer_(static_cast<std::size_t>(width) * height * 4) {
    // No depth or stencil buffer: ImGui draws without them and the 3D view has its own. llvmpipe
    // clears a 24-bit depth beside 8 stencil bits word by word under a mask, which was a sixth of
    // a dashboard frame.
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              0,
                              OSMESA_STENCIL_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context_ == nullptr) {
      throw std::runtime_error("OSMesa could not create an OpenGL 3.3 core context");
    }
    make_current();
  }
  ~OsMesaBackend() override { OSMesaDestroyContext(context_); }
  OsMesaBackend(const OsMesaBackend&) = delete;
  OsMesaBackend& operator=(const OsMesaBackend&) = delete;

  [[nodiscard]] bool is_headless() const override { return true; }
  [[nodiscard]] GlGetProc getproc() const override { return &OSMesaGetProcAddress; }
  [[nodiscard]] int width() const override { return width_; }
  [[nodiscard]] int height() const override { return height_; }
  [[nodiscard]] void* native_window() const override { return nullptr; }
  [[nodiscard]] bool should_close() const override { return false; }
  void keep_open() override {}
  void resize(int width, int height) override {
    if (width < 16 || height < 16 || width > 8192 || height > 8192) {
      throw std::invalid_argument("image size must be between 16 and 8192 pixels a side");
    }
    width_ = width;
    height_ = height;
    buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
    make_current();
  }
  void begin_frame() override { make_current(); }
  // The frame is in buffer_ already (OSMesa draws into it, rows bottom-up as glReadPixels gives
  // them): one flipped copy with alpha forced, without glReadPixels' copy (a third of a served
  // frame at 1280×800).
  [[nodiscard]] Image read_pixels() const override {
    const auto finish = reinterpret_cast<void (*)()>(OSMesaGetProcAddress("glFinish"));
    finish();
    Image image;
    image.width = width_;
    image.height = height_;
    image.rgba.resize(buffer_.size());
    const std::size_t row = static_cast<std::size_t>(width_) * 4;
    for (int y = 0; y < height_; ++y) {
      const unsigned char* from = buffer_.data() + row * static_cast<std::size_t>(height_ - 1 - y);
      unsigned char* to = image.rgba.data() + row * static_cast<std::size_t>(y);
      std::memcpy(to, from, row);
      for (std::size_t i = 3; i < row; i += 4) to[i] = 255;
    }
    return image;
  }
  void end_frame() override {
    const auto finish = reinterpret_cast<void (*)()>(OSMesaGetProcAddress("glFinish"));
    finish();
  }

 private:
  void make_current() {
    if (OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_) == 0) {
      throw std::runtime_error("OSMesa could not make its context current");
    }
  }

  int width_;
  int height_;
  std::vector<unsigned char> buffer_;
  OSMesaContext context_ = nullptr;
};

}  // namespace

std::unique_ptr<RenderBackend> create_headless_backend(int width, int height) {
  return std::make_unique<OsMesaBackend>(width, height);
}

}  // namespace felis::ui
