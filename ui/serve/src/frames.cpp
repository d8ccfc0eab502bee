// Changed rectangles and JPEG encoding.
#include "felis/serve/frames.hpp"

#include <turbojpeg.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace felis::serve {

Rect Rect::united(const Rect& other) const {
  if (other.empty()) return *this;
  if (empty()) return other;
  const int x0 = std::min(x, other.x);
  const int y0 = std::min(y, other.y);
  const int x1 = std::max(x + w, other.x + other.w);
  const int y1 = std::max(y + h, other.y + other.h);
  return {x0, y0, x1 - x0, y1 - y0};
}

Rect changed_rect(const ui::Image& before, const ui::Image& after) {
  if (before.width != after.width || before.height != after.height ||
      before.rgba.size() != after.rgba.size()) {
    return {0, 0, after.width, after.height};
  }
  const std::size_t row = static_cast<std::size_t>(after.width) * 4;
  int top = -1;
  int bottom = -1;
  for (int y = 0; y < after.height; ++y) {
    const std::size_t at = row * static_cast<std::size_t>(y);
    if (std::memcmp(before.rgba.data() + at, after.rgba.data() + at, row) != 0) {
      if (top < 0) top = y;
      bottom = y;
    }
  }
  if (top < 0) return {};
  // Columns: scan only the changed rows, a 32-bit pixel at a time.
  int left = after.width;
  int right = -1;
  for (int y = top; y <= bottom; ++y) {
    const std::size_t at = row * static_cast<std::size_t>(y);
    const auto* a = before.rgba.data() + at;
    const auto* b = after.rgba.data() + at;
    for (int x = 0; x < left; ++x) {
      if (std::memcmp(a + 4 * x, b + 4 * x, 4) != 0) {
        left = x;
        break;
      }
    }
    for (int x = after.width - 1; x > right; --x) {
      if (std::memcmp(a + 4 * x, b + 4 * x, 4) != 0) {
        right = x;
        break;
      }
    }
  }
  return {left, top, right - left + 1, bottom - top + 1};
}

JpegEncoder::JpegEncoder(int quality) : handle_(tjInitCompress()), quality_(quality) {
  if (handle_ == nullptr) throw std::runtime_error("libjpeg-turbo could not start a compressor");
}

JpegEncoder::~JpegEncoder() {
  tjDestroy(handle_);
}

std::string JpegEncoder::encode(const ui::Image& image, const Rect& rect) {
  if (rect.empty() || rect.x < 0 || rect.y < 0 || rect.x + rect.w > image.width ||
      rect.y + rect.h > image.height) {
    throw std::runtime_error("a JPEG rectangle outside the picture");
  }
  const unsigned char* source =
      image.rgba.data() + (static_cast<std::size_t>(rect.y) * image.width + rect.x) * 4;
  unsigned char* jpeg = nullptr;
  unsigned long size = 0;
  // 4:4:4: the UI is mostly small coloured text, which chroma subsampling smears.
  if (tjCompress2(handle_, source, rect.w, image.width * 4, rect.h, TJPF_RGBA, &jpeg, &size,
                  TJSAMP_444, quality_, TJFLAG_FASTDCT) != 0) {
    const std::string why = tjGetErrorStr2(handle_);
    tjFree(jpeg);
    throw std::runtime_error("libjpeg-turbo: " + why);
  }
  std::string out(reinterpret_cast<const char*>(jpeg), size);
  tjFree(jpeg);
  return out;
}

}  // namespace felis::serve
