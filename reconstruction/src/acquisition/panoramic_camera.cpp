#include "fog/reconstruction/panoramic_camera.hpp"

#include <algorithm>
#include <cmath>

#include "fog/core/units.hpp"

namespace fog::reconstruction {
namespace {

// Field of view of the mirror used on the cart (the source paper's numbers).
constexpr double kDefaultMaxElevationDeg = 52.5;
constexpr double kDefaultMinElevationDeg = -62.5;
// Shape of the default profile in the normalised ring coordinate s in [0, 1]: p(s) = 0.8 s +
// 0.3 s^2 - 0.1 s^3, p(0) = 0, p(1) = 1, p' >= 0.8 > 0 (monotone, mildly non-linear).
constexpr double kShape1 = 0.8, kShape2 = 0.3, kShape3 = -0.1;
constexpr double kRingInner = 0.08, kRingOuter = 0.49;  // fractions of the smaller image side
constexpr double kRayTolerancePx = 1e-9;
constexpr int kMaxNewtonSteps = 60;

double derivative(const std::array<double, 4>& c, double r) { return c[1] + 2 * c[2] * r + 3 * c[3] * r * r; }

}  // namespace

PanoramicCameraModel PanoramicCameraModel::make_default(int width_px, int height_px) {
  PanoramicCameraModel m;
  m.width_px = width_px;
  m.height_px = height_px;
  m.center_u_px = (width_px - 1) * 0.5;
  m.center_v_px = (height_px - 1) * 0.5;
  double side = std::min(width_px, height_px);
  m.min_radius_px = kRingInner * side;
  m.max_radius_px = kRingOuter * side;
  double e0 = deg_to_rad(kDefaultMinElevationDeg);
  double span = deg_to_rad(kDefaultMaxElevationDeg) - e0;
  // Substitute s = alpha r + beta into e0 + span p(s) and collect powers of r.
  double alpha = 1.0 / (m.max_radius_px - m.min_radius_px);
  double beta = -m.min_radius_px * alpha;
  double k1 = kShape1 * span, k2 = kShape2 * span, k3 = kShape3 * span;
  m.elevation_coeffs[0] = e0 + k1 * beta + k2 * beta * beta + k3 * beta * beta * beta;
  m.elevation_coeffs[1] = k1 * alpha + 2 * k2 * alpha * beta + 3 * k3 * alpha * beta * beta;
  m.elevation_coeffs[2] = k2 * alpha * alpha + 3 * k3 * alpha * alpha * beta;
  m.elevation_coeffs[3] = k3 * alpha * alpha * alpha;
  return m;
}

Status PanoramicCameraModel::validate() const {
  if (width_px <= 0 || height_px <= 0) return Error("width_px/height_px: image size must be positive");
  if (!(min_radius_px >= 0) || !std::isfinite(min_radius_px)) return Error("min_radius_px: must be >= 0");
  if (!(max_radius_px > min_radius_px) || !std::isfinite(max_radius_px)) {
    return Error("max_radius_px: must be larger than min_radius_px");
  }
  for (double c : elevation_coeffs) {
    if (!std::isfinite(c)) return Error("elevation_coeffs: coefficients must be finite");
  }
  // The derivative is a quadratic: its minimum over the ring is at an end or at its vertex.
  double lowest = std::min(derivative(elevation_coeffs, min_radius_px), derivative(elevation_coeffs, max_radius_px));
  if (elevation_coeffs[3] != 0) {
    double vertex = -elevation_coeffs[2] / (3 * elevation_coeffs[3]);
    if (vertex > min_radius_px && vertex < max_radius_px) {
      lowest = std::min(lowest, derivative(elevation_coeffs, vertex));
    }
  }
  if (!(lowest > 0)) {
    return Error(
        "elevation_coeffs: elevation must increase strictly with the radius over [min_radius_px, max_radius_px]");
  }
  if (min_elevation_rad() <= -kPi / 2 || max_elevation_rad() >= kPi / 2) {
    return Error("elevation_coeffs: elevation must stay within (-90, 90) degrees over the ring");
  }
  return Status::Ok();
}

double PanoramicCameraModel::elevation_at_radius(double r) const {
  const auto& c = elevation_coeffs;
  return c[0] + r * (c[1] + r * (c[2] + r * c[3]));
}

std::optional<Vec3> PanoramicCameraModel::pixel_to_ray(double u_px, double v_px) const {
  double du = u_px - center_u_px, dv = v_px - center_v_px;
  double r = std::hypot(du, dv);
  if (r < min_radius_px || r > max_radius_px) return std::nullopt;
  double image_angle = mirrored ? std::atan2(dv, du) : std::atan2(-dv, du);
  double azimuth = image_angle + azimuth_offset_rad;
  double elevation = elevation_at_radius(r);
  double ce = std::cos(elevation);
  return Vec3(ce * std::cos(azimuth), ce * std::sin(azimuth), std::sin(elevation));
}

std::optional<Vec2> PanoramicCameraModel::ray_to_pixel(const Vec3& d) const {
  double horizontal = std::hypot(d.x(), d.y());
  if (!(horizontal > 0 || d.z() != 0)) return std::nullopt;
  double elevation = std::atan2(d.z(), horizontal);
  double lo = min_radius_px, hi = max_radius_px;
  double e_lo = elevation_at_radius(lo), e_hi = elevation_at_radius(hi);
  if (elevation < e_lo || elevation > e_hi) return std::nullopt;
  // Newton on the monotone cubic, falling back to bisection whenever a step leaves the bracket.
  double r = lo + (hi - lo) * (elevation - e_lo) / (e_hi - e_lo);
  for (int i = 0; i < kMaxNewtonSteps; ++i) {
    double f = elevation_at_radius(r) - elevation;
    if (f > 0) {
      hi = r;
    } else {
      lo = r;
    }
    double step = f / derivative(elevation_coeffs, r);
    double next = r - step;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - r) < kRayTolerancePx) {
      r = next;
      break;
    }
    r = next;
  }
  double image_angle = std::atan2(d.y(), d.x()) - azimuth_offset_rad;
  double du = r * std::cos(image_angle);
  double dv = mirrored ? r * std::sin(image_angle) : -r * std::sin(image_angle);
  return Vec2(center_u_px + du, center_v_px + dv);
}

}  // namespace fog::reconstruction
