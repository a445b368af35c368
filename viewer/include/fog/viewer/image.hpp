// RGBA8 images as the renderer reads them back (rows top to bottom), PNG files, and the image
// comparison used by the golden-image tests (per-channel maximum delta + failing-pixel fraction,
// in the manner of Filament's and Magnum's image comparisons). Thread-safe free functions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "fog/core/result.hpp"

namespace fog::viewer {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4, row 0 = top
  const uint8_t* pixel(int x, int y) const { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  uint8_t* pixel(int x, int y) { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
};

// Writes an 8-bit RGBA PNG (atomically: a crash leaves no half-written file). Deterministic bytes.
Status write_png(const std::filesystem::path& path, const Image& image);
// Reads any PNG as RGBA8; an error names the file.
Result<Image> read_png(const std::filesystem::path& path);

struct ImageDiff {
  bool same_size = true;
  int max_delta = 0;              // largest per-channel difference over all pixels
  size_t failing_pixels = 0;      // pixels with any channel differing by more than the tolerance
  double failing_fraction = 0.0;  // failing_pixels / pixel count
  Image diff;                     // red where failing, dimmed grey copy of `expected` elsewhere
};
// Compares `actual` to `expected`; `channel_tolerance` is the largest per-channel delta that does
// not count a pixel as failing.
ImageDiff compare_images(const Image& expected, const Image& actual, int channel_tolerance);

}  // namespace fog::viewer
