// Where the scan plane lies on the film: the map from the scanner frame (metres, angle 0 at the
// scanner's right, pi/2 straight ahead) to the screen frame S (metres, film plane x, y). It comes
// from the installation's `touch.placement` or from a touch calibration file (a homography).
#pragma once

#include <array>

#include "fog/core/geometry.hpp"

namespace fog::touch {

// The installation's `touch.placement`.
struct Placement {
  std::array<double, 2> position_m{0.0, 0.0};  // scanner position in S's film plane (x, y)
  // Direction of the scanner's 90-deg (straight-ahead) axis from S's +x, counter-clockwise in the
  // film plane; the scanner's 0-deg axis lies at rotation_deg - 90. 90 = looking up the film.
  double rotation_deg = 90.0;
  double plane_z_m = 0.0;  // scan plane's offset from the film along S's z (+ = front side)
};

// A projective map scanner plane -> film plane and back. Immutable, cheap to copy, thread-safe.
class ScanToScreen {
 public:
  ScanToScreen() : ScanToScreen(Mat3::Identity()) {}
  // `scan_to_screen` maps homogeneous scanner (x, y, 1) to S (x, y, 1); it must be invertible.
  explicit ScanToScreen(const Mat3& scan_to_screen);
  static ScanToScreen from_placement(const Placement& placement);

  Vec2 to_screen(const Vec2& scanner_m) const { return apply(h_, scanner_m); }
  Vec2 to_scanner(const Vec2& screen_m) const { return apply(inv_, screen_m); }
  const Mat3& matrix() const { return h_; }

  static Vec2 apply(const Mat3& h, const Vec2& p);

 private:
  Mat3 h_;
  Mat3 inv_;
};

}  // namespace fog::touch
