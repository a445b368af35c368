// Hostile installation and scene files and textures (issue #20), all generated here: nesting that
// used to overflow the stack, model paths that leave the scene's folder, textures whose header
// declares more pixels than the GL or the memory budget allow, outputs past the documented size.
#include <sys/resource.h>
#include <zlib.h>

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "fog/scenes/installation.hpp"
#include "fog/scenes/loaders.hpp"
#include "fog/scenes/scene.hpp"
#include "fog/test/support.hpp"

namespace fog::scenes {
namespace {

size_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<size_t>(u.ru_maxrss) * 1024;
}

std::string installation_with(const std::string& extra, const std::string& outputs = "") {
  return R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5}, "outputs": [)" +
         (outputs.empty() ? std::string(R"({"name": "f", "view": "front", "size_px": [64, 48]})") : outputs) +
         R"(], "scene": "scene.json")" + extra + "}";
}

TEST(HostileInstallation, TwoHundredThousandLevelsAreRefusedNotACrash) {
  // About 400 KB; used to overflow the stack (SIGSEGV) when the tree was copied recursively.
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  test::TempDir dir;
  test::write_text(dir / "deep.json", installation_with(R"(, "touch": {"x": )" + deep + "}"));
  auto r = load_installation(dir / "deep.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("deep.json:1:"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("nested deeper than 256 levels"), std::string::npos) << r.error().message;
}

TEST(HostileInstallation, DeepButAllowedSectionsAreKeptWithoutACopy) {
  const std::string deep = std::string(200, '[') + std::string(200, ']');
  auto r = parse_installation(installation_with(R"(, "runtime": {"x": )" + deep + "}"), "/site/i.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->raw["runtime"]["x"].is_array());
}

TEST(HostileScene, DeepParamsAreRefused) {
  const std::string deep = std::string(300, '{') + std::string(300, '}');
  std::string text = R"({"models": [{"dataset": "d", "params": {"a": )";
  for (int i = 0; i < 300; ++i) text += R"({"a": )";
  text += "1" + std::string(300, '}') + "}}]}";
  auto r = parse_scene(text, "/site/params.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/site/params.json:1:"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("256"), std::string::npos) << r.error().message;
}

TEST(HostileScene, ParamsAreMovedIntoTheEntry) {
  auto r = parse_scene(R"({"models": [{"dataset": "d", "params": {"frame_step": 4, "nested": [[1, 2]]}}]})",
                       "/site/scenes/s.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->models[0].params.at("frame_step"), 4);
  EXPECT_EQ(r->models[0].params.at("nested")[0][1], 2);
}

TEST(ScenePaths, ModelPathsOutsideTheSceneFolderAreRefusedByDefault) {
  auto r = parse_scene(R"({"models": [{"path": "ok/a.ply"}, {"path": "../../etc/passwd.ply"},
                                      {"path": "/etc/b.ply"}, {"dataset": "../acq"}]})",
                       "/site/scenes/s.json");
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message;
  EXPECT_EQ(m.find("models[0]"), std::string::npos) << m;
  EXPECT_NE(m.find("/site/scenes/s.json: models[1].path: \"../../etc/passwd.ply\" resolves to /etc/passwd.ply, "
                   "outside the folders a scene may read (\"/site/scenes\")"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("asset_roots"), std::string::npos) << m;
  EXPECT_NE(m.find("models[2].path: \"/etc/b.ply\""), std::string::npos) << m;
  EXPECT_NE(m.find("models[3].dataset: \"../acq\" resolves to /site/acq"), std::string::npos) << m;
  // ".." that stays inside, and a name that only starts like the folder, are judged on components.
  EXPECT_TRUE(parse_scene(R"({"models": [{"path": "x/../a.ply"}]})", "/site/scenes/s.json").ok());
  EXPECT_FALSE(parse_scene(R"({"models": [{"path": "../scenes2/a.ply"}]})", "/site/scenes/s.json").ok());
}

TEST(ScenePaths, TheInstallationWidensThePolicy) {
  auto inst =
      parse_installation(installation_with(R"(, "asset_roots": ["models", "/srv/shared"])"), "/site/installation.json");
  ASSERT_TRUE(inst.ok()) << inst.error().message;
  ASSERT_EQ(inst->asset_paths.extra_roots.size(), 2u);
  EXPECT_EQ(inst->asset_paths.extra_roots[0], std::filesystem::path("/site/models"));
  const char* text = R"({"models": [{"path": "../models/a.ply"}, {"path": "/srv/shared/b.ply"}]})";
  auto ok = parse_scene(text, "/site/scenes/s.json", inst->asset_paths);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->models[0].path, std::filesystem::path("/site/models/a.ply"));
  auto still_out =
      parse_scene(R"({"models": [{"path": "../../etc/a.ply"}]})", "/site/scenes/s.json", inst->asset_paths);
  ASSERT_FALSE(still_out.ok());
  EXPECT_NE(still_out.error().message.find("\"/site/models\", \"/srv/shared\""), std::string::npos)
      << still_out.error().message;

  auto open = parse_installation(installation_with(R"(, "allow_paths_outside": true)"), "/site/installation.json");
  ASSERT_TRUE(open.ok()) << open.error().message;
  EXPECT_TRUE(
      parse_scene(R"({"models": [{"path": "../../etc/a.ply"}]})", "/site/scenes/s.json", open->asset_paths).ok());

  auto bad = parse_installation(installation_with(R"(, "asset_roots": "models", "allow_paths_outside": 1)"),
                                "/site/installation.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("asset_roots: expected an array of folder paths"), std::string::npos)
      << bad.error().message;
  EXPECT_NE(bad.error().message.find("allow_paths_outside: expected true or false"), std::string::npos)
      << bad.error().message;
}

// The first bytes of a PNG whose header declares w x h pixels of the colour type (4: grey and
// alpha, 2 bytes a pixel, which stb_image's own 1 GiB check lets through at 20000 x 20000; 6:
// RGBA): signature, IHDR and a token IDAT. The size must be refused before any pixel is decoded.
std::string png_header(uint32_t w, uint32_t h, char colour_type = 4) {
  auto be32 = [](std::string& s, uint32_t v) {
    for (int i = 3; i >= 0; --i) s.push_back(static_cast<char>(v >> (8 * i)));
  };
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr = "IHDR";
  be32(ihdr, w);
  be32(ihdr, h);
  ihdr += std::string(1, '\x08') + colour_type + std::string(3, '\0');
  be32(png, 13);
  png += ihdr;
  be32(png, static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(ihdr.data()), ihdr.size())));
  // An IDAT that would inflate to the first rows: what a real 389 KB file carries, in miniature.
  std::string idat = "IDAT" + std::string(64, '\0');
  be32(png, 64);
  png += idat;
  be32(png, static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(idat.data()), idat.size())));
  return png;
}

TEST(HostileTexture, A20000SquareHeaderIsRefusedBeforeDecoding) {
  const size_t rss_before = peak_rss_bytes();
  auto r = decode_texture(png_header(20000, 20000), "huge.png");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("huge.png: cannot decode image (image is 20000 x 20000 pixels, over the limit of "
                                   "16384 pixels a side)"),
            std::string::npos)
      << r.error().message;
  EXPECT_LT(peak_rss_bytes() - rss_before, size_t(16) << 20);  // decoding would need 2.4 GB
  auto rgba = decode_texture(png_header(20000, 20000, 6), "huge_rgba.png");
  ASSERT_FALSE(rgba.ok());
  EXPECT_NE(rgba.error().message.find("huge_rgba.png: cannot decode image (the header declares over 1 GiB of pixels"),
            std::string::npos)
      << rgba.error().message;
}

TEST(HostileTexture, TheMemoryBudgetCountsToo) {
  auto r = decode_texture(png_header(16384, 4097), "wide.png");  // 256 MiB + one row
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("over the texture budget of 256 MiB"), std::string::npos) << r.error().message;
}

TEST(HostileTexture, AnOverLimitTextureFailsOnlyThatTexture) {
  test::TempDir dir;
  test::write_text(dir / "huge.png", png_header(20000, 20000));
  test::write_text(dir / "m.mtl", "newmtl a\nKd 0.5 0.25 1\nmap_Kd huge.png\n");
  test::write_text(dir / "m.obj",
                   "mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  auto r = load_model(dir / "m.obj");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->triangle_count(), 1u);
  EXPECT_TRUE(r->textures.empty() || r->textures[0].rgba.empty());
  ASSERT_FALSE(r->submeshes.empty());
  EXPECT_FLOAT_EQ(r->submeshes[0].base_color[2], 1.f);  // the base colour stays
  ASSERT_FALSE(r->warnings.empty());
  std::string all;
  for (const auto& w : r->warnings) all += w + "\n";
  EXPECT_NE(all.find("20000 x 20000"), std::string::npos) << all;
}

TEST(HostileInstallation, OutputsPastTheDocumentedPixelLimitAreRefused) {
  auto ok = parse_installation(installation_with("", R"({"name": "a", "view": "front", "size_px": [8192, 8192]},
                               {"name": "b", "view": "back", "size_px": [16384, 4096]})"),
                               "/site/i.json");
  EXPECT_TRUE(ok.ok()) << ok.error().message;
  auto r = parse_installation(installation_with("", R"({"name": "a", "view": "front", "size_px": [16384, 16384]})"),
                              "/site/i.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/site/i.json: outputs[0].size_px: 16384 x 16384 is 268435456 pixels, over the "
                                   "limit of 67108864"),
            std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace fog::scenes
