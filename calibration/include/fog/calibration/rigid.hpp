// Rigid (rotation + translation) or similarity (plus uniform scale) fit between two 3D point sets,
// for the tracker -> screen transform: Umeyama's closed form (Kabsch when the scale is fixed).
#pragma once

#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog::calibration {

struct RigidOptions {
  bool with_scale = false;               // false: rigid (scale 1); true: similarity (uniform scale)
  double min_point_separation_m = 0.01;  // two points closer than this are "coincident"
  double min_spread_ratio = 0.02;        // 2nd/1st principal spread below this = collinear
};

struct RigidFit {
  Isometry3 transform = Isometry3::Identity();  // dst ~ scale * R * src + t (rotation + translation)
  double scale = 1.0;                           // 1 for a rigid fit
  std::vector<double> residual_m;               // per point: |scale R src + t - dst|
  double rms_m = 0;
  double max_m = 0;
  // dst ~ scale * (R src) + t as one 4x4 matrix (upper-left 3x3 = scale * R).
  Mat4 matrix() const;
  Vec3 apply(const Vec3& p) const { return scale * (transform.linear() * p) + transform.translation(); }
};

// Fits dst ~ s R src + t over all points (least squares). Errors: size mismatch, fewer than 3
// points, coincident points, all points on a line (rotation about that line is undetermined).
// Thread-safe.
Result<RigidFit> fit_rigid(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
                           const RigidOptions& options = {});

}  // namespace fog::calibration
