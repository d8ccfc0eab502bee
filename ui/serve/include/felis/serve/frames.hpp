// Pictures to messages: which rectangle of the workbench's picture changed since the last frame,
// and that rectangle as JPEG (libjpeg-turbo).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "felis/ui/backend.hpp"

namespace felis::serve {

struct Rect {
  int x = 0;
  int y = 0;
  int w = 0;
  int h = 0;
  [[nodiscard]] bool empty() const { return w <= 0 || h <= 0; }
  // The smallest rectangle holding both (an empty one adds nothing).
  [[nodiscard]] Rect united(const Rect& other) const;
  bool operator==(const Rect&) const = default;
};

// The bounding box of the pixels that differ between two pictures of one size (empty when none
// do); the whole picture when the sizes differ.
Rect changed_rect(const ui::Image& before, const ui::Image& after);

// Encodes RGBA rectangles as JPEG. Quality 1…100; throws std::runtime_error when libjpeg-turbo
// fails.
class JpegEncoder {
 public:
  explicit JpegEncoder(int quality = 85);
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  [[nodiscard]] std::string encode(const ui::Image& image, const Rect& rect);

 private:
  void* handle_ = nullptr;
  int quality_;
};

}  // namespace felis::serve
