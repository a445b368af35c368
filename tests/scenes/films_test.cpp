// Installations with several films posed in the room frame R (`films`), outputs naming their
// film, per-film touch sections and the cluster's rank map; the single-film file stays S = R.
#include <gtest/gtest.h>

#include <numbers>

#include "fog/scenes/installation.hpp"

namespace fog::scenes {
namespace {

const char* kThreeFilms = R"({
  "version": 1,
  "films": [
    {"name": "left", "width_m": 2.0, "height_m": 1.5, "position_m": [-1.0, 0, 0]},
    {"name": "right", "width_m": 2.0, "height_m": 1.5, "position_m": [1.0, 0, 0], "touch": "touch_right"},
    {"name": "side", "width_m": 1.5, "height_m": 1.5, "position_m": [2.5, 0, -1.0], "rotation_deg": [0, 90, 0]}
  ],
  "outputs": [
    {"name": "left-front", "film": "left", "view": "front", "size_px": [320, 240]},
    {"name": "left-back", "film": "left", "view": "back", "size_px": [320, 240]},
    {"name": "right-front", "film": "right", "view": "front", "size_px": [320, 240]},
    {"name": "right-back", "film": "right", "view": "back", "size_px": [320, 240]},
    {"name": "side-front", "film": "side", "view": "front", "size_px": [240, 240]},
    {"name": "side-back", "film": "side", "view": "back", "size_px": [240, 240]}
  ],
  "cluster": {"ranks": [{"films": ["left"]}, {"outputs": ["right-front", "right-back"]}, {"films": ["side"]}],
              "frame_timeout_s": 1.5},
  "scene": "scene.json",
  "touch": {"anything": "the left film's scanner"},
  "touch_right": {"anything": "the right film's scanner"}
})";

TEST(Films, ThreeFilmsParseWithPosesOutputsAndRanks) {
  auto r = parse_installation(kThreeFilms, "/site/three.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->films.size(), 3u);
  EXPECT_DOUBLE_EQ(r->screen_width_m, 2.0);  // the first film's, for single-film callers
  EXPECT_EQ(r->films[0].touch_section, "touch");
  EXPECT_EQ(r->films[1].touch_section, "touch_right");
  EXPECT_EQ(r->films[2].touch_section, "");
  EXPECT_EQ(r->outputs[4].film, "side");
  EXPECT_EQ(r->outputs[4].film_index, 2u);
  // The side film's +x (its right, seen from its front) points along R's -z, its normal along +x.
  const Isometry3 t = r->T_R_from_S(2);
  EXPECT_TRUE((t.linear() * Vec3::UnitX()).isApprox(-Vec3::UnitZ(), 1e-12));
  EXPECT_TRUE((t.linear() * Vec3::UnitZ()).isApprox(Vec3::UnitX(), 1e-12));
  EXPECT_TRUE((t * Vec3::Zero()).isApprox(Vec3(2.5, 0, -1.0), 1e-12));
  EXPECT_DOUBLE_EQ(r->cluster.frame_timeout_s, 1.5);
  ASSERT_EQ(r->cluster.ranks.size(), 3u);
  EXPECT_EQ(r->cluster.ranks[0], (std::vector<size_t>{0, 1}));
  EXPECT_EQ(r->cluster.ranks[1], (std::vector<size_t>{2, 3}));
  EXPECT_EQ(r->cluster.ranks[2], (std::vector<size_t>{4, 5}));
  auto mine = outputs_of_rank(*r, 1, 3);
  ASSERT_TRUE(mine.ok()) << mine.error().message;
  EXPECT_EQ(*mine, (std::vector<size_t>{2, 3}));
  auto wrong = outputs_of_rank(*r, 0, 2);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("cluster.ranks: lists 3 ranks but the job has 2"), std::string::npos)
      << wrong.error().message;
}

TEST(Films, SingleFilmFileIsOneFilmWhoseFrameIsTheRoom) {
  auto r = parse_installation(R"({"version": 1, "screen": {"width_m": 3, "height_m": 2},
    "outputs": [{"name": "a", "view": "front", "size_px": [64, 48]}, {"name": "b", "view": "back", "size_px": [64, 48]},
                {"name": "c", "view": "back", "size_px": [64, 48]}],
    "scene": "s.json"})",
                              "one.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->films.size(), 1u);
  EXPECT_EQ(r->films[0].name, "screen");
  EXPECT_DOUBLE_EQ(r->films[0].width_m, 3);
  EXPECT_TRUE(r->T_R_from_S(0).matrix().isIdentity());
  EXPECT_EQ(r->films[0].touch_section, "");  // no touch section in this file
  for (const auto& o : r->outputs) {
    EXPECT_EQ(o.film, "screen");
    EXPECT_EQ(o.film_index, 0u);
  }
  // Without a cluster section outputs are dealt round-robin.
  EXPECT_EQ(*outputs_of_rank(*r, 0, 2), (std::vector<size_t>{0, 2}));
  EXPECT_EQ(*outputs_of_rank(*r, 1, 2), (std::vector<size_t>{1}));
  EXPECT_FALSE(outputs_of_rank(*r, 2, 2).ok());
}

TEST(Films, ErrorsNameTheFileAndJsonPath) {
  const char* bad = R"({
    "version": 1,
    "screen": {"width_m": 2, "height_m": 1.5},
    "films": [
      {"name": "a", "width_m": 0, "height_m": 1.5},
      {"name": "a", "width_m": 2, "height_m": 1.5, "touch": "touch_b", "rotation": [0, 90, 0]},
      {"name": "c", "width_m": 2, "height_m": 1.5, "touch": "tracking"}
    ],
    "outputs": [
      {"name": "o1", "film": "b", "view": "front", "size_px": [64, 48]},
      {"name": "o2", "film": "a", "view": "back", "size_px": [64, 48]}
    ],
    "cluster": {"ranks": [{"outputs": ["o2", "nope"]}, {"films": ["a"]}, {}]},
    "scene": "s.json"
  })";
  auto r = parse_installation(bad, "multi.json");
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message;
  for (const char* expected : {
           "multi.json: screen: give either \"screen\" (one film) or \"films\" (several), not both",
           "multi.json: films[0].width_m:",
           "multi.json: films[1].name: duplicate film name \"a\"",
           "multi.json: films[1].touch: names the top-level section \"touch_b\", which the file does not have",
           "multi.json: films[1].rotation: unknown field",
           "multi.json: films[2].touch: \"tracking\" is not a touch section",
           "multi.json: outputs[0].film: unknown film \"b\" (the films are: a, a, c)",
           "multi.json: cluster.ranks[0].outputs: unknown output \"nope\"",
           "multi.json: cluster.ranks[1].films: output \"o2\" is already rendered by rank 0",
           "multi.json: cluster.ranks[2]: needs \"outputs\" or \"films\"",
       }) {
    EXPECT_NE(m.find(expected), std::string::npos) << "missing: " << expected << "\nin:\n" << m;
  }
}

TEST(Films, EveryOutputNeedsARankAndFilmsNeedOne) {
  auto r = parse_installation(R"({"version": 1, "films": [],
    "outputs": [{"name": "a", "view": "front", "size_px": [64, 48]}], "scene": "s.json"})",
                              "empty.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("empty.json: films: needs at least one film"), std::string::npos)
      << r.error().message;
  r = parse_installation(R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
    "outputs": [{"name": "a", "view": "front", "size_px": [64, 48]}, {"name": "b", "view": "back", "size_px": [64, 48]}],
    "cluster": {"ranks": [{"outputs": ["a"]}]}, "scene": "s.json"})",
                         "unassigned.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("unassigned.json: cluster.ranks: output \"b\" is rendered by no rank"),
            std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace fog::scenes
