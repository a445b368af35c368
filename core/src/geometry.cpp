#include "fog/core/geometry.hpp"

#include <cmath>

#include "fog/core/units.hpp"

namespace fog {

Vec2 Pose2::apply(const Vec2& p) const {
  double c = std::cos(theta), s = std::sin(theta);
  return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
}

Pose2 Pose2::compose(const Pose2& o) const {
  Vec2 t = apply({o.x, o.y});
  return {t.x(), t.y(), wrap_angle(theta + o.theta)};
}

Pose2 Pose2::inverse() const {
  double c = std::cos(theta), s = std::sin(theta);
  return {-(c * x + s * y), -(-s * x + c * y), wrap_angle(-theta)};
}

double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

Isometry3 make_transform(const Vec3& position_m, const Vec3& rotation_deg) {
  Isometry3 t = Isometry3::Identity();
  // x first, then y, then z: R = Rz * Ry * Rx.
  t.linear() = (Eigen::AngleAxisd(deg_to_rad(rotation_deg.z()), Vec3::UnitZ()) *
                Eigen::AngleAxisd(deg_to_rad(rotation_deg.y()), Vec3::UnitY()) *
                Eigen::AngleAxisd(deg_to_rad(rotation_deg.x()), Vec3::UnitX()))
                   .toRotationMatrix();
  t.translation() = position_m;
  return t;
}

}  // namespace fog
