#include <sys/stat.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fog/core/file.hpp"
#include "fog/scenes/loaders.hpp"
#include "fog/test/support.hpp"

namespace fog::scenes {
namespace {

Model small_mesh() {
  Model m;
  m.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.5f};
  m.colors = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 10, 20, 30, 40};
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

class PlyRoundTrip : public ::testing::TestWithParam<PlyFormat> {};

TEST_P(PlyRoundTrip, WriteThenReadGivesTheSameModel) {
  test::TempDir dir;
  Model m = small_mesh();
  ASSERT_TRUE(write_ply(dir / "m.ply", m, GetParam()).ok());
  auto r = load_model(dir / "m.ply");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->positions, m.positions);
  EXPECT_EQ(r->colors, m.colors);
  EXPECT_EQ(r->normals, m.normals);
  EXPECT_EQ(r->indices, m.indices);
  EXPECT_FLOAT_EQ(r->bounds.max[2], 0.5f);
}

INSTANTIATE_TEST_SUITE_P(AllFormats, PlyRoundTrip,
                         ::testing::Values(PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian,
                                           PlyFormat::kBinaryBigEndian));

// Builds a binary PLY body value by value in the given byte order.
struct Writer {
  bool big;
  std::string out;
  template <class T>
  void put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
  }
};

class PlyAllTypes : public ::testing::TestWithParam<bool> {};

TEST_P(PlyAllTypes, EveryScalarTypeAndListTypeDecodes) {
  const bool big = GetParam();
  std::string header;
  header = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
           " 1.0\ncomment all types\nobj_info test\n"
           "element vertex 3\nproperty char c8\nproperty uchar u8\nproperty short s16\nproperty ushort u16\n"
           "property int s32\nproperty uint u32\nproperty double x\nproperty float64 y\nproperty float32 z\n"
           "property float red\nproperty float green\nproperty float blue\n"
           "element extra 2\nproperty int16 a\nproperty list uint16 int8 b\n"
           "element face 1\nproperty list int uint16 vertex_index\nend_header\n";
  Writer w{big, header};
  for (int i = 0; i < 3; ++i) {
    w.put<int8_t>(-5);
    w.put<uint8_t>(200);
    w.put<int16_t>(-300);
    w.put<uint16_t>(60000);
    w.put<int32_t>(-70000);
    w.put<uint32_t>(4000000000u);
    w.put<double>(1.5 + i);
    w.put<double>(-2.25);
    w.put<float>(0.125f * static_cast<float>(i));
    w.put<float>(1.0f);
    w.put<float>(0.5f);
    w.put<float>(0.0f);
  }
  for (int i = 0; i < 2; ++i) {
    w.put<int16_t>(7);
    w.put<uint16_t>(2);
    w.put<int8_t>(1);
    w.put<int8_t>(2);
  }
  w.put<int32_t>(3);
  w.put<uint16_t>(0);
  w.put<uint16_t>(1);
  w.put<uint16_t>(2);
  auto r = parse_ply(w.out, "types.ply");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->point_count(), 3u);
  EXPECT_FLOAT_EQ(r->positions[3], 2.5f);
  EXPECT_FLOAT_EQ(r->positions[4], -2.25f);
  EXPECT_FLOAT_EQ(r->positions[8], 0.25f);
  ASSERT_TRUE(r->has_colors());
  EXPECT_EQ(r->colors[0], 255);
  EXPECT_EQ(r->colors[1], 128);
  EXPECT_EQ(r->colors[2], 0);
  EXPECT_EQ(r->triangle_count(), 1u);
  ASSERT_EQ(r->metadata.size(), 2u);
  EXPECT_EQ(r->metadata[1], "obj_info test");
}

INSTANTIATE_TEST_SUITE_P(BothEndians, PlyAllTypes, ::testing::Values(false, true));

TEST(Ply, AsciiPolygonsFacesFirstDiffuseColoursAndNanDropped) {
  const char* text =
      "ply\nformat ascii 1.0\nelement face 2\nproperty list uchar int vertex_indices\n"
      "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar diffuse_red\nproperty uchar diffuse_green\nproperty uchar diffuse_blue\nend_header\n"
      "4 0 1 2 3\n3 0 2 4\n"
      "0 0 0 1 2 3\n1 0 0 4 5 6\n1 1 0 7 8 9\n0 1 0 10 11 12\nnan 0 0 1 1 1\n";
  auto r = parse_ply(text, "poly.ply");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->point_count(), 4u);
  EXPECT_EQ(r->dropped_non_finite, 1u);
  EXPECT_EQ(r->triangle_count(), 2u);  // the quad; the triangle touching the NaN vertex is dropped
  EXPECT_EQ(r->colors[4], 4);
  EXPECT_FALSE(r->warnings.empty());
}

TEST(Ply, FastPathMatchesGeneralPath) {
  // x/y/z float + uchar rgb little-endian takes the fast path; the same data as double takes the
  // general one. Both must agree, including dropped non-finite points.
  Writer fast{false,
              "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
              "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"};
  Writer slow{false,
              "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
              "property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"};
  float xs[4] = {1, INFINITY, 3, 4};
  for (int i = 0; i < 4; ++i) {
    fast.put<float>(xs[i]), fast.put<float>(2.f * i), fast.put<float>(-1.f);
    slow.put<double>(xs[i]), slow.put<double>(2.0 * i), slow.put<double>(-1.0);
    for (auto* w : {&fast, &slow}) w->put<uint8_t>(static_cast<uint8_t>(i)), w->put<uint8_t>(9), w->put<uint8_t>(99);
  }
  auto a = parse_ply(fast.out, "fast.ply");
  auto b = parse_ply(slow.out, "slow.ply");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->positions, b->positions);
  EXPECT_EQ(a->colors, b->colors);
  EXPECT_EQ(a->dropped_non_finite, 1u);
  EXPECT_EQ(b->dropped_non_finite, 1u);
}

TEST(Ply, TruncatedBinaryNamesOffsetAndDoesNotAllocateFromTheDeclaredCount) {
  std::string text =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n" +
      std::string(24, '\0');
  auto r = parse_ply(text, "huge.ply");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("huge.ply: byte offset"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("only 24 bytes follow"), std::string::npos) << r.error().message;
}

TEST(Ply, TruncatedAsciiNamesLine) {
  auto r = parse_ply(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n1 1\n",
      "t.ply");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("t.ply:9:"), std::string::npos) << r.error().message;
}

TEST(Ply, HeaderErrorsNameTheLine) {
  auto r = parse_ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "h.ply");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("h.ply:4: unknown scalar type \"quad\""), std::string::npos) << r.error().message;
  EXPECT_FALSE(parse_ply("not a ply", "x.ply").ok());
  EXPECT_FALSE(parse_ply("ply\nformat ascii 1.0\nelement vertex 1\n", "noend.ply").ok());
}

TEST(Ply, NanFloatColourReadsAsBlack) {
  // Found by the PLY fuzzer: a NaN float colour was converted to uchar (undefined behaviour).
  auto m = parse_ply(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "property float red\nproperty float green\nproperty float blue\nend_header\n0 0 0 nan 1 0.5\n",
      "nan_colour.ply");
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(m->point_count(), 1u);
  EXPECT_EQ(m->colors[0], 0);
  EXPECT_EQ(m->colors[1], 255);
}

TEST(Ply, HugeFloatFaceIndexIsAnErrorNotUndefined) {
  // Found by the PLY fuzzer: a float index of 1.7e243 was converted to int64 (undefined behaviour).
  auto m = parse_ply(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
      "3 0 1 1.7e243\n",
      "huge_index.ply");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("huge_index.ply: face 0 refers to vertex -1"), std::string::npos)
      << m.error().message;
}

TEST(Ply, VertexElementWithoutPropertiesIsRefusedAtOnce) {
  // Found by the PLY fuzzer: 4 billion rows of nothing were iterated one by one.
  auto m = parse_ply("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nend_header\n", "empty_rows.ply");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("has no properties"), std::string::npos) << m.error().message;
}

TEST(Ply, FaceIndexOutOfRangeIsAnError) {
  auto r = parse_ply(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
      "f.ply");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("refers to vertex 7"), std::string::npos) << r.error().message;
}

TEST(Ply, FaceColoursBecomeVertexColoursSplitWhereFacesDiffer) {
  // Two triangles sharing the edge 0-2, one red, one blue (face red/green/blue after the list).
  const std::string header =
      "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nend_header\n";
  auto ascii = parse_ply(
      "ply\nformat ascii 1.0\n" + header + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 0 255\n", "fc.ply");
  Writer bin{false, "ply\nformat binary_little_endian 1.0\n" + header};
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f}) bin.put<float>(v);
  for (int f = 0; f < 2; ++f) {
    bin.put<uint8_t>(3);
    for (int i : {0, f + 1, f + 2}) bin.put<int32_t>(i);
    for (uint8_t c : {f ? uint8_t{0} : uint8_t{255}, uint8_t{0}, f ? uint8_t{255} : uint8_t{0}}) bin.put<uint8_t>(c);
  }
  auto binary = parse_ply(bin.out, "fc_bin.ply");
  for (auto* r : {&ascii, &binary}) {
    ASSERT_TRUE(r->ok()) << r->error().message;
    const Model& m = **r;
    ASSERT_EQ(m.triangle_count(), 2u);
    ASSERT_EQ(m.point_count(), 6u);  // 0 and 2 are shared by faces of two colours
    ASSERT_EQ(m.colors.size(), m.point_count() * 4);
    for (size_t t = 0; t < 2; ++t) {
      for (size_t k = 0; k < 3; ++k) {
        const uint32_t v = m.indices[t * 3 + k];
        EXPECT_EQ(m.colors[v * 4 + 0], t == 0 ? 255 : 0) << "triangle " << t;
        EXPECT_EQ(m.colors[v * 4 + 2], t == 0 ? 0 : 255) << "triangle " << t;
      }
    }
    // Corners keep their positions.
    EXPECT_EQ(m.positions[m.indices[5] * 3 + 1], 1.f);
  }
}

TEST(Ply, FaceWithOnlySomeColourChannelsKeepsTheOthersFull) {
  // Found in review: a face element with red only took the fast path without per-triangle colours.
  Writer bin{false,
             "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar uint vertex_indices\nproperty uchar red\n"
             "end_header\n"};
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) bin.put<float>(v);
  bin.put<uint8_t>(3), bin.put<uint32_t>(0), bin.put<uint32_t>(1), bin.put<uint32_t>(2), bin.put<uint8_t>(7);
  auto m = parse_ply(bin.out, "red_only.ply");
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_EQ(m->colors.size(), 12u);
  EXPECT_EQ(m->colors[0], 7);
  EXPECT_EQ(m->colors[1], 255);
}

TEST(Ply, AsciiIntegersReadFastAndInEveryOtherSpelling) {
  // Integer-typed values take a digits-only path; "2.0", "1e0" and big values still read as before.
  auto m = parse_ply(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 255\n1 0 0 2.0e1\n0 1 0 -3\n3.0 0 1e0 2\n",
      "ints.ply");
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_EQ(m->colors.size(), 12u);
  EXPECT_EQ(m->colors[0], 255);
  EXPECT_EQ(m->colors[4], 20);
  EXPECT_EQ(m->colors[8], 0);
  EXPECT_EQ(m->indices, (std::vector<uint32_t>{0, 1, 2}));
  auto bad = parse_ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\nend_header\nx12\n", "x.ply");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("x.ply:6: expected a number"), std::string::npos) << bad.error().message;
}

TEST(Ply, BigAsciiSplitAcrossThreadsMatchesBinary) {
  // Over 8 MB of ASCII is parsed by several threads split at line boundaries: the result, dropped
  // rows and the faces that refer across the split must match the binary file's.
  const size_t n = 400000;
  std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(n) +
                     "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                     "element face 2\nproperty list uchar uint vertex_indices\nend_header\n";
  Writer bin{false, "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                        "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                        "element face 2\nproperty list uchar uint vertex_indices\nend_header\n"};
  char line[128];
  for (size_t i = 0; i < n; ++i) {
    const bool bad = i == 10 || i == n / 2 + 3;
    const float x = bad ? NAN : static_cast<float>(i) * 0.25f;
    const int len = std::snprintf(line, sizeof line, "%s %.6f -1.5e-3 %zu\n", bad ? "nan" : std::to_string(x).c_str(),
                                  static_cast<double>(i) * 1e-4, i % 256);
    text.append(line, static_cast<size_t>(len));
    if (i == n / 3) text += "\n";  // a blank line is skipped
    bin.put<float>(x),
        bin.put<float>(static_cast<float>(std::strtod(std::to_string(static_cast<double>(i) * 1e-4).c_str(), nullptr)));
    bin.put<float>(static_cast<float>(-1.5e-3));
    bin.put<uint8_t>(static_cast<uint8_t>(i % 256));
  }
  text +=
      "3 1 " + std::to_string(n - 1) + " " + std::to_string(n / 2 + 10) + "\n3 " + std::to_string(n / 2 + 3) + " 0 1\n";
  bin.put<uint8_t>(3), bin.put<uint32_t>(1), bin.put<uint32_t>(static_cast<uint32_t>(n - 1)),
      bin.put<uint32_t>(static_cast<uint32_t>(n / 2 + 10));
  bin.put<uint8_t>(3), bin.put<uint32_t>(static_cast<uint32_t>(n / 2 + 3)), bin.put<uint32_t>(0), bin.put<uint32_t>(1);
  ASSERT_GT(text.size(), size_t{8} << 20);
  auto a = parse_ply(text, "big.ply");
  auto b = parse_ply(bin.out, "big_bin.ply");
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(a->point_count(), n - 2);
  EXPECT_EQ(a->dropped_non_finite, 2u);
  EXPECT_EQ(a->positions, b->positions);
  EXPECT_EQ(a->colors, b->colors);
  // The second face touched a dropped vertex; the first is remapped past both drops.
  ASSERT_EQ(a->indices, b->indices);
  ASSERT_EQ(a->indices.size(), 3u);
  EXPECT_EQ(a->indices[1], n - 3);
  EXPECT_EQ(a->indices[2], n / 2 + 8);
  // A bad row in the second half names its own line.
  std::string broken = text;
  const size_t at = broken.find("\n", broken.size() * 3 / 4);
  broken.insert(at + 1, "1 2\n");
  auto c = parse_ply(broken, "broken.ply");
  ASSERT_FALSE(c.ok());
  const size_t line_no =
      static_cast<size_t>(std::count(broken.begin(), broken.begin() + static_cast<long>(at) + 1, '\n')) + 1;
  EXPECT_NE(c.error().message.find("broken.ply:" + std::to_string(line_no) + ": expected a number"), std::string::npos)
      << c.error().message;
}

TEST(Ply, DevZeroFifoAndOversizeModelsAreRefusedAtOnce) {
  test::TempDir dir;
  std::filesystem::create_symlink("/dev/zero", dir / "zero.ply");
  auto z = load_model(dir / "zero.ply");
  ASSERT_FALSE(z.ok());
  EXPECT_NE(z.error().message.find("zero.ply: is a character device"), std::string::npos) << z.error().message;
  ASSERT_EQ(::mkfifo((dir / "pipe.ply").c_str(), 0600), 0);
  auto f = load_model(dir / "pipe.ply");  // must not block
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("FIFO"), std::string::npos) << f.error().message;
  ASSERT_TRUE(write_ply(dir / "m.ply", small_mesh()).ok());
  LoadOptions small;
  small.max_file_bytes = 100;
  auto big = load_model(dir / "m.ply", small);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("over the limit of 100 bytes"), std::string::npos) << big.error().message;
}

TEST(Ply, DirectoryGivenAsModelSaysSo) {
  test::TempDir dir;
  std::filesystem::create_directory(dir / "model.ply");
  auto r = load_model(dir / "model.ply");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("model.ply: is a directory"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace fog::scenes
