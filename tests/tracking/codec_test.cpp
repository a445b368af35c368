// Packet parsers of the network trackers on real malformed bytes (no sockets here).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "fog/tracking/opentrack.hpp"
#include "fog/tracking/vrpn.hpp"

namespace fog::tracking {
namespace {

TEST(OpentrackCodec, RoundTripAndUnits) {
  OpentrackPose p{12.5, -3, 180, 30, -10, 5};
  auto bytes = encode_opentrack(p);
  // Little-endian doubles: the first byte of 12.5 (0x4029000000000000) is the low byte 0x00.
  EXPECT_EQ(bytes[7], 0x40);
  EXPECT_EQ(bytes[6], 0x29);
  auto back = decode_opentrack(bytes);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->z_cm, 180);
  auto s = opentrack_to_sample(*back, Time{});
  EXPECT_NEAR((s.position_m - Vec3(0.125, -0.03, 1.8)).norm(), 0, 1e-12);
  ASSERT_TRUE(s.orientation);
  Vec3 forward = *s.orientation * Vec3(0, 0, 1);
  EXPECT_GT(forward.x(), 0.3);  // 30 deg of yaw about +y turns +z toward +x
}

TEST(OpentrackCodec, RejectsMalformedDatagrams) {
  auto good = encode_opentrack({1, 2, 3, 4, 5, 6});
  DecodeFailure why;
  EXPECT_FALSE(decode_opentrack(std::span(good).first(47), &why));
  EXPECT_EQ(why.reason, "size");
  std::vector<uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  EXPECT_FALSE(decode_opentrack(longer, &why));
  EXPECT_EQ(why.reason, "size");
  EXPECT_FALSE(decode_opentrack({}, &why));
  auto nan = encode_opentrack({std::numeric_limits<double>::quiet_NaN(), 0, 0, 0, 0, 0});
  EXPECT_FALSE(decode_opentrack(nan, &why));
  EXPECT_EQ(why.reason, "not-finite");
  auto inf = encode_opentrack({0, 0, 0, 0, std::numeric_limits<double>::infinity(), 0});
  EXPECT_FALSE(decode_opentrack(inf, &why));
  EXPECT_EQ(why.reason, "not-finite");
  auto far = encode_opentrack({0, 0, 5000, 0, 0, 0});
  EXPECT_FALSE(decode_opentrack(far, &why));
  EXPECT_EQ(why.reason, "out-of-range");
  auto spin = encode_opentrack({0, 0, 0, 720, 0, 0});
  EXPECT_FALSE(decode_opentrack(spin, &why));
  EXPECT_EQ(why.reason, "out-of-range");
}

TEST(VrpnCodec, CookieAndMessageLayout) {
  auto cookie = encode_vrpn_cookie();
  ASSERT_EQ(cookie.size(), kVrpnCookieBytes);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(cookie.data())), "vrpn: ver. 07.35  0");
  VrpnPosQuat r{3, {1, 2, 3}, {0, 0, 0, 1}};
  auto payload = encode_vrpn_pos_quat(r);
  ASSERT_EQ(payload.size(), 64u);
  auto msg = encode_vrpn_message(5, 9, payload, 42);
  ASSERT_EQ(msg.size(), 24u + 64u);
  EXPECT_EQ(msg[3], 88);   // length = header + payload, big-endian
  EXPECT_EQ(msg[15], 5);   // sender
  EXPECT_EQ(msg[19], 9);   // type
  EXPECT_EQ(msg[23], 42);  // sequence
  auto d = encode_vrpn_description(-1, 0, "Tracker0");
  // 4-byte length + "Tracker0\0" = 13 bytes, padded to 16.
  EXPECT_EQ(d.size(), 24u + 16u);
  EXPECT_EQ(d[3], 24 + 13);
}

TEST(VrpnCodec, ParserFollowsDescriptionsAcrossArbitrarySplits) {
  std::vector<uint8_t> stream = encode_vrpn_cookie();
  auto add = [&](std::vector<uint8_t> m) { stream.insert(stream.end(), m.begin(), m.end()); };
  add(encode_vrpn_description(-1, 4, "Tracker0"));
  add(encode_vrpn_description(-2, 2, kVrpnPosQuatType));
  add(encode_vrpn_message(4, 2, encode_vrpn_pos_quat({0, {0.5, 1.5, 2.5}, {0, 0, 0, 1}})));
  for (size_t chunk : {size_t(1), size_t(7), size_t(64), stream.size()}) {
    VrpnStreamParser p;
    std::vector<VrpnMessage> got;
    for (size_t i = 0; i < stream.size(); i += chunk) {
      ASSERT_TRUE(p.feed(std::span(stream).subspan(i, std::min(chunk, stream.size() - i))));
      while (auto m = p.next()) got.push_back(*m);
    }
    ASSERT_EQ(got.size(), 3u) << "chunk " << chunk;
    EXPECT_EQ(p.senders().at(4), "Tracker0");
    EXPECT_EQ(p.types().at(2), kVrpnPosQuatType);
    auto r = decode_vrpn_pos_quat(got[2].payload);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->pos_m[2], 2.5);
  }
}

TEST(VrpnCodec, RejectsBrokenStreamsAndPayloads) {
  VrpnStreamParser bad_cookie;
  std::vector<uint8_t> junk(24, 'x');
  auto st = bad_cookie.feed(junk);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("cookie"), std::string::npos);
  EXPECT_FALSE(bad_cookie.feed(encode_vrpn_cookie()));  // stays broken

  VrpnStreamParser bad_length;
  auto stream = encode_vrpn_cookie();
  auto msg = encode_vrpn_message(0, 0, std::vector<uint8_t>(8, 0));
  msg[0] = 0x7f;  // 2 GB message
  stream.insert(stream.end(), msg.begin(), msg.end());
  st = bad_length.feed(stream);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("length"), std::string::npos);

  VrpnStreamParser short_length;
  stream = encode_vrpn_cookie();
  msg = encode_vrpn_message(0, 0, {});
  msg[3] = 8;  // shorter than the header itself
  stream.insert(stream.end(), msg.begin(), msg.end());
  EXPECT_FALSE(short_length.feed(stream));

  VrpnStreamParser bad_description;
  stream = encode_vrpn_cookie();
  auto d = encode_vrpn_description(-1, 0, "Tracker0");
  d[24 + 3] = 200;  // name length beyond the payload
  stream.insert(stream.end(), d.begin(), d.end());
  EXPECT_FALSE(bad_description.feed(stream));

  std::string why;
  auto payload = encode_vrpn_pos_quat({0, {0, 0, 1}, {0, 0, 0, 1}});
  EXPECT_FALSE(decode_vrpn_pos_quat(std::span(payload).first(60), &why));
  EXPECT_EQ(why, "size");
  auto nan = encode_vrpn_pos_quat({0, {std::nan(""), 0, 1}, {0, 0, 0, 1}});
  EXPECT_FALSE(decode_vrpn_pos_quat(nan, &why));
  EXPECT_EQ(why, "not-finite");
  auto far = encode_vrpn_pos_quat({0, {0, 0, 1e6}, {0, 0, 0, 1}});
  EXPECT_FALSE(decode_vrpn_pos_quat(far, &why));
  EXPECT_EQ(why, "out-of-range");
  auto zero_quat = encode_vrpn_pos_quat({0, {0, 0, 1}, {0, 0, 0, 0}});
  EXPECT_FALSE(decode_vrpn_pos_quat(zero_quat, &why));
  EXPECT_EQ(why, "out-of-range");
}

}  // namespace
}  // namespace fog::tracking
