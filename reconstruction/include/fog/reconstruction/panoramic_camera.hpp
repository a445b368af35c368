// The panoramic (catadioptric) camera C1: a camera looking up into a radially symmetric mirror.
// Elevation above the horizon is a cubic polynomial of the image radius (about -62.5 deg at the
// inner edge of the mirror ring to +52.5 deg at the outer edge), azimuth is the angle in the image.
// Used by the laser flow (texturing) and the stereo flow (epipolar geometry between panoramas).
#pragma once

#include <array>
#include <optional>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog::reconstruction {

// Camera frame: origin at the mirror's single effective viewpoint, +z up along the mirror axis,
// +x toward azimuth 0 (the cart's forward direction when mounted unrotated), +y to the left.
// Image coordinates: u to the right, v down, in pixels; the centre of the top-left pixel is (0, 0).
struct PanoramicCameraModel {
  int width_px = 1000;  // image size
  int height_px = 1000;
  double center_u_px = 499.5;  // image of the mirror axis
  double center_v_px = 499.5;
  // elevation(r) = c[0] + c[1] r + c[2] r^2 + c[3] r^3, r = image radius in pixels, radians.
  // Must be strictly increasing on [min_radius_px, max_radius_px] (validate() checks it).
  std::array<double, 4> elevation_coeffs{0, 0, 0, 0};
  double min_radius_px = 80;      // inner edge of the mirror ring (camera's own reflection inside)
  double max_radius_px = 490;     // outer edge of the mirror ring
  double azimuth_offset_rad = 0;  // azimuth of the image direction +u (v = centre)
  // A mirror flips the image: true = azimuth grows clockwise in the image (as a real mirror shows
  // it), false = counter-clockwise (v up).
  bool mirrored = true;

  // The model used by the simulator: the ring [0.08, 0.49] x width, elevation -62.5..+52.5 deg with
  // a mild cubic (a real mirror profile is not linear in the radius).
  static PanoramicCameraModel make_default(int width_px = 1000, int height_px = 1000);

  // Checks sizes, ring radii, and that elevation is strictly increasing over the ring. The error
  // names the offending field ("elevation_coeffs", "max_radius_px").
  Status validate() const;

  double elevation_at_radius(double radius_px) const;
  double min_elevation_rad() const { return elevation_at_radius(min_radius_px); }
  double max_elevation_rad() const { return elevation_at_radius(max_radius_px); }

  // Unit ray in the camera frame through pixel (u, v); nullopt outside the mirror ring.
  std::optional<Vec3> pixel_to_ray(double u_px, double v_px) const;
  // Pixel (u, v) where a direction in the camera frame (any length > 0) is imaged; nullopt when
  // its elevation lies outside the mirror's field of view. Inverts the cubic by safeguarded Newton
  // iteration (accurate to 1e-9 px). Thread-safe (const).
  std::optional<Vec2> ray_to_pixel(const Vec3& direction) const;
};

}  // namespace fog::reconstruction
