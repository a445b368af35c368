#include "fog/core/geometry.hpp"

#include <gtest/gtest.h>

#include "fog/core/units.hpp"

namespace fog {
namespace {

TEST(Geometry, Pose2ComposeInverse) {
  Pose2 a{1, 2, 0.5}, b{-0.3, 0.7, -1.2};
  Pose2 c = a.compose(b).compose(b.inverse());
  EXPECT_NEAR(c.x, a.x, 1e-12);
  EXPECT_NEAR(c.y, a.y, 1e-12);
  EXPECT_NEAR(c.theta, a.theta, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
}

TEST(Geometry, EulerOrderXThenYThenZ) {
  Isometry3 t = make_transform(Vec3(0, 0, 0), Vec3(90, 0, 90));
  // x first: +y -> +z; then z (90): +z stays +z.
  Vec3 p = t * Vec3(0, 1, 0);
  EXPECT_NEAR(p.z(), 1.0, 1e-12);
  // +x: x rotation leaves it, z rotation turns it to +y.
  Vec3 q = t * Vec3(1, 0, 0);
  EXPECT_NEAR(q.y(), 1.0, 1e-12);
}

}  // namespace
}  // namespace fog
