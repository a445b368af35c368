// CARMEN scans (read by core) turned into the planar point sets the localization matches.
#include <cmath>

#include <gtest/gtest.h>

#include "fog/reconstruction/localization.hpp"

namespace fog::reconstruction {
namespace {

TEST(PlanarScan, PlanarScansDropNoReturnsAndFarReadings) {
  CarmenScan s;
  s.range_m = {0.05f, 1.0f, 81.91f, 50.0f, 2.0f};
  s.start_angle_rad = -M_PI / 2;
  s.angle_step_rad = M_PI / 4;
  std::vector<PlanarScan> p = planar_scans({s});
  ASSERT_EQ(p.size(), 1u);
  ASSERT_EQ(p[0].points.size(), 2u);  // 0.05 is the robot, 81.91 none, 50 beyond max_range_m
  EXPECT_NEAR(p[0].points[0].x(), std::cos(-M_PI / 4), 1e-12);
  EXPECT_NEAR(p[0].points[1].y(), 2.0, 1e-6);
}

}  // namespace
}  // namespace fog::reconstruction
