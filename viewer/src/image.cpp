#include "fog/viewer/image.hpp"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "fog/core/file.hpp"

namespace fog::viewer {
namespace {
void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::string*>(context);
  out->append(static_cast<const char*>(data), static_cast<size_t>(size));
}
}  // namespace

Status write_png(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != static_cast<size_t>(image.width) * image.height * 4) {
    return Error(path.string() + ": cannot write an empty or inconsistent image");
  }
  std::string bytes;
  if (!stbi_write_png_to_func(append_bytes, &bytes, image.width, image.height, 4, image.rgba.data(), image.width * 4)) {
    return Error(path.string() + ": PNG encoding failed");
  }
  return write_file_atomic(path, bytes);
}

Result<Image> read_png(const std::filesystem::path& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  int w = 0, h = 0, channels = 0;
  stbi_uc* data = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes->data()),
                                        static_cast<int>(bytes->size()), &w, &h, &channels, 4);
  if (!data) return Error(path.string() + ": not a readable image: " + stbi_failure_reason());
  Image image{w, h, std::vector<uint8_t>(data, data + static_cast<size_t>(w) * h * 4)};
  stbi_image_free(data);
  return image;
}

ImageDiff compare_images(const Image& expected, const Image& actual, int channel_tolerance) {
  ImageDiff out;
  if (expected.width != actual.width || expected.height != actual.height) {
    out.same_size = false;
    out.failing_fraction = 1.0;
    return out;
  }
  out.diff = expected;
  const size_t pixels = static_cast<size_t>(expected.width) * expected.height;
  for (size_t i = 0; i < pixels; ++i) {
    int delta = 0;
    for (int c = 0; c < 4; ++c)
      delta = std::max(delta, std::abs(int(expected.rgba[i * 4 + c]) - int(actual.rgba[i * 4 + c])));
    out.max_delta = std::max(out.max_delta, delta);
    uint8_t* d = &out.diff.rgba[i * 4];
    if (delta > channel_tolerance) {
      ++out.failing_pixels;
      d[0] = 255, d[1] = 0, d[2] = 0, d[3] = 255;
    } else {
      const uint8_t grey = static_cast<uint8_t>((int(d[0]) + d[1] + d[2]) / 12);
      d[0] = d[1] = d[2] = grey, d[3] = 255;
    }
  }
  out.failing_fraction = pixels ? double(out.failing_pixels) / double(pixels) : 0.0;
  return out;
}

}  // namespace fog::viewer
