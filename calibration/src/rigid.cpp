#include "fog/calibration/rigid.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fmt/format.h>

namespace fog::calibration {
namespace {

Status check_points(const std::vector<Vec3>& pts, const RigidOptions& options, const char* what) {
  if (pts.size() < 3) {
    return Error(fmt::format("{}: a rigid fit needs at least 3 points, got {}", what, pts.size()));
  }
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) return Error(fmt::format("{}: point {} is not finite", what, i));
    for (size_t j = i + 1; j < pts.size(); ++j) {
      if ((pts[i] - pts[j]).norm() < options.min_point_separation_m) {
        return Error(fmt::format("{}: points {} and {} coincide (closer than {:.0f} mm)", what, i, j,
                                 options.min_point_separation_m * 1e3));
      }
    }
  }
  Vec3 c = Vec3::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Mat3 cov = Mat3::Zero();
  for (const auto& p : pts) cov += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  const double largest = std::sqrt(std::max(es.eigenvalues()(2), 0.0));
  const double second = std::sqrt(std::max(es.eigenvalues()(1), 0.0));
  if (largest <= 0 || second < options.min_spread_ratio * largest) {
    return Error(
        fmt::format("{}: the {} points are (nearly) collinear; the rotation about their line "
                    "is undetermined (hold the target at points spread over the film)",
                    what, pts.size()));
  }
  return Status::Ok();
}

}  // namespace

Mat4 RigidFit::matrix() const {
  Mat4 m = Mat4::Identity();
  m.topLeftCorner<3, 3>() = scale * transform.linear();
  m.topRightCorner<3, 1>() = transform.translation();
  return m;
}

Result<RigidFit> fit_rigid(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, const RigidOptions& options) {
  if (src.size() != dst.size()) {
    return Error(fmt::format("rigid fit: {} source points but {} destination points", src.size(), dst.size()));
  }
  if (auto s = check_points(src, options, "tracker points"); !s) return s.error();
  if (auto s = check_points(dst, options, "screen points"); !s) return s.error();
  Eigen::Matrix3Xd a(3, src.size()), b(3, dst.size());
  for (size_t i = 0; i < src.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = src[i];
    b.col(static_cast<Eigen::Index>(i)) = dst[i];
  }
  const Mat4 m = Eigen::umeyama(a, b, options.with_scale);
  if (!m.allFinite()) return Error("rigid fit: the solver did not converge (degenerate points)");
  RigidFit fit;
  const Mat3 sr = m.topLeftCorner<3, 3>();
  fit.scale = options.with_scale ? std::cbrt(sr.determinant()) : 1.0;
  if (!(fit.scale > 0)) return Error("rigid fit: non-positive scale (mirrored point sets?)");
  fit.transform.linear() = sr / fit.scale;
  fit.transform.translation() = m.topRightCorner<3, 1>();
  double sum2 = 0;
  for (size_t i = 0; i < src.size(); ++i) {
    const double e = (fit.apply(src[i]) - dst[i]).norm();
    fit.residual_m.push_back(e);
    sum2 += e * e;
    fit.max_m = std::max(fit.max_m, e);
  }
  fit.rms_m = std::sqrt(sum2 / static_cast<double>(src.size()));
  return fit;
}

}  // namespace fog::calibration
