// Scene entries' units, up_axis and fit (ModelEntry::placement), their parse errors, and the
// loaders' warnings aggregated per kind (Model::add_warning).
#include <gtest/gtest.h>

#include "fog/scenes/loaders.hpp"
#include "fog/scenes/scene.hpp"
#include "fog/test/support.hpp"

namespace fog::scenes {
namespace {

constexpr double kFilmH = 1.5;

ModelEntry entry(const std::string& keys) {
  auto r = parse_scene(R"({"models": [{"path": "m.ply")" + keys + "}]}", "/x/s.json");
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? r->models.at(0) : ModelEntry{};
}

Bounds box(std::array<float, 3> lo, std::array<float, 3> hi) {
  Bounds b;
  b.extend(lo[0], lo[1], lo[2]);
  b.extend(hi[0], hi[1], hi[2]);
  return b;
}

// The placed bounding box of `b`.
std::pair<Vec3, Vec3> placed(const ModelEntry& e, const Bounds& b) {
  const Eigen::Affine3d t = e.placement(b, kFilmH);
  Vec3 lo = Vec3::Constant(1e300), hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p = t * Vec3(c & 1 ? b.max[0] : b.min[0], c & 2 ? b.max[1] : b.min[1], c & 4 ? b.max[2] : b.min[2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

void expect_vec(const Vec3& got, const Vec3& want, const std::string& what) {
  EXPECT_LT((got - want).norm(), 1e-6) << what << ": got " << got.transpose() << ", want " << want.transpose();
}

TEST(Placement, EntriesWithoutTheNewKeysKeepTheirTransform) {
  const auto e = entry(R"(, "position_m": [1, 2, 3], "rotation_deg": [10, 20, 30], "scale": 2)");
  const Bounds b = box({-5, 0, 1}, {7, 3, 9});
  EXPECT_TRUE(e.placement(b, kFilmH).matrix().isApprox(e.transform().matrix(), 1e-12));
  EXPECT_FALSE(e.fit);
  EXPECT_EQ(e.units_m, 1.0);
  EXPECT_EQ(e.up_axis, UpAxis::kPosY);
}

TEST(Placement, UnitsByNameAndByNumber) {
  const Bounds b = box({0, 0, 0}, {1, 1, 1});
  for (const auto& [keys, metres] : std::vector<std::pair<std::string, double>>{{R"(, "units": "mm")", 0.001},
                                                                                {R"(, "units": "cm")", 0.01},
                                                                                {R"(, "units": "in")", 0.0254},
                                                                                {R"(, "units": "m")", 1.0},
                                                                                {R"(, "units": 0.3048)", 0.3048}}) {
    const auto e = entry(keys);
    expect_vec(e.placement(b, kFilmH) * Vec3(1000, 0, 0), Vec3(1000 * metres, 0, 0), keys);
  }
}

TEST(Placement, EveryUpAxisBecomesPlusYAndStaysRightHanded) {
  const Bounds b = box({0, 0, 0}, {1, 1, 1});
  const std::vector<std::pair<std::string, Vec3>> axes{{"x", {1, 0, 0}},   {"-x", {-1, 0, 0}}, {"y", {0, 1, 0}},
                                                       {"-y", {0, -1, 0}}, {"z", {0, 0, 1}},   {"-z", {0, 0, -1}}};
  for (const auto& [name, file_up] : axes) {
    const auto e = entry(R"(, "up_axis": ")" + name + "\"");
    const Eigen::Affine3d t = e.placement(b, kFilmH);
    expect_vec(t.linear() * file_up, Vec3(0, 1, 0), "up_axis " + name);
    EXPECT_NEAR(t.linear().determinant(), 1.0, 1e-12) << name;
  }
  // The documented forward axes: a y-down camera looks into the film from the front viewer's side,
  // a z-up scanner's +y points away from the front viewer.
  expect_vec(entry(R"(, "up_axis": "-y")").placement(b, kFilmH).linear() * Vec3(0, 0, 1), Vec3(0, 0, -1), "-y fwd");
  expect_vec(entry(R"(, "up_axis": "z")").placement(b, kFilmH).linear() * Vec3(0, 1, 0), Vec3(0, 0, -1), "z fwd");
}

TEST(Placement, FitCentreScalesTheLargestExtentAndCentresIt) {
  // A bust in millimetres, z up, 1.6 km from the origin: 400 x 300 x 600 mm.
  const Bounds b = box({1.6e6f, 0, 0}, {1.6e6f + 400, 300, 600});
  const auto e = entry(R"(, "units": "mm", "up_axis": "z", "fit": {"size_m": 1.2, "anchor": "centre"})");
  const auto [lo, hi] = placed(e, b);
  expect_vec(0.5 * (lo + hi), Vec3::Zero(), "centre");
  EXPECT_NEAR((hi - lo).maxCoeff(), 1.2, 1e-6);
  EXPECT_NEAR(hi.y() - lo.y(), 1.2, 1e-6);  // the 600 mm along z is now the height
}

TEST(Placement, FitAlongAnAxisWithoutSizeAndOnTheFloor) {
  const Bounds b = box({-2, 10, -1}, {2, 13, 1});  // 4 x 3 x 2
  {
    const auto [lo, hi] = placed(entry(R"(, "fit": {"size_m": 0.6, "axis": "y"})"), b);
    EXPECT_NEAR(hi.y() - lo.y(), 0.6, 1e-9);
    EXPECT_NEAR(hi.x() - lo.x(), 0.8, 1e-9);
  }
  {
    const auto [lo, hi] = placed(entry(R"(, "fit": {"anchor": "floor"})"), b);  // no rescaling
    EXPECT_NEAR(lo.y(), -kFilmH / 2, 1e-9);
    EXPECT_NEAR(hi.y() - lo.y(), 3.0, 1e-9);
    EXPECT_NEAR(lo.x() + hi.x(), 0.0, 1e-9);
    EXPECT_NEAR(lo.z() + hi.z(), 0.0, 1e-9);
  }
  {
    const auto e = entry(R"(, "fit": {"size_m": 2, "anchor": "origin"})");
    expect_vec(e.placement(b, kFilmH) * Vec3(0, 0, 0), Vec3::Zero(), "origin stays");
    expect_vec(e.placement(b, kFilmH) * Vec3(1, 0, 0), Vec3(0.5, 0, 0), "scaled by 2/4");
  }
}

TEST(Placement, PositionRotationAndScaleApplyAfterTheFit) {
  const Bounds b = box({5, 5, 5}, {7, 6, 6});
  const auto e = entry(R"(, "fit": {"size_m": 1}, "position_m": [0.5, 0, -1], "rotation_deg": [0, 90, 0], "scale": 2)");
  const auto [lo, hi] = placed(e, b);
  expect_vec(0.5 * (lo + hi), Vec3(0.5, 0, -1), "centre at position_m");
  EXPECT_NEAR(hi.z() - lo.z(), 2.0, 1e-9);  // the 2-unit x extent, fitted to 1, scaled 2, turned onto z
}

TEST(Placement, AFlatOrEmptyModelIsNotRescaled) {
  const auto e = entry(R"(, "fit": {"size_m": 1, "axis": "z"})");
  const Bounds flat = box({0, 0, 0}, {2, 1, 0});
  expect_vec(e.placement(flat, kFilmH).linear() * Vec3(1, 0, 0), Vec3(1, 0, 0), "flat along z");
  EXPECT_TRUE(e.placement(Bounds{}, kFilmH).matrix().allFinite());
}

TEST(Placement, BadKeysNameTheEntryAndField) {
  auto r = parse_scene(R"({"models": [
      {"path": "a.ply", "units": "furlong"}, {"path": "b.ply", "units": -1}, {"path": "c.ply", "up_axis": "w"},
      {"path": "d.ply", "fit": {"anchor": "center", "size_m": 0}}, {"path": "e.ply", "fit": {"sise_m": 1}},
      {"path": "f.ply", "fit": 3}]})",
                       "s.json");
  ASSERT_FALSE(r.ok());
  const auto& m = r.error().message;
  for (const char* want : {"s.json: models[0].units: expected \"m\", \"cm\", \"mm\", \"in\" or a number",
                           "models[1].units: expected metres per file unit between 1e-9 and 1e9, got -1",
                           "models[2].up_axis: expected one of \"x\", \"-x\", \"y\", \"-y\", \"z\", \"-z\", got \"w\"",
                           "models[3].fit.anchor: expected one of \"centre\", \"floor\", \"origin\", got \"center\" "
                           "(did you mean \"centre\"?)",
                           "models[3].fit.size_m:", "models[4].fit.sise_m: unknown field (did you mean \"size_m\"?)",
                           "models[5].fit: expected an object, got 3"}) {
    EXPECT_NE(m.find(want), std::string::npos) << "missing: " << want << "\nin:\n" << m;
  }
}

TEST(Placement, KeysPrintAsTheSceneSpellsThem) {
  const auto e = entry(R"(, "units": "mm", "up_axis": "-z", "fit": {"size_m": 1.2, "anchor": "floor", "axis": "x"})");
  const Json j = placement_keys_json(e);
  EXPECT_EQ(j.at("units"), "mm");
  EXPECT_EQ(j.at("up_axis"), "-z");
  EXPECT_EQ(j.at("fit").at("size_m"), 1.2);
  EXPECT_EQ(j.at("fit").at("anchor"), "floor");
  EXPECT_EQ(j.at("fit").at("axis"), "x");
  EXPECT_EQ(placement_keys_json(entry(R"(, "units": 0.5)")).at("units"), 0.5);
}

TEST(ModelWarnings, OneLinePerKindWithACount) {
  Model m;
  m.add_warning("missing texture", "a.png");
  m.add_warning("corrupt texture", "b.png: bad header");
  m.add_warning("missing texture", "c.png");
  m.add_warning("missing texture", "d.png");
  ASSERT_EQ(m.warnings.size(), 2u);
  EXPECT_EQ(m.warnings[0], "missing texture: a.png (3 times)");
  EXPECT_EQ(m.warnings[1], "corrupt texture: b.png: bad header");
}

TEST(ModelWarnings, ObjMissingAndCorruptTexturesAreCountedPerKind) {
  test::TempDir dir;
  std::string mtl, obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
  for (int i = 0; i < 40; ++i) {
    mtl += "newmtl gone" + std::to_string(i) + "\nmap_Kd gone" + std::to_string(i) + ".png\n";
    obj += "usemtl gone" + std::to_string(i) + "\nf 1/1 2/2 3/3\n";
  }
  test::write_text(dir / "bad.png", "not a png at all");
  mtl += "newmtl bad\nmap_Kd bad.png\n";
  obj += "usemtl bad\nf 1/1 2/2 3/3\n";
  test::write_text(dir / "m.mtl", mtl);
  test::write_text(dir / "m.obj", obj);
  auto r = load_model(dir / "m.obj");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->warnings.size(), 2u);
  EXPECT_NE(r->warnings[0].find("missing texture: "), std::string::npos) << r->warnings[0];
  EXPECT_NE(r->warnings[0].find("gone0.png"), std::string::npos) << r->warnings[0];
  EXPECT_NE(r->warnings[0].find("(40 times)"), std::string::npos) << r->warnings[0];
  EXPECT_NE(r->warnings[1].find("corrupt texture: "), std::string::npos) << r->warnings[1];
  EXPECT_NE(r->warnings[1].find("bad.png"), std::string::npos) << r->warnings[1];
}

}  // namespace
}  // namespace fog::scenes
