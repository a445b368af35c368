#include "fog/core/eye_path.hpp"

#include <gtest/gtest.h>

namespace fog {
namespace {

TEST(EyePath, LinearAndSplinePassThroughKeys) {
  const char* text = R"({"version": 1, "interpolation": "spline",
    "keys": [{"t": 0, "eye_m": [0, 0, 2]}, {"t": 1, "eye_m": [1, 0, 1]}, {"t": 3, "eye_m": [0, 0, -2]}]})";
  auto path = parse_eye_path(text, "p.json");
  ASSERT_TRUE(path.ok()) << path.error().message;
  EXPECT_NEAR((path->at(1.0) - Vec3(1, 0, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((path->at(10.0) - Vec3(0, 0, -2)).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(path->duration_s(), 3.0);
  EyePath lin({{0, Vec3(0, 0, 0)}, {2, Vec3(2, 0, 0)}}, EyePath::Interpolation::kLinear, false);
  EXPECT_NEAR(lin.at(0.5).x(), 0.5, 1e-12);
}

TEST(EyePath, RejectsNonIncreasingTimesAndBadFields) {
  auto path = parse_eye_path(
      R"({"keys": [{"t": 1, "eye_m": [0,0,1]}, {"t": 1, "eye_m": [0,0,2]}, {"t": 2, "eye": 3}]})", "bad.json");
  ASSERT_FALSE(path.ok());
  const auto& m = path.error().message;
  EXPECT_NE(m.find("bad.json: keys[1].t: times must increase"), std::string::npos) << m;
  EXPECT_NE(m.find("keys[2].eye_m: required field is missing"), std::string::npos) << m;
  EXPECT_NE(m.find("keys[2].eye: unknown field"), std::string::npos) << m;
}

}  // namespace
}  // namespace fog
