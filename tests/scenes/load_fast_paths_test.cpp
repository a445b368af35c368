// The loaders' fast paths (parallel chunks, word-wise LZF copies, fast number parsing) against
// plain reference decodings written here, on inputs big enough to be split between threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "fog/scenes/loaders.hpp"

namespace fog::scenes {
namespace {

// The LZF reference: one byte at a time, as the format is specified.
std::vector<uint8_t> lzf_reference(const std::string& in) {
  std::vector<uint8_t> out;
  size_t ip = 0;
  while (ip < in.size()) {
    const unsigned ctrl = static_cast<uint8_t>(in[ip++]);
    if (ctrl < 32) {
      for (unsigned k = 0; k <= ctrl; ++k) out.push_back(static_cast<uint8_t>(in[ip++]));
      continue;
    }
    size_t len = ctrl >> 5;
    if (len == 7) len += static_cast<uint8_t>(in[ip++]);
    const size_t back = ((ctrl & 0x1f) << 8) + static_cast<uint8_t>(in[ip++]) + 1;
    for (size_t k = 0; k < len + 2; ++k) out.push_back(out[out.size() - back]);
  }
  return out;
}

// A valid LZF stream of exactly `bytes` output bytes mixing every token kind: literal runs of 1..32
// bytes, references 1..8192 back (overlapping ones included) of 3..264 bytes.
std::string random_lzf(size_t bytes, std::mt19937& rng) {
  std::string s;
  size_t produced = 0;
  while (produced < bytes) {
    const unsigned kind = rng() % 4;
    const size_t left = bytes - produced;
    if (produced < 8 || kind == 0 || left < 3) {
      const size_t n = std::min<size_t>(left, 1 + rng() % 32);
      s += static_cast<char>(n - 1);
      for (size_t k = 0; k < n; ++k) s += static_cast<char>(rng());
      produced += n;
      continue;
    }
    const size_t max_back = std::min<size_t>(produced, 8192);
    const size_t back = kind == 1 ? 1 + rng() % std::min<size_t>(max_back, 8) : 1 + rng() % max_back;
    const size_t len = std::min<size_t>(left, kind == 3 ? 3 + rng() % 262 : 3 + rng() % 12);
    const size_t l = len - 2, off = back - 1;
    s += static_cast<char>(((l < 7 ? l : 7) << 5) | (off >> 8));
    if (l >= 7) s += static_cast<char>(l - 7);
    s += static_cast<char>(off & 0xff);
    produced += len;
  }
  return s;
}

std::string pcd_header(size_t points, const char* data) {
  return "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " + std::to_string(points) +
         "\nHEIGHT 1\nPOINTS " + std::to_string(points) + "\nDATA " + data + "\n";
}

TEST(LoadFastPaths, PcdCompressedMatchesTheReferenceDecoding) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 4; ++trial) {
    const size_t points = 150000 + static_cast<size_t>(trial) * 977;
    const std::string stream = random_lzf(points * 16, rng);
    const std::vector<uint8_t> raw = lzf_reference(stream);
    ASSERT_EQ(raw.size(), points * 16);
    std::string text = pcd_header(points, "binary_compressed");
    const uint32_t sizes[2] = {static_cast<uint32_t>(stream.size()), static_cast<uint32_t>(raw.size())};
    text.append(reinterpret_cast<const char*>(sizes), 8);
    text += stream;
    auto m = parse_pcd(text, "random.pcd");
    ASSERT_TRUE(m.ok()) << m.error().message;
    size_t w = 0, dropped = 0;
    for (size_t i = 0; i < points; ++i) {
      float xyz[3];
      for (int k = 0; k < 3; ++k) std::memcpy(&xyz[k], raw.data() + (static_cast<size_t>(k) * points + i) * 4, 4);
      if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) {
        ++dropped;
        continue;
      }
      ASSERT_LT(w, m->point_count());
      for (int k = 0; k < 3; ++k) ASSERT_EQ(std::memcmp(&m->positions[w * 3 + k], &xyz[k], 4), 0) << i;
      uint32_t rgb;
      std::memcpy(&rgb, raw.data() + (3 * points + i) * 4, 4);
      ASSERT_EQ(m->colors[w * 4], static_cast<uint8_t>(rgb >> 16)) << i;
      ASSERT_EQ(m->colors[w * 4 + 2], static_cast<uint8_t>(rgb)) << i;
      ++w;
    }
    EXPECT_EQ(w, m->point_count());
    EXPECT_EQ(dropped, m->dropped_non_finite);
    // A stream cut short anywhere is corrupt, never a crash or a partial model.
    std::string cut = pcd_header(points, "binary_compressed");
    const uint32_t cut_sizes[2] = {static_cast<uint32_t>(stream.size() / 2), static_cast<uint32_t>(raw.size())};
    cut.append(reinterpret_cast<const char*>(cut_sizes), 8);
    cut += stream.substr(0, stream.size() / 2);
    auto bad = parse_pcd(cut, "cut.pcd");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("cut.pcd: byte offset"), std::string::npos) << bad.error().message;
  }
}

TEST(LoadFastPaths, PcdBinaryDropsHolesAcrossChunks) {
  const size_t points = 300001;
  std::vector<float> rows(points * 4);
  size_t holes = 0;
  for (size_t i = 0; i < points; ++i) {
    rows[i * 4] = static_cast<float>(i);
    rows[i * 4 + 1] = (i % 97 == 0 || i == points / 2) ? (++holes, NAN) : 1.f;
    rows[i * 4 + 2] = 2.f;
    const uint32_t rgb = static_cast<uint32_t>(i & 0xffffff);
    std::memcpy(&rows[i * 4 + 3], &rgb, 4);
  }
  std::string text = pcd_header(points, "binary");
  text.append(reinterpret_cast<const char*>(rows.data()), rows.size() * 4);
  auto m = parse_pcd(text, "holes.pcd");
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_EQ(m->point_count(), points - holes);
  EXPECT_EQ(m->dropped_non_finite, holes);
  size_t w = 0;
  for (size_t i = 0; i < points; ++i) {
    if (i % 97 == 0 || i == points / 2) continue;
    ASSERT_EQ(m->positions[w * 3], static_cast<float>(i));
    ASSERT_EQ(m->colors[w * 4 + 2], static_cast<uint8_t>(i));
    ++w;
  }
}

}  // namespace
}  // namespace fog::scenes
