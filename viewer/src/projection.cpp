#include "fog/viewer/projection.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace fog::viewer {

Vec3 ScreenCorners::right() const { return (pb - pa).normalized(); }
Vec3 ScreenCorners::up() const { return (pc - pa).normalized(); }
Vec3 ScreenCorners::normal() const { return right().cross(up()).normalized(); }

ScreenCorners view_corners(Side side, double width_m, double height_m) {
  const double hw = width_m / 2, hh = height_m / 2;
  if (side == Side::kFront) return {{-hw, -hh, 0}, {hw, -hh, 0}, {-hw, hh, 0}};
  return {{hw, -hh, 0}, {-hw, -hh, 0}, {hw, hh, 0}};
}

Frustum off_axis_frustum(const ScreenCorners& corners, const Vec3& eye_m, double near_m, double far_m) {
  const Vec3 vr = corners.right(), vu = corners.up(), vn = corners.normal();
  Vec3 pe = eye_m;
  const double height_above_plane = vn.dot(pe - corners.pa);
  if (height_above_plane < kMinEyeDistanceM) pe += vn * (kMinEyeDistanceM - height_above_plane);

  const Vec3 va = corners.pa - pe, vb = corners.pb - pe, vc = corners.pc - pe;
  const double d = -vn.dot(va);
  const double scale = near_m / d;

  Frustum f;
  f.eye_m = pe;
  f.eye_distance_m = d;
  f.near_m = near_m;
  f.far_m = far_m;
  f.left = vr.dot(va) * scale;
  f.right = vr.dot(vb) * scale;
  f.bottom = vu.dot(va) * scale;
  f.top = vu.dot(vc) * scale;

  Mat4 rotation = Mat4::Identity();
  rotation.block<1, 3>(0, 0) = vr.transpose();
  rotation.block<1, 3>(1, 0) = vu.transpose();
  rotation.block<1, 3>(2, 0) = vn.transpose();
  Mat4 translation = Mat4::Identity();
  translation.block<3, 1>(0, 3) = -pe;
  f.view = rotation * translation;

  const double l = f.left, r = f.right, b = f.bottom, t = f.top, n = near_m, fa = far_m;
  Mat4 p = Mat4::Zero();
  p(0, 0) = 2 * n / (r - l);
  p(0, 2) = (r + l) / (r - l);
  p(1, 1) = 2 * n / (t - b);
  p(1, 2) = (t + b) / (t - b);
  p(2, 2) = -(fa + n) / (fa - n);
  p(2, 3) = -2 * fa * n / (fa - n);
  p(3, 2) = -1;
  f.projection = p;
  return f;
}

std::optional<Vec2> project_to_pixel(const Frustum& frustum, const Vec3& point_m, int width_px, int height_px) {
  const Eigen::Vector4d eye = frustum.view * point_m.homogeneous();
  const double depth = -eye.z();
  if (depth < frustum.near_m || depth > frustum.far_m) return std::nullopt;
  const Eigen::Vector4d clip = frustum.projection * eye;
  const double x_ndc = clip.x() / clip.w(), y_ndc = clip.y() / clip.w();
  return Vec2((x_ndc + 1) / 2 * width_px, (1 - y_ndc) / 2 * height_px);
}

Vec3 pixel_ray(const Frustum& frustum, const Vec2& pixel, int width_px, int height_px) {
  const double x = frustum.left + (frustum.right - frustum.left) * pixel.x() / width_px;
  const double y = frustum.top - (frustum.top - frustum.bottom) * pixel.y() / height_px;
  const Vec3 dir_eye(x, y, -frustum.near_m);
  const Mat3 rotation = frustum.view.block<3, 3>(0, 0);
  return (rotation.transpose() * dir_eye).normalized();
}

std::array<Vec3, 2> stereo_eyes(const ScreenCorners& corners, const Vec3& midpoint_m, double ipd_m) {
  const Vec3 half = corners.right() * (ipd_m / 2);
  return {midpoint_m - half, midpoint_m + half};
}

std::optional<Mat3> homography_from_points(const std::array<Vec2, 4>& src, const std::array<Vec2, 4>& dst) {
  // Direct linear transform with h33 = 1: two equations per correspondence, eight unknowns.
  Eigen::Matrix<double, 8, 8> a;
  Eigen::Matrix<double, 8, 1> rhs;
  for (int i = 0; i < 4; ++i) {
    const double x = src[i].x(), y = src[i].y(), u = dst[i].x(), v = dst[i].y();
    a.row(2 * i) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    a.row(2 * i + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    rhs(2 * i) = u;
    rhs(2 * i + 1) = v;
  }
  Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(a);
  if (lu.rank() < 8) return std::nullopt;
  const Eigen::Matrix<double, 8, 1> h = lu.solve(rhs);
  Mat3 m;
  m << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  if (!m.allFinite() || std::abs(m.determinant()) < 1e-12) return std::nullopt;
  return m;
}

namespace {
Vec2 apply_homography(const Mat3& h, const Vec2& p) {
  const Vec3 q = h * p.homogeneous();
  return q.hnormalized();
}
}  // namespace

OutputMapping::OutputMapping(int width_px, int height_px, bool mirror_x,
                             const std::optional<std::array<std::array<double, 2>, 4>>& corners_px)
    : width_(width_px), height_(height_px), mirror_x_(mirror_x) {
  if (!corners_px) return;
  const double w = width_px, h = height_px;
  const std::array<Vec2, 4> src{Vec2(0, 0), Vec2(w, 0), Vec2(w, h), Vec2(0, h)};
  std::array<Vec2, 4> dst;
  for (int i = 0; i < 4; ++i) dst[i] = Vec2((*corners_px)[i][0], (*corners_px)[i][1]);
  const auto forward = homography_from_points(src, dst);
  if (!forward) {
    ok_ = false;
    return;
  }
  // A corner pin that folds the image over itself is not a projector placement.
  for (int i = 0; i < 4; ++i) {
    const Vec2 e1 = dst[(i + 1) % 4] - dst[i], e2 = dst[(i + 2) % 4] - dst[(i + 1) % 4];
    if (e1.x() * e2.y() - e1.y() * e2.x() <= 0) {
      ok_ = false;
      return;
    }
  }
  forward_ = *forward;
  inverse_ = forward_.inverse();
  warped_ = true;
}

Vec2 OutputMapping::view_to_output(const Vec2& view_px) const {
  const Vec2 mirrored = mirror_x_ ? Vec2(width_ - view_px.x(), view_px.y()) : view_px;
  return warped_ ? apply_homography(forward_, mirrored) : mirrored;
}

std::optional<Vec2> OutputMapping::output_to_view(const Vec2& output_px) const {
  Vec2 mirrored = output_px;
  if (warped_) {
    const Vec3 q = inverse_ * output_px.homogeneous();
    if (q.z() <= 0) return std::nullopt;
    mirrored = q.hnormalized();
  }
  if (mirrored.x() < 0 || mirrored.y() < 0 || mirrored.x() > width_ || mirrored.y() > height_) return std::nullopt;
  return mirror_x_ ? Vec2(width_ - mirrored.x(), mirrored.y()) : mirrored;
}

}  // namespace fog::viewer
