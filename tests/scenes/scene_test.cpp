#include <gtest/gtest.h>

#include "fog/core/units.hpp"
#include "fog/scenes/scene.hpp"

namespace fog::scenes {
namespace {

TEST(Scene, ModelsPosesAndStyles) {
  auto r = parse_scene(R"({"background": [0.1, 0.2, 0.3], "models": [
      {"path": "m/a.ply", "position_m": [1, 0, 0], "rotation_deg": [0, 90, 0], "scale": 2, "point_size_px": 4, "point_style": "fixed"},
      {"dataset": "../acq/run1", "flow": "stereo", "params": {"frame_step": 4}}]})",
                       "/x/scene.json", {.extra_roots = {"/acq"}});  // the data set lies outside /x
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->models.size(), 2u);
  EXPECT_EQ(r->models[0].path, std::filesystem::path("/x/m/a.ply"));
  EXPECT_EQ(r->models[0].point_style, PointStyle::kFixed);
  Vec3 p = r->models[0].transform() * Vec3(0, 0, 1);  // rotate +z about y by 90 -> +x, scale 2, +1 x
  EXPECT_NEAR(p.x(), 3.0, 1e-9);
  EXPECT_EQ(r->models[1].dataset, std::filesystem::path("/acq/run1"));
  EXPECT_EQ(r->models[1].flow, "stereo");
  EXPECT_EQ(r->models[1].params.at("frame_step"), 4);
  EXPECT_DOUBLE_EQ(r->background[2], 0.3);
}

TEST(Scene, Errors) {
  auto r = parse_scene(R"({"background": [2, 0, 0], "models": [{"pth": "a.ply"}, {"path": "a.ply", "dataset": "d"}]})",
                       "s.json");
  ASSERT_FALSE(r.ok());
  const auto& m = r.error().message;
  EXPECT_NE(m.find("s.json: background[0]: expected an array of 3 numbers between 0 and 1"), std::string::npos) << m;
  EXPECT_NE(m.find("models[0].pth: unknown field (did you mean \"path\"?)"), std::string::npos) << m;
  EXPECT_NE(m.find("models[1]: give either"), std::string::npos) << m;

  auto p = parse_scene(R"({"models": [{"path": "a.ply", "params": {}}, {"dataset": "d", "params": [1]}]})", "p.json");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("models[0].params: only meaningful with \"dataset\""), std::string::npos)
      << p.error().message;
  EXPECT_NE(p.error().message.find("models[1].params: must be an object"), std::string::npos) << p.error().message;
}

}  // namespace
}  // namespace fog::scenes
