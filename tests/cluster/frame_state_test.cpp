// The frame-state codec: round trips, and every truncation, corruption and over-limit count of an
// encoded state gives an error naming the byte offset (never a crash).
#include <gtest/gtest.h>

#include <limits>

#include "fog/cluster/cluster_sync.hpp"
#include "fog/cluster/frame_state.hpp"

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
  s.touches = {{17, 2, Side::kBack, Vec2(0.3, -0.2), 4}};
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
  bytes[4] = 2;
  EXPECT_NE(decode_frame_state(bytes).error().message.find("offset 4: version 2"), std::string::npos);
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

TEST(FrameState, ClusterOptionsComeFromTheSiteSection) {
  scenes::ClusterConfig c;
  c.frame_timeout_s = 0.75;
  c.startup_timeout_s = 30;
  const ClusterOptions o = cluster_options(c);
  EXPECT_DOUBLE_EQ(o.frame_timeout_s, 0.75);
  EXPECT_DOUBLE_EQ(o.startup_timeout_s, 30);
}

}  // namespace
}  // namespace fog::cluster
