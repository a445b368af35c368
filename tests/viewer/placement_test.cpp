// Placing models with a scene's units / up_axis / fit and checking them against the default eyes:
// the view-geometry warnings and the fitted clip planes (no GL), and the real models of
// ../shared/data/models rendered off-screen from the default eyes on both sides: each is drawn,
// its projected bounds lie inside the view, it is roughly centred and its up points up.
#include <gtest/gtest.h>

#include <filesystem>

#include "fog/scenes/loaders.hpp"
#include "fog/scenes/scene.hpp"
#include "fog/test/support.hpp"
#include "fog/viewer/placement_check.hpp"
#include "fog/viewer/projection.hpp"
#include "fog/viewer/renderer.hpp"
#include "render_fixtures.hpp"

namespace fog::viewer {
namespace {

namespace fs = std::filesystem;

// The bundled installation's film and default eyes.
scenes::Installation installation() {
  scenes::Installation inst;
  inst.screen_width_m = 2.0;
  inst.screen_height_m = 1.5;
  inst.viewer.default_eye_front = Vec3(0, 0.1, 2.2);
  inst.viewer.default_eye_back = Vec3(0, 0.1, -2.2);
  return inst;
}

SceneModel box_model(const std::string& name, const Vec3& lo, const Vec3& hi) {
  scenes::Model m;
  for (const Vec3& p : {lo, hi}) {
    for (int a = 0; a < 3; ++a) m.positions.push_back(float(p[a]));
  }
  m.recompute_bounds();
  SceneModel s;
  s.name = name;
  s.model = std::make_shared<const scenes::Model>(std::move(m));
  return s;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  return all;
}

TEST(PlacementWarnings, SayWhatIsWrongOncePerModel) {
  SceneContent c;
  c.models.push_back(box_model("fine", Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 0.5, 0.5)));
  c.models.push_back(box_model("bust", Vec3(0, 0, -1600), Vec3(0.4, 0.6, -1599.7)));
  c.models.push_back(box_model("aside", Vec3(50, 0, 0.5), Vec3(51, 1, 1)));
  c.models.push_back(box_model("porch", Vec3(-1, -1, 1), Vec3(1, 1, 3)));
  c.models.push_back(box_model("room", Vec3(-4, -1, -5), Vec3(4, 2, 5)));  // around everything: meant
  c.models.push_back(box_model("deep", Vec3(-0.5, -0.5, -300), Vec3(0.5, 0.5, 0)));
  const auto w = placement_warnings(c, installation());
  const std::string all = joined(w);
  ASSERT_EQ(w.size(), 4u) << all;
  EXPECT_NE(w[0].find("model \"bust\": lies beyond the far plane"), std::string::npos) << all;
  EXPECT_NE(w[0].find("viewer.far_m = 200 m"), std::string::npos) << all;
  EXPECT_NE(w[1].find("model \"aside\": lies outside every view from the default eyes"), std::string::npos) << all;
  EXPECT_NE(w[2].find("model \"porch\": the default front eye (0.00, 0.10, 2.20) is inside its bounds"),
            std::string::npos)
      << all;
  EXPECT_EQ(w[2].find("back eye"), std::string::npos) << all;
  EXPECT_NE(w[3].find("model \"deep\": reaches 302.2 m from the default front eye"), std::string::npos) << all;
  EXPECT_NE(w[3].find("; the default back eye"), std::string::npos) << all;  // two problems, one line
}

TEST(PlacementWarnings, TheModelLoadersLinesNameTheModel) {
  scenes::Model m;
  m.positions = {0, 0, 0};
  m.add_warning("missing texture", "a.png");
  m.add_warning("missing texture", "b.png");
  SceneContent c;
  SceneModel statue;
  statue.name = "statue";
  statue.model = std::make_shared<const scenes::Model>(m);
  c.models.push_back(statue);
  const auto w = model_load_warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "model \"statue\": missing texture: a.png (2 times)");
}

TEST(ClipRange, FollowsTheSceneWithinTheLimits) {
  SceneContent c;
  c.models.push_back(box_model("m", Vec3(-0.5, -0.5, -1), Vec3(0.5, 0.5, 1)));
  const auto corners = view_corners(Side::kFront, 2.0, 1.5);
  const auto r = fit_clip_range(c, corners, Vec3(0, 0, 2.2), 0.05, 200);
  EXPECT_NEAR(r.near_m, 0.6, 1e-9);        // half the nearest depth (1.2 m)
  EXPECT_NEAR(r.far_m, 3.2 * 1.01, 1e-9);  // just past the farthest depth
  // A model 1.6 km away cannot push the far plane past the installation's limit.
  c.models.push_back(box_model("far", Vec3(0, 0, -1600), Vec3(1, 1, -1599)));
  EXPECT_DOUBLE_EQ(fit_clip_range(c, corners, Vec3(0, 0, 2.2), 0.05, 200).far_m, 200);
  // Around the eye: near stays at the limit. Empty scene: the limits.
  c.models.push_back(box_model("room", Vec3(-4, -1, -5), Vec3(4, 2, 5)));
  EXPECT_DOUBLE_EQ(fit_clip_range(c, corners, Vec3(0, 0, 2.2), 0.05, 200).near_m, 0.05);
  const auto empty = fit_clip_range(SceneContent{}, corners, Vec3(0, 0, 2.2), 0.05, 200);
  EXPECT_DOUBLE_EQ(empty.near_m, 0.05);
  EXPECT_DOUBLE_EQ(empty.far_m, 200);
  // The film stays in range even when the model is close to the eye.
  SceneContent near;
  near.models.push_back(box_model("m", Vec3(-0.1, -0.1, 1.5), Vec3(0.1, 0.1, 1.6)));
  EXPECT_GE(fit_clip_range(near, corners, Vec3(0, 0, 2.2), 0.05, 200).far_m, 2.2);
}

TEST(FilmFit, ACubeOfTheReturnedSizeJustFits) {
  const auto inst = installation();
  const double s = scenes::film_fit_size_m(Vec3(1, 1, 1), inst, 1.0);
  // Front eye 2.2 m from the film, 0.1 m up: the cube's near bottom edge reaches the film's bottom.
  EXPECT_GT(s, 1.0);
  EXPECT_LT(s, 1.3);
  SceneContent c;
  c.models.push_back(box_model("cube", Vec3::Constant(-s / 2), Vec3::Constant(s / 2)));
  EXPECT_TRUE(placement_warnings(c, inst).empty()) << joined(placement_warnings(c, inst));
  // A flat panel may be wider than the cube.
  EXPECT_GT(scenes::film_fit_size_m(Vec3(1, 0.2, 0.01), inst, 1.0), s);
  EXPECT_EQ(scenes::film_fit_size_m(Vec3(0, 0, 0), inst), 0.0);
}

// The real models with what their files are: units, the file's up axis.
struct RealModel {
  const char* file;
  const char* up_axis;  // Stanford bunny: y up; lidar scan: z up; Kinect: y-down camera frame
};

class SharedModelPlacement : public ::testing::TestWithParam<RealModel> {};

// The model's points coloured by height along the file's own up axis (top third red, bottom
// third blue, the rest green), so the rendered image shows which way is up.
Result<scenes::Model> load_coloured(const scenes::ModelEntry& entry, const Vec3& file_up) {
  auto m = scenes::load_model(entry.path);
  if (!m) return m;
  float lo = 1e30f, hi = -1e30f;
  std::vector<float> h(m->point_count());
  for (size_t i = 0; i < h.size(); ++i) {
    h[i] = float(file_up.dot(Vec3(m->positions[i * 3], m->positions[i * 3 + 1], m->positions[i * 3 + 2])));
    lo = std::min(lo, h[i]);
    hi = std::max(hi, h[i]);
  }
  m->colors.assign(h.size() * 4, 255);
  for (size_t i = 0; i < h.size(); ++i) {
    const float f = (h[i] - lo) / std::max(hi - lo, 1e-9f);
    uint8_t* c = &m->colors[i * 4];
    c[0] = f > 2.f / 3 ? 255 : 0;
    c[1] = f >= 1.f / 3 && f <= 2.f / 3 ? 255 : 0;
    c[2] = f < 1.f / 3 ? 255 : 0;
  }
  return m;
}

Vec3 axis_vector(const std::string& up) {
  const double s = up[0] == '-' ? -1 : 1;
  const char a = up.back();
  return Vec3(a == 'x' ? s : 0, a == 'y' ? s : 0, a == 'z' ? s : 0);
}

TEST_P(SharedModelPlacement, FitsUprightAndInViewFromBothDefaultEyes) {
  const auto& rm = GetParam();
  FOG_REQUIRE_SHARED_DATA(std::string("models/") + rm.file);
  std::string why;
  GlContext* context = testing::offscreen(&why);
  if (!context) GTEST_SKIP() << "no OSMesa context: " << why;

  // The scene as an exhibit builder writes it: no hand arithmetic.
  const fs::path model_path = test::shared_data_dir() / "models" / rm.file;
  const std::string text = R"({"models": [{"path": ")" + model_path.string() + R"(", "units": "m", "up_axis": ")" +
                           rm.up_axis + R"(", "fit": {"size_m": 1.0, "anchor": "centre"}, "point_size_px": 2}]})";
  auto scene = scenes::parse_scene(text, "/placement/scene.json", {.allow_outside = true});
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const auto inst = installation();
  const Vec3 file_up = axis_vector(rm.up_axis);
  auto content = load_scene_content(
      *scene, [&](const scenes::ModelEntry& e) { return load_coloured(e, file_up); }, inst.screen_height_m);
  ASSERT_TRUE(content.ok()) << content.error().message;
  EXPECT_TRUE(placement_warnings(*content, inst).empty()) << joined(placement_warnings(*content, inst));

  auto renderer = Renderer::create(*context);
  ASSERT_TRUE(renderer.ok()) << renderer.error().message;
  ASSERT_TRUE((*renderer)->set_scene(*content).ok());
  const auto box = screen_bounds(content->models[0]);
  ASSERT_TRUE(box);
  constexpr int kW = 320, kH = 240;
  for (const auto& [side, eye] :
       {std::pair{Side::kFront, inst.viewer.default_eye_front}, std::pair{Side::kBack, inst.viewer.default_eye_back}}) {
    SCOPED_TRACE(std::string(rm.file) + ", " + to_string(side) + " view");
    ViewSpec v;
    v.side = side;
    v.eye_m = eye;
    v.size_px = {kW, kH};
    v.screen_width_m = inst.screen_width_m;
    v.screen_height_m = inst.screen_height_m;
    v.near_m = inst.viewer.near_m;
    v.far_m = inst.viewer.far_m;
    auto view = (*renderer)->render_view(v);
    ASSERT_TRUE(view.ok()) << view.error().message;
    auto image = (*renderer)->read_view(*view);
    ASSERT_TRUE(image.ok()) << image.error().message;
    const auto frustum = (*renderer)->frustum(*view);
    ASSERT_TRUE(frustum);

    // Every corner of the placed bounding box projects inside the view.
    for (int c = 0; c < 8; ++c) {
      const Vec3 p(c & 1 ? box->max_m.x() : box->min_m.x(), c & 2 ? box->max_m.y() : box->min_m.y(),
                   c & 4 ? box->max_m.z() : box->min_m.z());
      const auto px = project_to_pixel(*frustum, p, kW, kH);
      ASSERT_TRUE(px) << "corner " << p.transpose() << " is clipped";
      EXPECT_GE(px->x(), 0);
      EXPECT_LE(px->x(), kW);
      EXPECT_GE(px->y(), 0);
      EXPECT_LE(px->y(), kH);
    }
    // What was drawn: present, clear of the image border, roughly centred.
    int x0 = kW, x1 = -1, y0 = kH, y1 = -1;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const uint8_t* p = image->pixel(x, y);
        if (p[0] + p[1] + p[2] < 40) continue;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
    }
    ASSERT_GE(x1, 0) << "nothing drawn";
    EXPECT_GT(x0, 0);
    EXPECT_LT(x1, kW - 1);
    EXPECT_GT(y0, 0);
    EXPECT_LT(y1, kH - 1);
    EXPECT_NEAR(0.5 * (x0 + x1), kW / 2.0, kW * 0.15);
    EXPECT_NEAR(0.5 * (y0 + y1), kH / 2.0, kH * 0.15);
    EXPECT_GT(std::max(x1 - x0, y1 - y0), kH / 4) << "the model is drawn too small to see";
    // Up is up: the top of the model (red) is drawn above its bottom (blue).
    const auto top = testing::find_colour(*image, {255, 0, 0}, 60);
    const auto bottom = testing::find_colour(*image, {0, 0, 255}, 60);
    ASSERT_TRUE(top && bottom);
    EXPECT_LT(top->y(), bottom->y() - 10);
  }
}

INSTANTIATE_TEST_SUITE_P(Real, SharedModelPlacement,
                         ::testing::Values(RealModel{"bunny_zipper_ascii.ply", "y"},
                                           RealModel{"lidar_scan_cloudcompare.ply", "z"},
                                           RealModel{"office1_kinect.pcd", "-y"},
                                           RealModel{"platonic_shelf_ascii.ply", "y"}),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           return n.substr(0, n.find('.'));
                         });

}  // namespace
}  // namespace fog::viewer
