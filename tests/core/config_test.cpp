#include "fog/core/config.hpp"

#include <gtest/gtest.h>

namespace fog {
namespace {

TEST(Config, ReportsAllErrorsWithPathsAndDidYouMean) {
  auto json = parse_json(R"({"screen": {"widht_m": 2.0, "height_m": -1},
                             "outputs": [{"name": "a", "size_px": [10, "x"]}]})",
                         "inst.json");
  ASSERT_TRUE(json.ok());
  Diagnostics diag("inst.json");
  JsonObject root(*json, "", diag);
  auto screen = root.object("screen", true);
  double w = 0, h = 0;
  screen->get("width_m", w, true, 0.01, 100);
  screen->get("height_m", h, true, 0.01, 100);
  screen->finish();
  for (auto& out : root.objects("outputs", true)) {
    std::array<int, 2> size{};
    out.get("size_px", size, true, 1, 16384);
    std::string name;
    out.get("name", name, true);
    out.finish();
  }
  root.finish();
  ASSERT_EQ(diag.messages().size(), 4u) << diag.to_string();
  std::string all = diag.to_string();
  EXPECT_NE(all.find("inst.json: screen.width_m: required field is missing"), std::string::npos) << all;
  EXPECT_NE(all.find("screen.height_m: expected a number between 0.01 and 100, got -1"), std::string::npos) << all;
  EXPECT_NE(all.find("outputs[0].size_px[1]: expected an array of 2 integers"), std::string::npos) << all;
  EXPECT_NE(all.find("screen.widht_m: unknown field (did you mean \"width_m\"?)"), std::string::npos) << all;
}

TEST(Config, SyntaxErrorNamesLineAndColumn) {
  auto json = parse_json("{\n  \"a\": 1,\n  \"b\": ]\n}", "x.json");
  ASSERT_FALSE(json.ok());
  EXPECT_NE(json.error().message.find("x.json:3:"), std::string::npos) << json.error().message;
}

TEST(Config, NumberOverflowIsAnErrorNotACrash) {
  // Found by the tracker-calibration fuzzer: nlohmann throws out_of_range (not parse_error) here.
  auto json = parse_json(R"({"scale": 4e111111})", "big.json");
  ASSERT_FALSE(json.ok());
  EXPECT_NE(json.error().message.find("big.json: invalid JSON"), std::string::npos) << json.error().message;
}

TEST(Config, EnumSuggestsNearMiss) {
  auto json = parse_json(R"({"stereo": "anaglif"})", "f.json");
  Diagnostics diag("f.json");
  JsonObject root(*json, "", diag);
  std::string mode = "mono";
  EXPECT_FALSE(root.get_enum("stereo", mode, {"mono", "anaglyph"}));
  EXPECT_EQ(mode, "mono");
  EXPECT_NE(diag.to_string().find("did you mean \"anaglyph\""), std::string::npos) << diag.to_string();
}

TEST(Config, CommentsAreAllowed) {
  auto json = parse_json("{ // a comment\n \"a\": 1 /* another */ }", "c.json");
  ASSERT_TRUE(json.ok()) << json.error().message;
  EXPECT_EQ((*json)["a"], 1);
}

}  // namespace
}  // namespace fog
