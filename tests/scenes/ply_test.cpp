#include <gtest/gtest.h>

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

}  // namespace
}  // namespace fog::scenes
