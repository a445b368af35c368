// Projection math of the two-sided fog screen: Kooima's generalized perspective projection for the
// front and back views (DESIGN.md "Two-sided head-tracked rendering"), stereo eye placement, and the
// output mapping (mirror_x + corner-pin homography) from a view image to a projector image.
// Pure functions on value types: thread-safe, no GL.
#pragma once

#include <array>
#include <optional>

#include "fog/core/geometry.hpp"
#include "fog/core/side.hpp"

namespace fog::viewer {

// The film rectangle as one view sees it: Kooima's pa, pb, pc (lower-left, lower-right, upper-left
// as seen by that side's viewer), metres in the screen frame S.
struct ScreenCorners {
  Vec3 pa, pb, pc;
  Vec3 right() const;   // vr: unit vector along the view's horizontal axis (+x front, -x back)
  Vec3 up() const;      // vu
  Vec3 normal() const;  // vn: towards the view's viewer (+z front, -z back)
};
ScreenCorners view_corners(Side side, double width_m, double height_m);

// An off-axis frustum from one eye through the film rectangle.
struct Frustum {
  Vec3 eye_m = Vec3::Zero();
  // glFrustum extents on the near plane (metres, in the eye's screen-aligned frame).
  double left = 0, right = 0, bottom = 0, top = 0, near_m = 0, far_m = 0;
  double eye_distance_m = 0;           // eye to the film plane along the view normal
  Mat4 view = Mat4::Identity();        // S -> eye frame (x = vr, y = vu, z = vn), OpenGL convention
  Mat4 projection = Mat4::Identity();  // eye frame -> clip, OpenGL glFrustum convention
  Mat4 view_projection() const { return projection * view; }
};

// Smallest eye distance to the film plane the projection accepts; closer (or wrong-side) eyes are
// moved out to it along the view normal, because the frustum degenerates on the film.
inline constexpr double kMinEyeDistanceM = 1e-3;

// Kooima's generalized perspective projection. `near_m`/`far_m` are clip distances from the eye
// along the view normal (near_m > 0, far_m > near_m). An eye closer than kMinEyeDistanceM to the
// film, or on the wrong side, is clamped to that distance on the view's side (never fails).
Frustum off_axis_frustum(const ScreenCorners& corners, const Vec3& eye_m, double near_m, double far_m);

// Where a point of S lands in a view image of width_px x height_px: continuous pixel coordinates
// with the origin at the image's top-left corner (pixel (i, j) covers [i, i+1) x [j, j+1)).
// nullopt when the point is behind the eye or outside the near/far range. Points outside the film
// rectangle project outside [0, width) x [0, height).
std::optional<Vec2> project_to_pixel(const Frustum& frustum, const Vec3& point_m, int width_px, int height_px);
// The inverse for picking: the ray from the eye through a view-image pixel position, as a unit
// direction in S.
Vec3 pixel_ray(const Frustum& frustum, const Vec2& pixel, int width_px, int height_px);

// Stereo eyes: the tracked eye midpoint moved by -ipd/2 (left) and +ipd/2 (right) along the view's
// horizontal axis, so both frusta stay parallel and asymmetric (never toe-in).
std::array<Vec3, 2> stereo_eyes(const ScreenCorners& corners, const Vec3& midpoint_m, double ipd_m);

// Maps a view image onto an output (projector) image: first mirror_x (x -> width - x), then the
// corner-pin homography that sends the image corners top-left, top-right, bottom-right, bottom-left
// to `corners_px` (output pixels, origin top-left). Without a warp the homography is the identity.
class OutputMapping {
 public:
  OutputMapping() = default;
  // `width_px`/`height_px`: size of the output (the view is rendered at the same size).
  // Degenerate corners (three collinear) make the warp the identity and ok() false.
  OutputMapping(int width_px, int height_px, bool mirror_x,
                const std::optional<std::array<std::array<double, 2>, 4>>& corners_px);

  bool ok() const { return ok_; }
  bool identity() const { return !mirror_x_ && !warped_; }
  // View-image pixel position -> output pixel position (continuous, top-left origin).
  Vec2 view_to_output(const Vec2& view_px) const;
  // Output pixel position -> view-image position; nullopt where the output shows nothing.
  std::optional<Vec2> output_to_view(const Vec2& output_px) const;
  // Output pixel -> mirrored-image pixel homography (what the warp pass evaluates per fragment).
  const Mat3& inverse_homography() const { return inverse_; }
  bool mirror_x() const { return mirror_x_; }
  int width_px() const { return width_; }
  int height_px() const { return height_; }

 private:
  int width_ = 0, height_ = 0;
  bool mirror_x_ = false;
  bool warped_ = false;
  bool ok_ = true;
  Mat3 forward_ = Mat3::Identity();
  Mat3 inverse_ = Mat3::Identity();
};

// The homography taking src[i] to dst[i] (four point pairs, no three collinear); nullopt when
// degenerate.
std::optional<Mat3> homography_from_points(const std::array<Vec2, 4>& src, const std::array<Vec2, 4>& dst);

}  // namespace fog::viewer
