// Changed rectangles are the bounding box of the changed pixels; JPEG rectangles decode to the
// picture they were cut from.
#include "felis/serve/frames.hpp"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <cstdlib>

namespace felis::serve {
namespace {

ui::Image picture(int w, int h) {
  ui::Image image;
  image.width = w;
  image.height = h;
  image.rgba.assign(static_cast<std::size_t>(w) * h * 4, 255);
  for (std::size_t i = 0; i < image.rgba.size(); ++i) {
    if (i % 4 != 3) image.rgba[i] = static_cast<std::uint8_t>((i / 4 * 7 + i % 4 * 50) % 200);
  }
  return image;
}

void set(ui::Image& image, int x, int y, std::uint8_t value) {
  image.rgba[(static_cast<std::size_t>(y) * image.width + x) * 4 + 1] = value;
}

TEST(Frames, ChangedRectIsTheBoundingBoxOfTheChange) {
  const ui::Image a = picture(64, 40);
  ui::Image b = a;
  EXPECT_TRUE(changed_rect(a, b).empty());
  set(b, 5, 30, 1);
  EXPECT_EQ(changed_rect(a, b), (Rect{5, 30, 1, 1}));
  set(b, 60, 2, 1);
  EXPECT_EQ(changed_rect(a, b), (Rect{5, 2, 56, 29}));
  set(b, 0, 39, 1);
  set(b, 63, 0, 1);
  EXPECT_EQ(changed_rect(a, b), (Rect{0, 0, 64, 40}));
  EXPECT_EQ(changed_rect(a, picture(32, 40)), (Rect{0, 0, 32, 40}));  // another size: all of it
  EXPECT_EQ(changed_rect(ui::Image{}, a), (Rect{0, 0, 64, 40}));
}

TEST(Frames, UnitedHoldsBoth) {
  EXPECT_EQ((Rect{1, 2, 3, 4}).united({}), (Rect{1, 2, 3, 4}));
  EXPECT_EQ((Rect{}).united({1, 2, 3, 4}), (Rect{1, 2, 3, 4}));
  EXPECT_EQ((Rect{1, 2, 3, 4}).united({10, 0, 1, 1}), (Rect{1, 0, 10, 6}));
}

TEST(Frames, JpegRectanglesDecodeToThePicture) {
  const ui::Image image = picture(200, 120);
  JpegEncoder encoder(95);
  const Rect rect{30, 20, 100, 60};
  const std::string jpeg = encoder.encode(image, rect);
  tjhandle decoder = tjInitDecompress();
  int w = 0, h = 0, sub = 0, space = 0;
  ASSERT_EQ(tjDecompressHeader3(decoder, reinterpret_cast<const unsigned char*>(jpeg.data()),
                                jpeg.size(), &w, &h, &sub, &space),
            0);
  EXPECT_EQ(w, rect.w);
  EXPECT_EQ(h, rect.h);
  EXPECT_EQ(sub, TJSAMP_444);
  std::vector<unsigned char> rgb(static_cast<std::size_t>(w) * h * 3);
  ASSERT_EQ(tjDecompress2(decoder, reinterpret_cast<const unsigned char*>(jpeg.data()), jpeg.size(),
                          rgb.data(), w, 0, h, TJPF_RGB, 0),
            0);
  tjDestroy(decoder);
  double error = 0.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        const int want =
            image.rgba[(static_cast<std::size_t>(y + rect.y) * image.width + x + rect.x) * 4 + c];
        error += std::abs(want - rgb[(static_cast<std::size_t>(y) * w + x) * 3 + c]);
      }
    }
  }
  EXPECT_LT(error / (w * h * 3), 4.0);  // quality 95: a few levels of 255 on average
  EXPECT_THROW((void)encoder.encode(image, {150, 0, 100, 10}), std::runtime_error);
  EXPECT_THROW((void)encoder.encode(image, {}), std::runtime_error);
}

}  // namespace
}  // namespace felis::serve
