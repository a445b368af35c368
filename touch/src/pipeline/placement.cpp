#include "fog/touch/placement.hpp"

#include <cmath>

#include "fog/core/units.hpp"

namespace fog::touch {

ScanToScreen::ScanToScreen(const Mat3& scan_to_screen) : h_(scan_to_screen), inv_(scan_to_screen.inverse()) {}

ScanToScreen ScanToScreen::from_placement(const Placement& placement) {
  // The scanner's x axis (its 0-deg beam) lies at rotation_deg - 90 in the film plane.
  double theta = deg_to_rad(placement.rotation_deg - 90.0);
  double c = std::cos(theta), s = std::sin(theta);
  Mat3 h;
  h << c, -s, placement.position_m[0], s, c, placement.position_m[1], 0, 0, 1;
  return ScanToScreen(h);
}

Vec2 ScanToScreen::apply(const Mat3& h, const Vec2& p) {
  Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1.0);
  return {q.x() / q.z(), q.y() / q.z()};
}

}  // namespace fog::touch
