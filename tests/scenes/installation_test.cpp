#include <gtest/gtest.h>

#include "fog/scenes/installation.hpp"
#include "fog/test/support.hpp"

namespace fog::scenes {
namespace {

const char* kValid = R"({
  "version": 1,
  "screen": {"width_m": 2.0, "height_m": 1.5},
  "viewer": {"ipd_m": 0.065, "default_eye_front": [0, 0, 2], "default_eye_back": [0, 0, -2], "other_side": "mirror"},
  "outputs": [
    {"name": "front", "view": "front", "size_px": [1280, 800], "mirror_x": true, "stereo": "anaglyph"},
    {"name": "back", "view": "back", "size_px": [1024, 768], "warp_corners_px": [[10, 5], [1010, 0], [1024, 768], [0, 760]], "monitor": 1}
  ],
  "scene": "scenes/main.json",
  "touch": {"anything": "kept for the touch module"}
})";

TEST(Installation, ParsesEveryDocumentedField) {
  auto r = parse_installation(kValid, "/site/installation.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_DOUBLE_EQ(r->screen_width_m, 2.0);
  EXPECT_DOUBLE_EQ(r->viewer.ipd_m, 0.065);
  EXPECT_EQ(r->viewer.other_side, OtherSide::kMirror);
  ASSERT_EQ(r->outputs.size(), 2u);
  EXPECT_TRUE(r->outputs[0].mirror_x);
  EXPECT_EQ(r->outputs[0].stereo, StereoMode::kAnaglyph);
  EXPECT_EQ(r->outputs[1].view, Side::kBack);
  ASSERT_TRUE(r->outputs[1].warp_corners_px.has_value());
  EXPECT_DOUBLE_EQ((*r->outputs[1].warp_corners_px)[3][1], 760);
  EXPECT_EQ(r->outputs[1].monitor, "1");
  EXPECT_EQ(r->scene, std::filesystem::path("/site/scenes/main.json"));
  EXPECT_EQ(r->raw["touch"]["anything"], "kept for the touch module");
  EXPECT_EQ(r->first_output_for(Side::kBack)->name, "back");
}

TEST(Installation, ReportsEveryErrorAtOnceWithJsonPaths) {
  const char* bad = R"({
    "version": 1,
    "screen": {"width_m": "2", "heigth_m": 1.5},
    "viewer": {"other_side": "mirrored", "default_eye_front": [0, 0, -1]},
    "outputs": [
      {"name": "front", "view": "front", "size_px": [1280, 800]},
      {"name": "back", "view": "side", "size_px": [1024], "mirror": true}
    ],
    "scene": 3
  })";
  auto r = parse_installation(bad, "inst.json");
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message;
  for (const char* expected : {
           "inst.json: screen.width_m: expected a number",
           "inst.json: screen.height_m: required field is missing",
           "inst.json: screen.heigth_m: unknown field (did you mean \"height_m\"?)",
           "inst.json: viewer.other_side: expected one of \"spectator\", \"mirror\", \"off\", got \"mirrored\" (did "
           "you mean \"mirror\"?)",
           "inst.json: viewer.default_eye_front: must be on the front side (z > 0)",
           "inst.json: outputs[1].view: expected one of \"front\", \"back\"",
           "inst.json: outputs[1].size_px: expected an array of 2 integers between 1 and 16384",
           "inst.json: outputs[1].mirror: unknown field (did you mean \"mirror_x\"?)",
           "inst.json: scene: expected a string, got 3",
       }) {
    EXPECT_NE(m.find(expected), std::string::npos) << "missing: " << expected << "\nin:\n" << m;
  }
}

TEST(Installation, MissingVersionAndOutOfRangeValues) {
  auto r =
      parse_installation(R"({"screen": {"width_m": 0, "height_m": 1e9}, "outputs": [], "scene": "s.json"})", "i.json");
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message;
  EXPECT_NE(m.find("i.json: version: required field is missing"), std::string::npos) << m;
  EXPECT_NE(m.find("screen.width_m: expected a number between 0.01 and 100, got 0"), std::string::npos) << m;
  EXPECT_NE(m.find("outputs: needs at least one output"), std::string::npos) << m;
}

TEST(Installation, WarpMustBeConvexAndSectionParsersRunInTheSamePass) {
  std::string text = kValid;
  text.replace(text.find("[[10, 5], [1010, 0], [1024, 768], [0, 760]]"), 43,
               "[[0, 0], [1024, 768], [1024, 0], [0, 768]]");
  int calls = 0;
  SectionParser touch{"touch", [&](JsonObject& s) {
                        ++calls;
                        std::string v;
                        s.get("anything", v);
                        s.get("required_thing", v, true);
                        s.finish();
                      }};
  auto r = parse_installation(text, "w.json", std::span<const SectionParser>(&touch, 1));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(calls, 1);
  EXPECT_NE(r.error().message.find("outputs[1].warp_corners_px: the corners"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("w.json: touch.required_thing: required field is missing"), std::string::npos)
      << r.error().message;
}

TEST(Installation, FileErrorsNameTheFile) {
  auto r = load_installation("/nonexistent/inst.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/inst.json"), std::string::npos);
  auto s = parse_installation("{\"version\": 1,,}", "syntax.json");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("syntax.json:1:"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace fog::scenes
