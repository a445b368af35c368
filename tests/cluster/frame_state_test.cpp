// The frame-state codec: round trips, and every truncation, corruption and over-limit count of an
// encoded state gives an error naming the byte offset (never a crash).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <limits>

#include "fog/cluster/frame_state.hpp"
#if defined(FOG_TEST_WITH_MPI)
#include "fog/cluster/cluster_sync.hpp"
#endif

namespace fog::cluster {
namespace {

FrameState sample_state() {
  FrameState s;
  s.frame = 123456789012ull;
  s.time_s = 2057.25;
  s.viewers = {{1, Vec3(0.5, 1.6, 2.0), 0.063}, {4, Vec3(-1.0, 1.7, -0.4), 0}};
  s.views = {{0, Vec3(0, 0, 2), 1.0, 0}, {3, Vec3(0.2, -0.1, -1.5), 0.25, 0.07}};
  ModelPose p;
  p.affine[3] = 0.5;
  p.visible = false;
  s.models = {ModelPose{}, p};
  s.scene_index = 2;
  TouchState touch;
  touch.id = 17;
  touch.film = 2;
  touch.side = Side::kBack;
  touch.position_m = Vec2(0.3, -0.2);
  touch.viewer_id = 4;
  touch.phase = 1;
  touch.eye_m = Vec3(0.1, 1.5, -1.2);
  touch.stamp_s = 2057.2;
  touch.model = 1;
  touch.hit_m = Vec3(0.2, 0.1, 0.3);
  touch.hit_model = Vec3(-0.5, 0.25, 2);
  s.touches = {touch};
  FilmPlan plan;
  plan.tracked_side = 1;
  plan.views[1].eye_m = Vec3(0.2, 0.1, -1.4);
  plan.views[1].source = 0;
  plan.views[1].owner = 4;
  plan.views[1].easing = true;
  s.plans = {plan, FilmPlan{}};
  s.keys = {8, 0};
  s.hud_visible = true;
  s.hud = {"fogscreen  scene \"a\"", "", "viewer 4 back owner"};
  s.load_scene_index = 3;
  s.load_generation = 9;
  s.quit = true;
  return s;
}

TEST(FrameState, RoundTripsEveryField) {
  const FrameState s = sample_state();
  auto bytes = encode_frame_state(s);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  auto back = decode_frame_state(*bytes);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_TRUE(*back == s);
  auto empty = decode_frame_state(*encode_frame_state(FrameState{}));
  ASSERT_TRUE(empty.ok()) << empty.error().message;
  EXPECT_TRUE(*empty == FrameState{});
}

TEST(FrameState, EveryTruncationIsAnErrorWithAnOffset) {
  auto bytes = *encode_frame_state(sample_state());
  for (size_t n = 0; n < bytes.size(); ++n) {
    auto r = decode_frame_state(std::span<const uint8_t>(bytes.data(), n));
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_NE(r.error().message.find("frame state: offset "), std::string::npos) << r.error().message;
  }
  bytes.push_back(0);
  auto r = decode_frame_state(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("offset 8: payload length"), std::string::npos) << r.error().message;
}

TEST(FrameState, CorruptionIsNamed) {
  const auto good = *encode_frame_state(sample_state());
  auto bytes = good;
  bytes[0] = 'X';
  EXPECT_NE(decode_frame_state(bytes).error().message.find("offset 0: not a frame state"), std::string::npos);
  bytes = good;
  bytes[4] = 3;
  EXPECT_NE(decode_frame_state(bytes).error().message.find("offset 4: version 3"), std::string::npos);
  // The viewer count (offset 12 + 8 + 8 = 28) over its limit.
  bytes = good;
  bytes[28] = 0xff;
  bytes[29] = 0xff;
  auto r = decode_frame_state(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("offset 28: viewer count 65535 is over the limit"), std::string::npos)
      << r.error().message;
  // time_s (offset 20) not finite.
  bytes = good;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(bytes.data() + 20, &nan, 8);
  r = decode_frame_state(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("offset 20: time_s is not a finite number"), std::string::npos) << r.error().message;
  // The quit flag (last byte) neither 0 nor 1.
  bytes = good;
  bytes.back() = 7;
  r = decode_frame_state(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("offset " + std::to_string(good.size() - 1) + ": quit must be 0 or 1"),
            std::string::npos)
      << r.error().message;
  // Every single-byte flip either decodes or errors; none crashes.
  for (size_t i = 0; i < good.size(); ++i) {
    bytes = good;
    bytes[i] ^= 0x5a;
    (void)decode_frame_state(bytes);
  }
}

TEST(FrameState, LimitsAreEnforcedOnBothSides) {
  FrameState s;
  s.touches.resize(kMaxTouches + 1);
  auto e = encode_frame_state(s);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("touches 257 is over the limit of 256"), std::string::npos) << e.error().message;
  const auto bytes = *encode_frame_state(sample_state());
  EXPECT_FALSE(encode_frame_state(sample_state(), 16).ok());
  auto d = decode_frame_state(bytes, 16);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("over the limit of 16"), std::string::npos) << d.error().message;
}

TEST(FrameState, TheFuzzersSeedIsAStateOfThisVersion) {
  // fuzz_frame_state starts from it: a seed of an older version would only reach the version check.
  std::ifstream in(std::string(FOG_SOURCE_DIR) + "/tests/cluster/fuzz_seeds/frame_state/frame.bin", std::ios::binary);
  ASSERT_TRUE(in.good());
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto state = decode_frame_state(bytes);
  ASSERT_TRUE(state.ok()) << state.error().message;
  EXPECT_FALSE(state->plans.empty());
  EXPECT_FALSE(state->hud.empty());
}

#if defined(FOG_TEST_WITH_MPI)
TEST(FrameState, ClusterOptionsComeFromTheSiteSection) {
  scenes::ClusterConfig c;
  c.frame_timeout_s = 0.75;
  c.startup_timeout_s = 30;
  const ClusterOptions o = cluster_options(c);
  EXPECT_DOUBLE_EQ(o.frame_timeout_s, 0.75);
  EXPECT_DOUBLE_EQ(o.startup_timeout_s, 30);
}
#endif

}  // namespace
}  // namespace fog::cluster
