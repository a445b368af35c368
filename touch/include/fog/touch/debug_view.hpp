// What the scanner sees, for operators: an image of the film plane with the beams, the learned
// background, the active region (the film), foreground points, clusters and the live touches with
// their ids. Written as PNG snapshots (off-screen; `touch.debug_view.snapshot_dir`).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/touch/pipeline.hpp"

namespace fog::touch {

struct DebugImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, top row first, 3 bytes per pixel
};

// Draws one frame (S's film plane, +y up, scaled to fit the film and the scanner). Thread-safe.
DebugImage render_debug_view(const Scan& scan, const TouchFrame& frame, const TouchPipeline& pipeline, int size_px);
// Writes the image as PNG (atomically); the error names the file.
Status write_debug_png(const DebugImage& image, const std::filesystem::path& path);

}  // namespace fog::touch
