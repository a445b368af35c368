// PNG round trip, determinism of the encoder, comparisons, and unreadable files.
#include "fog/viewer/image.hpp"

#include <gtest/gtest.h>

#include "fog/core/file.hpp"
#include "fog/test/support.hpp"

namespace fog::viewer {
namespace {

Image gradient(int w, int h) {
  Image img{w, h, std::vector<uint8_t>(size_t(w) * h * 4)};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = img.pixel(x, y);
      p[0] = uint8_t(x * 7), p[1] = uint8_t(y * 5), p[2] = uint8_t(x ^ y), p[3] = 255;
    }
  }
  return img;
}

TEST(Image, PngRoundTripIsExactAndDeterministic) {
  test::TempDir dir;
  const Image img = gradient(37, 21);
  ASSERT_TRUE(write_png(dir / "a.png", img).ok());
  ASSERT_TRUE(write_png(dir / "b.png", img).ok());
  EXPECT_EQ(*read_file(dir / "a.png"), *read_file(dir / "b.png"));
  auto back = read_png(dir / "a.png");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->width, 37);
  EXPECT_EQ(back->rgba, img.rgba);
}

TEST(Image, CompareCountsFailingPixels) {
  const Image a = gradient(10, 10);
  Image b = a;
  b.pixel(3, 4)[1] = uint8_t(b.pixel(3, 4)[1] + 20);
  b.pixel(5, 5)[0] = uint8_t(b.pixel(5, 5)[0] + 3);
  const auto d = compare_images(a, b, 4);
  EXPECT_EQ(d.max_delta, 20);
  EXPECT_EQ(d.failing_pixels, 1u);
  EXPECT_DOUBLE_EQ(d.failing_fraction, 0.01);
  EXPECT_EQ(d.diff.pixel(3, 4)[0], 255);
  EXPECT_EQ(d.diff.pixel(3, 4)[1], 0);
  const auto other_size = compare_images(a, gradient(10, 11), 4);
  EXPECT_FALSE(other_size.same_size);
}

TEST(Image, UnreadableFilesNameTheFile) {
  test::TempDir dir;
  test::write_text(dir / "broken.png", "\x89PNG\r\n\x1a\n garbage");
  auto r = read_png(dir / "broken.png");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("broken.png"), std::string::npos);
  EXPECT_FALSE(read_png(dir / "missing.png").ok());
  EXPECT_FALSE(write_png(dir / "empty.png", Image{}).ok());
}

}  // namespace
}  // namespace fog::viewer
