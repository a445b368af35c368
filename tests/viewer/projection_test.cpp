// Kooima frusta against hand-computed extents, projection of known points to pixels, stereo eye
// placement, and the output mapping (mirror + corner pin).
#include "fog/viewer/projection.hpp"

#include <gtest/gtest.h>

namespace fog::viewer {
namespace {

constexpr double kW = 2.0, kH = 1.5;

TEST(Projection, CornersOfBothViews) {
  const auto front = view_corners(Side::kFront, kW, kH);
  EXPECT_TRUE(front.pa.isApprox(Vec3(-1, -0.75, 0)));
  EXPECT_TRUE(front.right().isApprox(Vec3(1, 0, 0)));
  EXPECT_TRUE(front.normal().isApprox(Vec3(0, 0, 1)));
  const auto back = view_corners(Side::kBack, kW, kH);
  EXPECT_TRUE(back.pa.isApprox(Vec3(1, -0.75, 0)));
  EXPECT_TRUE(back.pb.isApprox(Vec3(-1, -0.75, 0)));
  EXPECT_TRUE(back.pc.isApprox(Vec3(1, 0.75, 0)));
  EXPECT_TRUE(back.right().isApprox(Vec3(-1, 0, 0)));
  EXPECT_TRUE(back.up().isApprox(Vec3(0, 1, 0)));
  EXPECT_TRUE(back.normal().isApprox(Vec3(0, 0, -1)));
}

TEST(Projection, CentredEyeGivesSymmetricFrustum) {
  const auto f = off_axis_frustum(view_corners(Side::kFront, kW, kH), Vec3(0, 0, 2), 1.0, 100.0);
  EXPECT_NEAR(f.left, -0.5, 1e-12);
  EXPECT_NEAR(f.right, 0.5, 1e-12);
  EXPECT_NEAR(f.bottom, -0.375, 1e-12);
  EXPECT_NEAR(f.top, 0.375, 1e-12);
  EXPECT_NEAR(f.eye_distance_m, 2.0, 1e-12);
  EXPECT_NEAR(f.projection(0, 0), 2.0 / 1.0, 1e-12);  // 2n / (r - l)
  EXPECT_NEAR(f.projection(0, 2), 0.0, 1e-12);
}

TEST(Projection, OffCentreFrontEye) {
  // Eye at (0.5, 0.25, 1), n = 1: l = (-1 - 0.5) / 1, r = (1 - 0.5), b = (-0.75 - 0.25), t = 0.75 - 0.25.
  const auto f = off_axis_frustum(view_corners(Side::kFront, kW, kH), Vec3(0.5, 0.25, 1.0), 1.0, 100.0);
  EXPECT_NEAR(f.left, -1.5, 1e-12);
  EXPECT_NEAR(f.right, 0.5, 1e-12);
  EXPECT_NEAR(f.bottom, -1.0, 1e-12);
  EXPECT_NEAR(f.top, 0.5, 1e-12);
  EXPECT_NEAR(f.projection(0, 2), (0.5 - 1.5) / 2.0, 1e-12);  // (r + l) / (r - l)
}

TEST(Projection, OffCentreBackEye) {
  // Seen from behind the viewer's right is -x: an eye at x = +0.5 sits left of the film centre.
  const auto f = off_axis_frustum(view_corners(Side::kBack, kW, kH), Vec3(0.5, 0.25, -1.0), 0.5, 100.0);
  EXPECT_NEAR(f.left, -0.5 * 0.5, 1e-12);
  EXPECT_NEAR(f.right, 1.5 * 0.5, 1e-12);
  EXPECT_NEAR(f.bottom, -1.0 * 0.5, 1e-12);
  EXPECT_NEAR(f.top, 0.5 * 0.5, 1e-12);
  EXPECT_NEAR(f.eye_distance_m, 1.0, 1e-12);
}

// Points on the film land where the film is in the image, whatever the eye: the defining property
// of the generalized perspective projection.
TEST(Projection, FilmPointsLandOnTheirPixelsFromAnyEye) {
  const int w = 640, h = 480;
  for (Side side : {Side::kFront, Side::kBack}) {
    const double s = side == Side::kFront ? 1 : -1;
    for (const Vec3& eye : {Vec3(0, 0, 2), Vec3(1.7, -0.4, 0.3), Vec3(-3, 2, 6), Vec3(0.2, 0.1, 0.02)}) {
      const Vec3 e(eye.x(), eye.y(), s * eye.z());
      const auto f = off_axis_frustum(view_corners(side, kW, kH), e, 0.01, 100.0);
      for (const Vec3& p : {Vec3(-1, -0.75, 0), Vec3(1, 0.75, 0), Vec3(0.3, -0.2, 0), Vec3(-0.9, 0.6, 0)}) {
        const auto px = project_to_pixel(f, p, w, h);
        ASSERT_TRUE(px.has_value());
        const double u = side == Side::kFront ? (p.x() + 1) / 2 : (1 - p.x()) / 2;
        EXPECT_NEAR(px->x(), u * w, 1e-6) << to_string(side) << " eye " << e.transpose() << " p " << p.transpose();
        EXPECT_NEAR(px->y(), (0.75 - p.y()) / 1.5 * h, 1e-6);
      }
    }
  }
}

TEST(Projection, PointBehindFilmAlongTheRayThroughAFilmPoint) {
  const Vec3 eye(0.4, 0.3, 1.5);
  const auto f = off_axis_frustum(view_corners(Side::kFront, kW, kH), eye, 0.05, 100.0);
  const Vec3 on_film(-0.2, 0.1, 0);
  const Vec3 behind = eye + (on_film - eye) * 2.5;
  const auto a = project_to_pixel(f, on_film, 800, 600), b = project_to_pixel(f, behind, 800, 600);
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->x(), b->x(), 1e-6);
  EXPECT_NEAR(a->y(), b->y(), 1e-6);
  const Vec3 ray = pixel_ray(f, *a, 800, 600);
  EXPECT_LT((ray - (on_film - eye).normalized()).norm(), 1e-9);
  EXPECT_FALSE(project_to_pixel(f, eye + Vec3(0, 0, 1), 800, 600).has_value());  // behind the eye
}

TEST(Projection, EyeOnOrBehindTheFilmIsClamped) {
  const auto f = off_axis_frustum(view_corners(Side::kFront, kW, kH), Vec3(0, 0, -0.5), 0.001, 10.0);
  EXPECT_NEAR(f.eye_m.z(), kMinEyeDistanceM, 1e-12);
  EXPECT_TRUE(f.projection.allFinite());
}

TEST(Projection, StereoEyesAlongEachViewsHorizontal) {
  const auto front = stereo_eyes(view_corners(Side::kFront, kW, kH), Vec3(0, 0, 2), 0.064);
  EXPECT_TRUE(front[0].isApprox(Vec3(-0.032, 0, 2)));
  EXPECT_TRUE(front[1].isApprox(Vec3(0.032, 0, 2)));
  const auto back = stereo_eyes(view_corners(Side::kBack, kW, kH), Vec3(0, 0, -2), 0.064);
  EXPECT_TRUE(back[0].isApprox(Vec3(0.032, 0, -2)));  // the back viewer's left is +x
  // Parallel frusta: same view rotation, only the eye differs (never toe-in).
  const auto c = view_corners(Side::kFront, kW, kH);
  const auto l = off_axis_frustum(c, front[0], 0.1, 10), r = off_axis_frustum(c, front[1], 0.1, 10);
  EXPECT_TRUE((l.view.block<3, 3>(0, 0).isApprox(r.view.block<3, 3>(0, 0))));
  EXPECT_GT(l.right - l.left, 0);
  EXPECT_NEAR(l.right - l.left, r.right - r.left, 1e-12);
}

TEST(OutputMapping, IdentityMirrorAndCornerPin) {
  const OutputMapping plain(1000, 500, false, std::nullopt);
  EXPECT_TRUE(plain.identity());
  EXPECT_TRUE(plain.view_to_output(Vec2(10, 20)).isApprox(Vec2(10, 20)));

  const OutputMapping mirrored(1000, 500, true, std::nullopt);
  EXPECT_TRUE(mirrored.view_to_output(Vec2(10, 20)).isApprox(Vec2(990, 20)));
  EXPECT_TRUE(mirrored.output_to_view(Vec2(990, 20))->isApprox(Vec2(10, 20)));

  const std::array<std::array<double, 2>, 4> corners{{{50, 30}, {980, 0}, {1000, 500}, {0, 470}}};
  const OutputMapping warped(1000, 500, true, corners);
  ASSERT_TRUE(warped.ok());
  // The mirrored image's top-left corner is the view's top-right corner.
  EXPECT_TRUE(warped.view_to_output(Vec2(1000, 0)).isApprox(Vec2(50, 30), 1e-9));
  EXPECT_TRUE(warped.view_to_output(Vec2(0, 0)).isApprox(Vec2(980, 0), 1e-9));
  EXPECT_TRUE(warped.view_to_output(Vec2(0, 500)).isApprox(Vec2(1000, 500), 1e-9));
  const Vec2 p(123, 321);
  const auto back = warped.output_to_view(warped.view_to_output(p));
  ASSERT_TRUE(back);
  EXPECT_TRUE(back->isApprox(p, 1e-9));
  EXPECT_FALSE(warped.output_to_view(Vec2(2, 2)).has_value());  // outside the pinned quad
}

TEST(OutputMapping, DegenerateOrFoldedCornersAreRejected) {
  const std::array<std::array<double, 2>, 4> collinear{{{0, 0}, {10, 0}, {20, 0}, {0, 10}}};
  EXPECT_FALSE(OutputMapping(100, 100, false, collinear).ok());
  const std::array<std::array<double, 2>, 4> folded{{{0, 0}, {0, 100}, {100, 100}, {100, 0}}};  // mirrored order
  EXPECT_FALSE(OutputMapping(100, 100, false, folded).ok());
}

}  // namespace
}  // namespace fog::viewer
