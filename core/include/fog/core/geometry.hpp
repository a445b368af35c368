// Geometry value types shared by the modules: rigid transforms between frames (tracker, scanner,
// model, projector) and the screen frame S, and 2D poses for the scan-plane and localization.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fog {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Isometry3 = Eigen::Isometry3d;

// A 2D pose (x, y in metres, theta in radians, counter-clockwise).
struct Pose2 {
  double x = 0, y = 0, theta = 0;
  Vec2 apply(const Vec2& p) const;          // this * p
  Pose2 compose(const Pose2& other) const;  // this * other
  Pose2 inverse() const;
};
double wrap_angle(double rad);  // to (-pi, pi]

// Builds a transform from a position (metres) and Euler angles in degrees applied x, then y, then z.
Isometry3 make_transform(const Vec3& position_m, const Vec3& rotation_deg);

}  // namespace fog
