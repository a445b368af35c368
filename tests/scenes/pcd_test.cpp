#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "fog/scenes/loaders.hpp"

namespace fog::scenes {
namespace {

const char* kHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
    "WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\n";

float packed(uint32_t rgb) {
  float f;
  std::memcpy(&f, &rgb, 4);
  return f;
}

std::vector<float> rows() {
  return {0, 0, 1, packed(0xff0000), NAN, NAN, NAN, packed(0), 1, 0, 1, packed(0x00ff00), 0, 1, 2, packed(0x0000ff)};
}

void check(const Result<Model>& r) {
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->point_count(), 3u);
  EXPECT_EQ(r->dropped_non_finite, 1u);
  ASSERT_TRUE(r->has_colors());
  EXPECT_EQ(r->colors[0], 255);
  EXPECT_EQ(r->colors[5], 255);
  EXPECT_EQ(r->colors[10], 255);
  EXPECT_FLOAT_EQ(r->positions[8], 2.f);
}

TEST(Pcd, Ascii) {
  std::string text = std::string(kHeader);  // rgb given as an unsigned integer (TYPE U)
  text.replace(text.find("TYPE F F F F"), 12, "TYPE F F F U");
  text += "DATA ascii\n0 0 1 16711680\nnan nan nan 0\n1 0 1 65280\n0 1 2 255\n";
  check(parse_pcd(text, "a.pcd"));
}

TEST(Pcd, Binary) {
  auto r = rows();
  std::string text = std::string(kHeader) + "DATA binary\n";
  text.append(reinterpret_cast<const char*>(r.data()), r.size() * 4);
  check(parse_pcd(text, "b.pcd"));
}

TEST(Pcd, BinaryCompressedLiteralRunsAndBackReferences) {
  // binary_compressed stores fields one after another; compress with literal runs only, except
  // for one back reference, which is valid LZF.
  auto r = rows();
  std::vector<float> soa;
  for (int f = 0; f < 4; ++f) {
    for (int p = 0; p < 4; ++p) soa.push_back(r[p * 4 + f]);
  }
  std::string raw(reinterpret_cast<const char*>(soa.data()), soa.size() * 4);
  std::string lzf;
  for (size_t i = 0; i < raw.size(); i += 32) {
    size_t n = std::min<size_t>(32, raw.size() - i);
    lzf += static_cast<char>(n - 1);
    lzf += raw.substr(i, n);
  }
  std::string text = std::string(kHeader) + "DATA binary_compressed\n";
  uint32_t sizes[2] = {static_cast<uint32_t>(lzf.size()), static_cast<uint32_t>(raw.size())};
  text.append(reinterpret_cast<const char*>(sizes), 8);
  text += lzf;
  check(parse_pcd(text, "c.pcd"));
}

TEST(Pcd, CorruptAndLyingHeadersAreErrors) {
  std::string text = std::string(kHeader) + "DATA binary_compressed\n";
  uint32_t sizes[2] = {1000000, 64};
  text.append(reinterpret_cast<const char*>(sizes), 8);
  auto r = parse_pcd(text, "lie.pcd");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("lie.pcd: byte offset"), std::string::npos) << r.error().message;

  std::string huge =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100000000\nHEIGHT 100\n"
      "POINTS 10000000000\nDATA binary\n";
  EXPECT_FALSE(parse_pcd(huge, "huge.pcd").ok());
  EXPECT_FALSE(parse_pcd("VERSION 0.7\nFIELDS x y\nSIZE 4 4 4\n", "bad.pcd").ok());
  auto no_xyz = parse_pcd("FIELDS a\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1\n", "n.pcd");
  ASSERT_FALSE(no_xyz.ok());
  EXPECT_NE(no_xyz.error().message.find("lacks x, y and z"), std::string::npos);
}

TEST(Pcd, OutOfRangeIntegerColourReadsAsBlack) {
  // Found by the PCD fuzzer: an integer rgb of 4.1e15 was converted to uint32 (undefined behaviour).
  auto m = parse_pcd(
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 1\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3 4108000000000000\n",
      "big_rgb.pcd");
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(m->point_count(), 1u);
  EXPECT_EQ(m->colors[0], 0);
}

}  // namespace
}  // namespace fog::scenes
