// The operator HUD of the live runtime: a few lines of status (frame rate, sample ages, device
// states, eyes, active side) drawn as text into an RGBA image with a tiny built-in 5x7 bitmap
// font, so the same code works for off-screen frames and (as an overlay) for windows.
// Pure functions on images: thread-safe, no GL.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/side.hpp"
#include "fog/viewer/image.hpp"

namespace fog::viewer {

using Rgba = std::array<uint8_t, 4>;

// Glyph cell of the built-in font: 5x7 pixels plus one column and one row of spacing.
inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6, kLineAdvance = 9;

// Pixel size of `text` (one line) at integer `scale` (>= 1).
std::array<int, 2> text_size_px(std::string_view text, int scale = 1);
// Draws one line of text with its top-left corner at (x, y) (pixels, origin top-left), blending
// `color` by its alpha; pixels outside the image are skipped. Lower-case letters are drawn as
// capitals; characters without a glyph as '?'.
void draw_text(Image& image, int x, int y, std::string_view text, Rgba color, int scale = 1);
// Fills a rectangle (clipped to the image), blending `color` by its alpha.
void fill_rect(Image& image, int x, int y, int width, int height, Rgba color);

// A device as the HUD shows it.
struct HudDevice {
  std::string name;    // "touch", "head"
  bool ok = false;     // connected and delivering
  std::string status;  // "streaming 75.0 Hz", "reconnecting", "off (no touch section)"
};

// A tracked viewer as the HUD shows it (several-viewer sites).
struct HudViewer {
  int id = 0;
  Side side = Side::kFront;  // the side it owns, else the side it is on
  bool owner = false;        // owns that side's view
  Vec3 eye_m = Vec3::Zero();
  double age_ms = 0;  // its newest sample's age
};

// Everything the HUD shows for one frame.
struct HudInfo {
  std::string title;                        // installation name
  std::string scene;                        // scene name
  double fps = 0;                           // frames per second (recent average)
  double frame_time_ms = 0;                 // CPU time of the last frame (render + compose + present)
  std::optional<double> head_age_ms;        // age of the newest head sample at this frame
  std::optional<double> sample_to_swap_ms;  // last frame: head sample arrival to swap (or scan-out
                                            // request off-screen), the late sample's if re-projected
  bool reprojected = false;                 // last frame was re-projected to a late head sample
  std::optional<double> touch_age_ms;       // age of the newest touch event when it was drained
  std::vector<HudDevice> devices;
  std::array<Vec3, 2> eyes{Vec3::Zero(), Vec3::Zero()};  // per Side: the planned eye midpoints
  std::array<std::string, 2> eye_sources;                // per Side: "tracked", "spectator", ...
  std::optional<Side> active_side;                       // the tracked viewer's side
  std::vector<HudViewer> viewers;                        // one line each; empty: none shown
  int live_touches = 0;
  std::vector<std::string> messages;  // recent warnings (scene reload failures, ...)
};

// The HUD text, one string per line.
std::vector<std::string> hud_lines(const HudInfo& info);
// Draws `lines` in a translucent panel at the top-left corner of `image` (offset by `margin_px`).
void draw_hud(Image& image, const std::vector<std::string>& lines, int scale = 1, int margin_px = 8);
// The panel alone, as a transparent image just large enough (for a window overlay).
Image render_hud_image(const std::vector<std::string>& lines, int scale = 1);

}  // namespace fog::viewer
