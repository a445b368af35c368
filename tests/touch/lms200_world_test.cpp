// The emulator's world file (strict validation) and the ideal ranges it gives; the CARMEN reader.
#include <gtest/gtest.h>

#include <cmath>

#include "fog/test/support.hpp"
#include "fog/touch/lms200_emulator.hpp"

namespace fog::touch {
namespace {

constexpr char kWorld[] = R"({
  // a corridor 2 m ahead, one finger crossing it
  "walls": [[[-3, 2], [3, 2]]],
  "fingers": [{"radius_m": 0.01, "keys": [{"t": 1, "pos_m": [0, 1]}, {"t": 3, "pos_m": [1, 1]}]}],
  "noise_m": 0.004,
  "duration_s": 12,
  "variant": {"fov_deg": 180, "resolution_deg": 1}
})";

TEST(Lms200World, ParsesAllFields) {
  auto w = parse_emulator_world(kWorld, "world.json");
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_EQ(w->walls.size(), 1u);
  EXPECT_EQ(w->walls[0].size(), 2u);
  ASSERT_EQ(w->fingers.size(), 1u);
  EXPECT_DOUBLE_EQ(w->fingers[0].radius_m, 0.01);
  EXPECT_DOUBLE_EQ(w->noise_m, 0.004);
  EXPECT_DOUBLE_EQ(w->duration_s, 12);
  EXPECT_EQ(w->fov_deg, 180);
  EXPECT_DOUBLE_EQ(w->resolution_deg, 1.0);
}

TEST(Lms200World, ErrorsNameFileAndPath) {
  struct Case {
    const char* text;
    const char* expect;
  } cases[] = {
      {R"({"wals": []})", "world.json: wals: unknown field (did you mean \"walls\"?)"},
      {R"({"walls": [[[0, 1]]]})", "walls[0]"},
      {R"({"walls": [[[0, 1], [1, "x"]]]})", "walls[0][1]"},
      {R"({"fingers": [{"radius_m": 0.01, "keys": [{"t": 2, "pos_m": [0, 1]}, {"t": 1, "pos_m": [0, 1]}]}]})",
       "fingers[0].keys[1].t"},
      {R"({"fingers": [{"keys": []}]})", "fingers[0].radius_m"},
      {R"({"variant": {"fov_deg": 180, "resolution_deg": 0.25}})", "variant.resolution_deg"},
      {R"({"variant": {"fov_deg": 120}})", "variant.fov_deg"},
      {R"({"noise_m": -1})", "noise_m"},
      {R"({"walls": )", "world.json:1:"},
  };
  for (const auto& c : cases) {
    auto w = parse_emulator_world(c.text, "world.json");
    ASSERT_FALSE(w) << c.text;
    EXPECT_NE(w.error().message.find(c.expect), std::string::npos) << w.error().message;
  }
}

TEST(Lms200World, FingerInterpolationAndAbsence) {
  Finger f;
  f.keys = {{1, {0, 1}}, {3, {1, 1}}};
  EXPECT_FALSE(f.position(0.5));
  EXPECT_FALSE(f.position(3.5));
  auto p = f.position(2);
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ((*p)[0], 0.5);
  EXPECT_DOUBLE_EQ((*p)[1], 1.0);
}

TEST(Lms200World, SimulatedRangesHitWallsAndFingers) {
  auto w = parse_emulator_world(kWorld, "world.json");
  ASSERT_TRUE(w);
  auto r = simulate_ranges(*w, 0.0, 180, 1.0);
  ASSERT_EQ(r.size(), 181u);
  EXPECT_NEAR(r[90], 2.0, 1e-5);                       // straight ahead
  EXPECT_NEAR(r[45], 2.0 / std::sin(M_PI / 4), 1e-4);  // 45 deg
  EXPECT_TRUE(std::isinf(r[0]));                       // along the wall: no hit
  r = simulate_ranges(*w, 1.0, 180, 1.0);              // finger at (0, 1)
  EXPECT_NEAR(r[90], 0.99, 1e-5);
  auto r100 = simulate_ranges(*w, 0.0, 100, 0.25);
  ASSERT_EQ(r100.size(), 401u);
  EXPECT_NEAR(r100[200], 2.0, 1e-5);  // 40 + 200 * 0.25 = 90 deg
}

}  // namespace
}  // namespace fog::touch
