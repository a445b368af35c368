#include <gtest/gtest.h>

#include <cmath>

#include <stb_image_write.h>

#include "fog/scenes/loaders.hpp"
#include "fog/test/support.hpp"

namespace fog::scenes {
namespace {

void write_png(const std::filesystem::path& p) {
  uint8_t px[2 * 2 * 4] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
  ASSERT_TRUE(stbi_write_png(p.c_str(), 2, 2, 4, px, 8));
}

TEST(Obj, MaterialsTexturesPolygonsAndRelativeIndices) {
  test::TempDir dir;
  write_png(dir / "tex.png");
  test::write_text(dir / "m.mtl", "newmtl red\nKd 1 0 0\nnewmtl tex\nKd 1 1 1\nmap_Kd tex.png\n");
  test::write_text(dir / "m.obj",
                   "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
                   "usemtl red\nf 1//1 2//1 3//1\nusemtl tex\nf -4/-4/1 -3/-3/1 -2/-2/1 -1/-1/1\n");
  auto r = load_model(dir / "m.obj");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->triangle_count(), 3u);
  ASSERT_EQ(r->submeshes.size(), 2u);
  EXPECT_FLOAT_EQ(r->submeshes[0].base_color[1], 0.f);
  EXPECT_EQ(r->submeshes[1].texture, 0);
  ASSERT_EQ(r->textures.size(), 1u);
  EXPECT_EQ(r->textures[0].width, 2);
  EXPECT_TRUE(r->warnings.empty());
}

TEST(Obj, MissingTextureIsAWarningAndTheMeshLoads) {
  test::TempDir dir;
  test::write_text(dir / "m.mtl", "newmtl a\nmap_Kd gone.png\n");
  test::write_text(dir / "m.obj", "mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  auto r = load_model(dir / "m.obj");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->triangle_count(), 1u);
  ASSERT_FALSE(r->warnings.empty());
  EXPECT_NE(r->warnings[0].find("gone.png"), std::string::npos);
}

TEST(Obj, BadIndexNamesLine) {
  auto r = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 9\n", "bad.obj", "/");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("bad.obj:3:"), std::string::npos) << r.error().message;
}

// A triangle with per-vertex colours in a .gltf whose buffer is a data URI.
std::string triangle_gltf(const std::string& image_uri) {
  // 3 float positions (36 bytes) + 3 RGBA ubyte colours (12 bytes) + 3 ushort indices (6) + pad (2).
  std::string bin;
  float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  bin.append(reinterpret_cast<const char*>(pos), 36);
  uint8_t col[12] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255};
  bin.append(reinterpret_cast<const char*>(col), 12);
  uint16_t idx[4] = {0, 1, 2, 0};
  bin.append(reinterpret_cast<const char*>(idx), 8);
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string enc;
  for (size_t i = 0; i < bin.size(); i += 3) {
    uint32_t v = static_cast<uint8_t>(bin[i]) << 16 | (i + 1 < bin.size() ? static_cast<uint8_t>(bin[i + 1]) << 8 : 0) |
                 (i + 2 < bin.size() ? static_cast<uint8_t>(bin[i + 2]) : 0);
    enc += b64[(v >> 18) & 63];
    enc += b64[(v >> 12) & 63];
    enc += i + 1 < bin.size() ? b64[(v >> 6) & 63] : '=';
    enc += i + 2 < bin.size() ? b64[v & 63] : '=';
  }
  std::string images =
      image_uri.empty() ? "" : R"(, "images": [{"uri": ")" + image_uri + R"("}], "textures": [{"source": 0}])";
  std::string material = image_uri.empty() ? R"({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1, 1, 1]}})"
                                           : R"({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}})";
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0, "translation": [0, 0, 2]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}, "indices": 2, "material": 0}]}],
    "materials": [)" +
         material + R"(],
    "buffers": [{"byteLength": 56, "uri": "data:application/octet-stream;base64,)" +
         enc + R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 6}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
                  {"bufferView": 1, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC4"},
                  {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}])" +
         images + "}";
}

TEST(Gltf, TriangleWithVertexColoursAndNodeTransform) {
  test::TempDir dir;
  test::write_text(dir / "t.gltf", triangle_gltf(""));
  auto r = load_model(dir / "t.gltf");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->triangle_count(), 1u);
  EXPECT_TRUE(r->has_colors());
  EXPECT_EQ(r->colors[5], 255);
  EXPECT_FLOAT_EQ(r->positions[2], 2.f);  // translated by the node
  ASSERT_EQ(r->submeshes.size(), 1u);
  EXPECT_FLOAT_EQ(r->submeshes[0].base_color[0], 0.5f);
}

TEST(Gltf, TextureLoadsAndAMissingOneIsAWarning) {
  test::TempDir dir;
  write_png(dir / "tex.png");
  test::write_text(dir / "a.gltf", triangle_gltf("tex.png"));
  auto a = load_model(dir / "a.gltf");
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_EQ(a->textures.size(), 1u);
  EXPECT_EQ(a->textures[0].width, 2);
  test::write_text(dir / "b.gltf", triangle_gltf("missing.png"));
  auto b = load_model(dir / "b.gltf");
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_FALSE(b->warnings.empty());
}

TEST(Gltf, OutOfBoundsAccessorIsAnError) {
  std::string g = triangle_gltf("");
  g.replace(g.find("\"count\": 3, \"type\": \"VEC3\""), 26, "\"count\": 9, \"type\": \"VEC3\"");
  auto r = parse_gltf(g, "oob.gltf", "/", false);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("oob.gltf"), std::string::npos) << r.error().message;
}

TEST(Obj, PathsOutsideTheModelsFolderAreRefusedUnlessAllowed) {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "models");
  test::write_text(dir / "shared.mtl", "newmtl red\nKd 1 0 0\n");
  const std::string obj = "mtllib ../shared.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
  test::write_text(dir / "models" / "m.obj", obj);
  auto r = load_model(dir / "models" / "m.obj");
  ASSERT_TRUE(r.ok()) << r.error().message;  // the mesh still draws, in white
  ASSERT_FALSE(r->warnings.empty());
  EXPECT_NE(r->warnings[0].find("m.obj: path \"../shared.mtl\" leaves the model's folder"), std::string::npos)
      << r->warnings[0];
  EXPECT_FLOAT_EQ(r->submeshes[0].base_color[1], 1.f);
  auto passwd = parse_obj("mtllib ../../../../etc/passwd\nv 0 0 0\n", "p.obj", dir / "models");
  ASSERT_TRUE(passwd.ok());
  ASSERT_FALSE(passwd->warnings.empty());
  EXPECT_NE(passwd->warnings[0].find("../../../../etc/passwd\" leaves"), std::string::npos) << passwd->warnings[0];
  // A texture path in an MTL is confined to the MTL's folder.
  test::write_text(dir / "models" / "t.mtl", "newmtl a\nmap_Kd /etc/passwd\n");
  test::write_text(dir / "models" / "t.obj", "mtllib t.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  auto t = load_model(dir / "models" / "t.obj");
  ASSERT_TRUE(t.ok());
  ASSERT_FALSE(t->warnings.empty());
  EXPECT_NE(t->warnings[0].find("t.mtl: path \"/etc/passwd\" leaves"), std::string::npos) << t->warnings[0];

  LoadOptions trusted;
  trusted.allow_outside_paths = true;
  auto ok = load_model(dir / "models" / "m.obj", trusted);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_TRUE(ok->warnings.empty());
  EXPECT_FLOAT_EQ(ok->submeshes[0].base_color[1], 0.f);
}

TEST(Obj, ValueBeyondFloatRangeIsDroppedAndCountedNotFatal) {
  auto r = parse_obj("v 0 0 0\nv 1e39 0 0\nv 1 1 1\nv 1e-50 2 2\n", "big.obj", "/");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->point_count(), 3u);
  EXPECT_EQ(r->dropped_non_finite, 1u);
  EXPECT_FLOAT_EQ(r->positions[6], 0.f);  // too small to represent reads as zero
  auto mesh = parse_obj("v 0 0 0\nv -1e39 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 3 4\n", "bigmesh.obj", "/");
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->triangle_count(), 1u);
}

TEST(Obj, MissingMaterialLibraryWarnsOnceWithACount) {
  test::TempDir dir;
  std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (int i = 0; i < 500; ++i) obj += "mtllib gone.mtl\nusemtl nowhere\nf 1 2 3\n";
  test::write_text(dir / "m.obj", obj);
  auto r = load_model(dir / "m.obj");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->warnings.size(), 2u);
  EXPECT_NE(r->warnings[0].find("\"gone.mtl\" not loaded (500 mtllib lines)"), std::string::npos) << r->warnings[0];
  EXPECT_NE(r->warnings[1].find("\"nowhere\" is not defined (500 uses)"), std::string::npos) << r->warnings[1];
}

TEST(Gltf, BufferUriOutsideTheModelsFolderIsRefusedUnlessAllowed) {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "models");
  std::string bin;
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  bin.append(reinterpret_cast<const char*>(pos), 36);
  const uint16_t idx[4] = {0, 1, 2, 0};
  bin.append(reinterpret_cast<const char*>(idx), 8);
  test::write_text(dir / "tri.bin", bin);
  auto gltf = [](const std::string& uri) {
    return R"({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
      "buffers": [{"byteLength": 44, "uri": ")" +
           uri + R"("}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                    {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]})";
  };
  test::write_text(dir / "models" / "up.gltf", gltf("../tri.bin"));
  test::write_text(dir / "models" / "passwd.gltf", gltf("../../../../etc/passwd"));
  auto r = load_model(dir / "models" / "passwd.gltf");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("passwd.gltf"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("\"../../../../etc/passwd\" leaves the model's folder"), std::string::npos)
      << r.error().message;
  auto up = load_model(dir / "models" / "up.gltf");
  ASSERT_FALSE(up.ok());
  EXPECT_NE(up.error().message.find("\"../tri.bin\" leaves"), std::string::npos) << up.error().message;
  LoadOptions trusted;
  trusted.allow_outside_paths = true;
  auto ok = load_model(dir / "models" / "up.gltf", trusted);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->triangle_count(), 1u);
  // Inside the folder needs no permission.
  std::filesystem::copy_file(dir / "tri.bin", dir / "models" / "tri.bin");
  test::write_text(dir / "models" / "in.gltf", gltf("tri.bin"));
  auto in = load_model(dir / "models" / "in.gltf");
  ASSERT_TRUE(in.ok()) << in.error().message;
}

TEST(Gltf, FloatIndicesAreRefusedByName) {
  // Found by fuzz_gltf: a float accessor as indices (value 5.3e36) reached an out-of-range
  // conversion while the error message was built. The spec allows unsigned integers only.
  test::TempDir dir;
  std::string bin;
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  bin.append(reinterpret_cast<const char*>(pos), 36);
  const float idx[3] = {0.0f, 5.3e36f, std::nanf("")};
  bin.append(reinterpret_cast<const char*>(idx), 12);
  test::write_text(dir / "tri.bin", bin);
  test::write_text(dir / "float_indices.gltf", R"({"asset": {"version": "2.0"},
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"byteLength": 48, "uri": "tri.bin"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5126, "count": 3, "type": "SCALAR"}]})");
  auto r = load_model(dir / "float_indices.gltf");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("float_indices.gltf"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("indices accessor 1 has componentType 5126"), std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace fog::scenes
