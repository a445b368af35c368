#include <gtest/gtest.h>

#include "fog/core/units.hpp"
#include "fog/test/support.hpp"
#include "fog/touch/placement.hpp"
#include "fog/touch/touch_calibration.hpp"

namespace fog::touch {
namespace {

TEST(Placement, ZeroDegAxisLiesAtRotationMinus90) {
  // Scanner at the film's top-left corner looking down (-90 deg): its 0-deg axis points at -180
  // (S's -x), its straight-ahead axis at S's -y.
  Placement p{{-1.0, 0.75}, -90.0, 0.0};
  auto map = ScanToScreen::from_placement(p);
  Vec2 ahead = map.to_screen({0.0, 1.0});
  EXPECT_NEAR(ahead.x(), -1.0, 1e-12);
  EXPECT_NEAR(ahead.y(), -0.25, 1e-12);
  Vec2 right = map.to_screen({1.0, 0.0});
  EXPECT_NEAR(right.x(), -2.0, 1e-12);
  EXPECT_NEAR(right.y(), 0.75, 1e-12);
  Vec2 back = map.to_scanner(right);
  EXPECT_NEAR(back.x(), 1.0, 1e-12);
  EXPECT_NEAR(back.y(), 0.0, 1e-12);
}

TEST(Placement, NinetyDegIsScreenAligned) {
  auto map = ScanToScreen::from_placement({{0.5, -0.75}, 90.0, 0.0});
  Vec2 q = map.to_screen({0.2, 0.3});
  EXPECT_NEAR(q.x(), 0.7, 1e-12);
  EXPECT_NEAR(q.y(), -0.45, 1e-12);
}

TEST(TouchCalibration, RoundTrips) {
  test::TempDir dir;
  TouchCalibration cal;
  cal.scan_to_screen << 0.9, -0.1, 0.3, 0.05, 1.1, -0.7, 0.001, 0.002, 1.0;
  cal.scanner = "/dev/ttyUSB0";
  cal.film_size_m = {2.0, 1.5};
  cal.rms_residual_m = 0.004;
  cal.max_residual_m = 0.009;
  cal.points = 9;
  cal.created_utc = "2026-12-12T00:00:00Z";
  ASSERT_TRUE(save_touch_calibration(cal, dir / "touch.json"));
  auto back = load_touch_calibration(dir / "touch.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->scan_to_screen, cal.scan_to_screen);
  EXPECT_EQ(back->scanner, cal.scanner);
  EXPECT_EQ(back->film_size_m, cal.film_size_m);
  EXPECT_EQ(back->points, 9);
  EXPECT_DOUBLE_EQ(back->rms_residual_m, 0.004);
}

TEST(TouchCalibration, ErrorsNameFileAndField) {
  auto r = parse_touch_calibration(R"({"version": 1, "homography": [[1,0,0],[0,1,0]]})", "cal.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cal.json: homography"), std::string::npos) << r.error().message;

  r = parse_touch_calibration(R"({"version": 1, "homography": [[1,0,0],[2,0,0],[0,0,1]]})", "cal.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("not invertible"), std::string::npos) << r.error().message;

  r = parse_touch_calibration(R"({"version": 2, "homography": [[1,0,0],[0,1,0],[0,0,1]]})", "cal.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cal.json: version"), std::string::npos) << r.error().message;

  r = parse_touch_calibration(R"({"version": 1, "homografy": []})", "cal.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("did you mean \"homography\""), std::string::npos) << r.error().message;

  r = parse_touch_calibration("{\"version\": 1,\n \"homography\": [", "cal.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cal.json:2:"), std::string::npos) << r.error().message;

  EXPECT_FALSE(load_touch_calibration("/nonexistent/cal.json"));
}

}  // namespace
}  // namespace fog::touch
