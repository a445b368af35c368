#include "fog/core/config.hpp"

#include <gtest/gtest.h>

#include "fog/core/config_version.hpp"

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

TEST(Config, AnUnknownVersionSaysWhichVersionsAreKnown) {
  auto json = parse_json(R"({"a": {"version": 2}, "b": {"version": 4}, "c": {"version": "1"}, "d": {}})", "f.json");
  ASSERT_TRUE(json.ok());
  Diagnostics diag("f.json");
  JsonObject root(*json, "", diag);
  int a = 0, b = 0, c = 0, d = 7;
  auto oa = root.object("a");
  EXPECT_FALSE(get_version(*oa, "version", a, 1));
  auto ob = root.object("b");
  EXPECT_FALSE(get_version(*ob, "version", b, 3));
  auto oc = root.object("c");
  EXPECT_FALSE(get_version(*oc, "version", c, 1));
  auto od = root.object("d");
  EXPECT_FALSE(get_version(*od, "version", d, 1, false));
  EXPECT_EQ(d, 7);  // absent and optional: the default stays
  const std::string all = diag.to_string();
  EXPECT_NE(all.find("f.json: a.version: 2 is not a version this build knows (it reads 1)"), std::string::npos) << all;
  EXPECT_NE(all.find("f.json: b.version: 4 is not a version this build knows (it reads 1 to 3)"), std::string::npos)
      << all;
  EXPECT_NE(all.find("f.json: c.version: \"1\" is not a version this build knows"), std::string::npos) << all;
  EXPECT_EQ(diag.messages().size(), 3u) << all;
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
