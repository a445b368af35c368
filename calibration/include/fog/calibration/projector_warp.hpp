// Projector corner pin: where an output's image corners land in its pixels (keystone correction),
// an editor for them (drag, sub-pixel nudges, mirror toggle) that windows and tests share, and
// writing `warp_corners_px` / `mirror_x` of one output back into the installation file.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog::calibration {

// Top-left, top-right, bottom-right, bottom-left (as in the installation's warp_corners_px),
// output pixels, origin at the top-left pixel's corner.
using Corners = std::array<Vec2, 4>;

Corners identity_corners(int width_px, int height_px);
// Homography image pixel -> output pixel taking the image corners (0,0), (w,0), (w,h), (0,h) to
// `corners`. Error when three corners are collinear or the quad is not convex (a folded warp).
Result<Mat3> corner_pin_homography(int width_px, int height_px, const Corners& corners);
// Parses "x,y x,y x,y x,y" (the headless --corners argument).
Result<Corners> parse_corners(const std::string& text);

// Interactive editing state; pure and not thread-safe (owned by the window's thread).
class CornerPinEditor {
 public:
  CornerPinEditor(int width_px, int height_px, std::optional<Corners> corners, bool mirror_x);
  const Corners& corners() const { return corners_; }
  bool mirror_x() const { return mirror_x_; }
  int selected() const { return selected_; }
  bool dirty() const { return dirty_; }
  void mark_saved() { dirty_ = false; }
  void select(int corner);  // 0..3; others ignored
  void select_next();
  // Picks the corner within `radius_px` of `p` (nearest) and selects it; false when none is near.
  bool pick(const Vec2& p, double radius_px);
  void move_selected_to(const Vec2& p);  // clamped to within one output size of the output
  void nudge(double dx_px, double dy_px);
  void toggle_mirror();
  void reset();        // the identity (no warp)
  bool valid() const;  // convex, non-degenerate quad

 private:
  int width_, height_;
  Corners corners_;
  bool mirror_x_;
  int selected_ = 0;
  bool dirty_ = false;
};

// Rewrites outputs[i] (the one whose "name" is `output_name`) of the installation JSON: sets
// `warp_corners_px` (nullopt removes it) and `mirror_x`, keeping every other field and member
// order; written atomically. Comments (which the loader tolerates) are not preserved.
// Errors name the file (unreadable, not JSON, no outputs, no output of that name).
Status save_output_warp(const std::filesystem::path& installation_file, const std::string& output_name,
                        const std::optional<Corners>& corners, bool mirror_x);

}  // namespace fog::calibration
