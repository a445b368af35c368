// The loaders' fast paths (parallel chunks, word-wise LZF copies, fast number parsing) against
// plain reference decodings written here, on inputs big enough to be split between threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
// bytes, references 1..8192 back (overlapping ones included) of 3..264 bytes, and long runs of a
// short pattern (1..63 back, up to 264 bytes: the decoder's doubling copies).
std::string random_lzf(size_t bytes, std::mt19937& rng) {
  std::string s;
  size_t produced = 0;
  while (produced < bytes) {
    const unsigned kind = rng() % 5;
    const size_t left = bytes - produced;
    if (produced < 8 || kind == 0 || left < 3) {
      const size_t n = std::min<size_t>(left, 1 + rng() % 32);
      s += static_cast<char>(n - 1);
      for (size_t k = 0; k < n; ++k) s += static_cast<char>(rng());
      produced += n;
      continue;
    }
    const size_t max_back = std::min<size_t>(produced, 8192);
    const size_t back = kind == 1   ? 1 + rng() % std::min<size_t>(max_back, 8)
                        : kind == 4 ? 1 + rng() % std::min<size_t>(max_back, 63)
                                    : 1 + rng() % max_back;
    const size_t len = std::min<size_t>(left, kind >= 3 ? 3 + rng() % 262 : 3 + rng() % 12);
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

TEST(LoadFastPaths, PcdCompressedWithAHugeCountReadsTheFirstValue) {
  // x carries 1024 values a point (over the streaming window's limit): the whole-buffer path.
  const size_t points = 3;
  std::vector<float> soa;
  for (size_t i = 0; i < points; ++i)
    for (int k = 0; k < 1024; ++k) soa.push_back(k == 0 ? static_cast<float>(i + 1) : -1.f);
  for (size_t i = 0; i < points; ++i) soa.push_back(2.f);
  for (size_t i = 0; i < points; ++i) soa.push_back(i == 1 ? NAN : 3.f);
  std::string raw(reinterpret_cast<const char*>(soa.data()), soa.size() * 4), lzf;
  for (size_t i = 0; i < raw.size(); i += 32) {
    const size_t n = std::min<size_t>(32, raw.size() - i);
    lzf += static_cast<char>(n - 1);
    lzf += raw.substr(i, n);
  }
  std::string text =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1024 1 1\nWIDTH 3\nHEIGHT 1\n"
      "POINTS 3\nDATA binary_compressed\n";
  const uint32_t sizes[2] = {static_cast<uint32_t>(lzf.size()), static_cast<uint32_t>(raw.size())};
  text.append(reinterpret_cast<const char*>(sizes), 8);
  auto m = parse_pcd(text + lzf, "count.pcd");
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_EQ(m->point_count(), 2u);
  EXPECT_EQ(m->dropped_non_finite, 1u);
  EXPECT_EQ(m->positions[0], 1.f);
  EXPECT_EQ(m->positions[3], 3.f);
  EXPECT_EQ(m->positions[5], 3.f);
  // Cut short, the same path says where.
  auto cut = parse_pcd(text + lzf.substr(0, lzf.size() - 10), "count.pcd");
  ASSERT_FALSE(cut.ok());
}

// An OBJ big enough for two chunks: a grid of v rows (every 7th with a colour), triangles and
// quads by absolute and relative indices, a usemtl half way, one non-finite row and one row no
// face names.
struct BigObj {
  std::string text;
  size_t rows = 0, triangles = 0, lines = 0;
};

BigObj big_obj(size_t side) {
  BigObj o;
  auto line = [&](const std::string& l) {
    o.text += l;
    o.text += '\n';
    ++o.lines;
  };
  for (size_t y = 0; y < side; ++y) {
    for (size_t x = 0; x < side; ++x) {
      std::string v = "v " + std::to_string(x * 0.25) + " " + std::to_string(y * 0.5) + " 1.5";
      if ((y * side + x) % 7 == 0) v += " 1 0.5 0";
      line(v);
      ++o.rows;
    }
  }
  line("v 1e39 0 0");  // row side*side + 1: non-finite, named by the first quad only
  line("v 9 9 9");     // named by no face: dropped
  o.rows += 2;
  const size_t bad = side * side + 1;
  line("f 1 2 " + std::to_string(bad) + " " + std::to_string(side + 1));  // dropped whole
  for (size_t y = 0; y + 1 < side; ++y) {
    if (y == side / 2) line("usemtl half");
    for (size_t x = 0; x + 1 < side; ++x) {
      const size_t a = y * side + x + 1, b = a + 1, c = a + side, d = c + 1;
      if (x % 2 == 0) {
        line("f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(d) + " " + std::to_string(c));
        o.triangles += 2;
      } else {
        const long rel = static_cast<long>(a) - static_cast<long>(o.rows) - 1;  // a as a relative index
        line("f " + std::to_string(rel) + " " + std::to_string(b) + " " + std::to_string(d));
        line("f " + std::to_string(a) + " " + std::to_string(d) + " " + std::to_string(c));
        o.triangles += 2;
      }
    }
  }
  return o;
}

TEST(LoadFastPaths, ObjInTwoChunksReadsAsFrontToBack) {
  const size_t side = 500;
  const BigObj o = big_obj(side);
  ASSERT_GT(o.text.size(), size_t{8} << 20) << "the test needs a file split between threads";
  auto m = parse_obj(o.text, "big.obj", "/");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->triangle_count(), o.triangles);
  // Every grid row is named; the non-finite one was named by the dropped quad; the last is not.
  EXPECT_EQ(m->point_count(), side * side + 1);
  EXPECT_EQ(m->dropped_non_finite, 1u);
  ASSERT_TRUE(m->has_colors());
  EXPECT_EQ(m->colors[1], 128);      // row 0 has a colour
  EXPECT_EQ(m->colors[4 + 1], 255);  // row 1 has none: white
  EXPECT_FLOAT_EQ(m->positions[(side + 3) * 3], 0.75f);
  EXPECT_FLOAT_EQ(m->positions[(side + 3) * 3 + 1], 0.5f);
  ASSERT_EQ(m->submeshes.size(), 2u);
  EXPECT_EQ(m->submeshes[0].first_index, 0u);
  EXPECT_EQ(m->submeshes[1].first_index, m->submeshes[0].index_count);
  EXPECT_EQ(m->submeshes[0].index_count + m->submeshes[1].index_count, o.triangles * 3);
  EXPECT_EQ(m->submeshes[0].index_count, (side / 2) * (side - 1) * 6);
  // The relative indices resolved against the rows before their line, across the chunk border.
  for (size_t t = 0; t < m->triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) ASSERT_LT(m->indices[t * 3 + k], side * side) << t;
  }
  bool dropped_warning = false, material_warning = false;
  for (const auto& w : m->warnings) {
    dropped_warning = dropped_warning || w.find("dropped faces: 1 faces") != std::string::npos;
    material_warning = material_warning || w.find("\"half\" is not defined (1 use)") != std::string::npos;
  }
  EXPECT_TRUE(dropped_warning);
  EXPECT_TRUE(material_warning);

  // An error late in the file names its line, counted across the chunks.
  std::string broken = o.text + "f 1 2 " + std::to_string(o.rows + 1) + "\n";
  auto bad = parse_obj(broken, "big.obj", "/");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("big.obj:" + std::to_string(o.lines + 1) + ": face refers to vertex " +
                                     std::to_string(o.rows + 1) + " but only " + std::to_string(o.rows)),
            std::string::npos)
      << bad.error().message;
  // A bad index in the second chunk too.
  const size_t cut = o.text.find("\nf ", o.text.size() * 2 / 3);
  std::string bad_index = o.text.substr(0, cut + 1) + "f 1 2 x3\n" + o.text.substr(cut + 1);
  const auto lines_before =
      static_cast<size_t>(std::count(o.text.begin(), o.text.begin() + static_cast<ptrdiff_t>(cut + 1), '\n'));
  auto bad2 = parse_obj(bad_index, "big.obj", "/");
  ASSERT_FALSE(bad2.ok());
  EXPECT_NE(bad2.error().message.find("big.obj:" + std::to_string(lines_before + 1) + ": bad face index \"x3\""),
            std::string::npos)
      << bad2.error().message;
}

TEST(LoadFastPaths, ObjWithTextureAndNormalIndicesMakesOneVertexPerCorner) {
  // v/vt/vn corners in a file split in two: vertices are made per distinct corner, in first use.
  std::string text;
  const size_t quads = 150000;
  for (size_t i = 0; i < quads * 2; ++i) text += "v " + std::to_string(i) + " 0 0\n";
  text += "vt 0 0\nvt 1 1\nvn 0 0 1\n";
  for (size_t q = 0; q < quads; ++q) {
    const size_t a = q * 2 + 1;
    text += "f " + std::to_string(a) + "/1/1 " + std::to_string(a + 1) + "/2/1 " + std::to_string(a) + "/2/1\n";
  }
  ASSERT_GT(text.size(), size_t{8} << 20);
  auto m = parse_obj(text, "tn.obj", "/");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->triangle_count(), quads);
  EXPECT_EQ(m->point_count(), quads * 3);
  ASSERT_EQ(m->uvs.size(), quads * 3 * 2);
  ASSERT_EQ(m->normals.size(), quads * 3 * 3);
  EXPECT_FLOAT_EQ(m->positions[(quads * 3 - 1) * 3], static_cast<float>(quads * 2 - 2));
  EXPECT_FLOAT_EQ(m->uvs[(quads * 3 - 1) * 2], 1.f);
  EXPECT_FLOAT_EQ(m->normals[(quads * 3 - 1) * 3 + 2], 1.f);
}

TEST(LoadFastPaths, AsciiPlyFloatsReadAsTheirNearestFloat) {
  const size_t n = 400000;
  std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(n) +
                     "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                     "property uchar green\nproperty uchar blue\nend_header\n";
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1000, 1000);
  std::vector<float> expect;
  for (size_t i = 0; i < n; ++i) {
    std::string row;
    for (int k = 0; k < 3; ++k) {
      char buf[40];
      std::snprintf(buf, sizeof(buf), "%.9g ", u(rng));
      if (i == n / 2 && k == 0) std::snprintf(buf, sizeof(buf), "1e39 ");       // beyond float: dropped
      if (i == n / 2 + 1 && k == 1) std::snprintf(buf, sizeof(buf), "1e-50 ");  // below: zero
      row += buf;
      if (i != n / 2) expect.push_back(std::strtof(buf, nullptr));
    }
    text += row + "1 2 3\n";
  }
  auto m = parse_ply(text, "floats.ply");
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_EQ(m->point_count(), n - 1);
  EXPECT_EQ(m->dropped_non_finite, 1u);
  for (size_t i = 0; i < expect.size(); ++i) ASSERT_EQ(m->positions[i], expect[i]) << i;
  EXPECT_EQ(m->positions[(n / 2) * 3 + 1], 0.f);
  EXPECT_EQ(m->colors[4 * 7 + 2], 3);

  // A bad number late in the body names its line.
  std::string bad = text;
  const size_t at = bad.find('\n', bad.size() * 3 / 4) + 1;
  bad.insert(at, "1 2 zz 4 5 6\n");
  bad.pop_back();
  bad.erase(bad.rfind('\n') + 1);  // keep the row count: drop the last row
  const auto line = static_cast<size_t>(std::count(bad.begin(), bad.begin() + static_cast<ptrdiff_t>(at), '\n')) + 1;
  auto r = parse_ply(bad, "floats.ply");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("floats.ply:" + std::to_string(line) + ": expected a number for property \"z\""),
            std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace fog::scenes
