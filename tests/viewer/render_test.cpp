// Off-screen renders through OSMesa: markers at known 3D points land on the pixels the projection
// math predicts (both views, off-centre, close to the film, mirrored and warped outputs, stereo),
// golden images with tolerances, determinism, LOD budgets and bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "fog/core/log.hpp"
#include "fog/test/support.hpp"
#include "fog/viewer/projection.hpp"
#include "fog/viewer/renderer.hpp"
#include "fog/viewer/view_planner.hpp"
#include "render_fixtures.hpp"

namespace fog::viewer {
namespace {

using testing::Marker;
namespace fs = std::filesystem;

constexpr int kW = 320, kH = 240;
constexpr double kScreenW = 2.0, kScreenH = 1.5;

const std::vector<Marker>& markers() {
  static const std::vector<Marker> m{
      {{-0.6, 0.4, 0.3}, {255, 0, 0}},       {{0.5, -0.3, 0.2}, {0, 255, 0}},     {{0.0, 0.0, 0.0}, {0, 0, 255}},
      {{0.7, 0.5, -0.6}, {255, 255, 0}},     {{-0.4, -0.5, -1.2}, {255, 0, 255}}, {{0.2, 0.3, -2.5}, {0, 255, 255}},
      {{-0.8, -0.1, -0.3}, {255, 255, 255}}, {{0.3, 0.6, 0.5}, {255, 128, 0}},
  };
  return m;
}

class RenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    context_ = testing::offscreen(&why);
    if (!context_) GTEST_SKIP() << "no OSMesa context: " << why;
    auto r = Renderer::create(*context_, options_);
    ASSERT_TRUE(r.ok()) << r.error().message;
    renderer_ = std::move(*r);
  }
  void use_markers(double size_px) {
    SceneContent content;
    content.models.push_back(testing::place(testing::marker_cloud(markers()), size_px));
    ASSERT_TRUE(renderer_->set_scene(content).ok());
  }
  ViewSpec view(Side side, const Vec3& eye, std::array<int, 2> size = {kW, kH}) {
    ViewSpec v;
    v.side = side;
    v.eye_m = eye;
    v.size_px = size;
    v.screen_width_m = kScreenW;
    v.screen_height_m = kScreenH;
    v.near_m = 0.02;
    return v;
  }
  // Checks every marker that should be visible and well apart from the others; returns how many.
  int check_markers(const Image& image, const Frustum& f, int w, int h, int x_offset, const OutputMapping* mapping,
                    double tolerance_px, const std::string& what) {
    std::vector<std::optional<Vec2>> predicted;
    std::vector<bool> inside;
    for (const auto& m : markers()) {
      auto p = project_to_pixel(f, m.position_m, w, h);
      // Well inside this eye's image, so no part of the marker is clipped.
      inside.push_back(p && p->x() >= 4 && p->y() >= 4 && p->x() <= w - 4 && p->y() <= h - 4);
      if (p) {
        *p += Vec2(x_offset, 0);
        if (mapping) *p = mapping->view_to_output(*p);
      }
      predicted.push_back(p);
    }
    int checked = 0;
    for (size_t i = 0; i < markers().size(); ++i) {
      const auto& p = predicted[i];
      if (!p || !inside[i] || p->x() < 4 || p->y() < 4 || p->x() > image.width - 4 || p->y() > image.height - 4)
        continue;
      if (mapping && !mapping->output_to_view(*p + Vec2(0, -4))) continue;  // cut by the corner pin
      bool crowded = false;
      for (size_t j = 0; j < markers().size(); ++j) {
        if (j != i && predicted[j] && (*predicted[j] - *p).norm() < 8) crowded = true;
      }
      if (crowded) continue;
      Image part = image;
      if (w < image.width) {  // restrict to this eye's half
        for (int y = 0; y < image.height; ++y) {
          for (int x = 0; x < image.width; ++x) {
            if (x < x_offset || x >= x_offset + w) std::fill_n(part.pixel(x, y), 3, 0);
          }
        }
      }
      size_t count = 0;
      const auto found = testing::find_colour(part, markers()[i].rgb, 60, &count);
      EXPECT_TRUE(found.has_value()) << what << ": marker " << i << " not found near " << p->transpose();
      if (!found) continue;
      EXPECT_LT((*found - *p).norm(), tolerance_px)
          << what << ": marker " << i << " at " << found->transpose() << ", predicted " << p->transpose();
      ++checked;
    }
    return checked;
  }

  RendererOptions options_;
  GlContext* context_ = nullptr;
  std::unique_ptr<Renderer> renderer_;
};

struct EyeCase {
  Side side;
  Vec3 eye;
  const char* name;
};
const EyeCase kEyeCases[] = {
    {Side::kFront, {0, 0, 2}, "front centred"},
    {Side::kFront, {0.9, 0.4, 1.1}, "front off-centre"},
    {Side::kFront, {-1.3, -0.3, 1.6}, "front outside the film rectangle"},
    {Side::kFront, {0.1, -0.05, 0.12}, "front close to the film"},
    {Side::kBack, {0, 0, -2}, "back centred"},
    {Side::kBack, {-0.7, 0.3, -1.3}, "back off-centre"},
    {Side::kBack, {0.2, 0.1, -0.15}, "back close to the film"},
};

TEST_F(RenderTest, MarkersLandOnPredictedPixelsInBothViews) {
  use_markers(3);
  for (const auto& c : kEyeCases) {
    auto v = renderer_->render_view(view(c.side, c.eye));
    ASSERT_TRUE(v.ok()) << v.error().message;
    auto image = renderer_->read_view(*v);
    ASSERT_TRUE(image.ok());
    const auto f = renderer_->frustum(*v);
    ASSERT_TRUE(f);
    const int checked = check_markers(*image, *f, kW, kH, 0, nullptr, 0.75, c.name);
    EXPECT_GE(checked, 3) << c.name;
  }
}

TEST_F(RenderTest, MarkersLandOnPredictedPixelsInMirroredAndWarpedOutputs) {
  use_markers(5);
  scenes::OutputConfig mirrored;
  mirrored.name = "mirrored";
  mirrored.size_px = {kW, kH};
  mirrored.mirror_x = true;
  scenes::OutputConfig warped = mirrored;
  warped.name = "warped";
  warped.warp_corners_px = std::array<std::array<double, 2>, 4>{{{20, 12}, {300, 0}, {318, 236}, {6, 220}}};
  scenes::OutputConfig warped_only = warped;
  warped_only.mirror_x = false;
  for (const auto& c : {kEyeCases[1], kEyeCases[5]}) {
    for (const auto* out : {&mirrored, &warped, &warped_only}) {
      scenes::OutputConfig o = *out;
      o.view = c.side;
      auto v = renderer_->render_view(view(c.side, c.eye));
      ASSERT_TRUE(v.ok());
      auto image = renderer_->render_output_image(*v, o);
      ASSERT_TRUE(image.ok()) << image.error().message;
      const OutputMapping mapping(kW, kH, o.mirror_x, o.warp_corners_px);
      const int checked =
          check_markers(*image, *renderer_->frustum(*v), kW, kH, 0, &mapping, 1.0, std::string(c.name) + " " + o.name);
      EXPECT_GE(checked, 3);
    }
  }
}

TEST_F(RenderTest, TwoViewersOnePerSideEachSideIsRenderedForItsOwnViewer) {
  // Two tracked eyes, one on each side: the plan gives each side its own viewer, and in each view
  // and each mirrored output the markers land where that viewer's own projection puts them (the
  // other viewer's projection would put them elsewhere).
  use_markers(5);
  scenes::Installation inst;
  inst.screen_width_m = kScreenW;
  inst.screen_height_m = kScreenH;
  inst.viewer.near_m = 0.02;
  ViewPlannerOptions planner;
  planner.viewer = inst.viewer;
  const std::vector<Vec3> eyes{{0.9, 0.4, 1.1}, {-0.7, 0.3, -1.3}};  // viewer 0 in front, 1 behind
  const ViewPlan plan = ViewPlanner::plan_static(planner, eyes);
  for (Side side : {Side::kFront, Side::kBack}) {
    const int id = side == Side::kFront ? 0 : 1;
    const Vec3& eye = eyes[size_t(id)];
    const PlannedView& planned = plan.view(side);
    EXPECT_EQ(planned.owner, id);
    EXPECT_EQ(planned.source, EyeSource::kTracked);
    scenes::OutputConfig output;
    output.name = std::string(to_string(side)) + " projector";
    output.view = side;
    output.size_px = {kW, kH};
    output.mirror_x = true;
    const ViewSpec spec = make_view_spec(inst, output, planned);
    // The prediction comes from the viewer's eye and the side's corners, not from the renderer.
    const Frustum own = off_axis_frustum(view_corners(side, kScreenW, kScreenH), eye, spec.near_m, spec.far_m);
    const Vec3& other_eye = eyes[size_t(1 - id)];
    const Vec3 other_on_this_side(other_eye.x(), other_eye.y(), -other_eye.z());
    const Frustum wrong =
        off_axis_frustum(view_corners(side, kScreenW, kScreenH), other_on_this_side, spec.near_m, spec.far_m);
    auto v = renderer_->render_view(spec);
    ASSERT_TRUE(v.ok()) << v.error().message;
    auto view_image = renderer_->read_view(*v);
    ASSERT_TRUE(view_image.ok());
    EXPECT_GE(check_markers(*view_image, own, kW, kH, 0, nullptr, 0.75, output.name + " view"), 3);
    auto out_image = renderer_->render_output_image(*v, output);
    ASSERT_TRUE(out_image.ok()) << out_image.error().message;
    const OutputMapping mapping(kW, kH, true, std::nullopt);
    EXPECT_GE(check_markers(*out_image, own, kW, kH, 0, &mapping, 1.0, output.name + " mirrored output"), 3);
    // The other viewer's projection (mirrored onto this side) predicts pixels far from these.
    double apart_px = 0;
    for (const auto& m : markers()) {
      const auto a = project_to_pixel(own, m.position_m, kW, kH), b = project_to_pixel(wrong, m.position_m, kW, kH);
      if (a && b) apart_px = std::max(apart_px, (*a - *b).norm());
    }
    EXPECT_GT(apart_px, 20.0) << "the two viewers' views must differ for this test to tell them apart";
  }
}

TEST_F(RenderTest, SideBySideStereoUsesParallelAsymmetricFrusta) {
  use_markers(3);
  auto spec = view(Side::kFront, {0.3, 0.1, 1.4});
  spec.stereo = scenes::StereoMode::kSideBySide;
  spec.ipd_m = 0.2;
  auto v = renderer_->render_view(spec);
  ASSERT_TRUE(v.ok());
  auto image = renderer_->read_view(*v);
  ASSERT_TRUE(image.ok());
  const auto left = renderer_->frustum(*v, 0), right = renderer_->frustum(*v, 1);
  ASSERT_TRUE(left && right);
  EXPECT_NEAR(left->eye_m.x(), 0.2, 1e-12);
  EXPECT_NEAR(right->eye_m.x(), 0.4, 1e-12);
  EXPECT_GE(check_markers(*image, *left, kW / 2, kH, 0, nullptr, 0.75, "left eye"), 3);
  EXPECT_GE(check_markers(*image, *right, kW / 2, kH, kW / 2, nullptr, 0.75, "right eye"), 3);
}

TEST(SceneContentTest, EntryScaleIsAppliedOnce) {
  // A scene entry's position, rotation and scale make its model -> screen transform (scale once:
  // an earlier version multiplied it in twice, which only scale 1 hid).
  auto scene = scenes::parse_scene(
      R"({"version": 1, "models": [{"path": "m.ply", "position_m": [0.5, 0, 0], "rotation_deg": [-90, 0, 0],
          "scale": 0.08}]})",
      "scene.json");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  auto content = load_scene_content(*scene, [](const scenes::ModelEntry&) -> Result<scenes::Model> {
    return testing::marker_cloud({{{0.0, 0.0, 0.0}, {255, 255, 255}}});
  });
  ASSERT_TRUE(content.ok()) << content.error().message;
  const Eigen::Affine3d t = content->models.at(0).model_to_screen;
  // World up (z) -> S up (y), world y -> S -z, 10 m -> 0.8 m.
  EXPECT_TRUE((t * Eigen::Vector3d(0, 0, 10)).isApprox(Eigen::Vector3d(0.5, 0.8, 0), 1e-9));
  EXPECT_TRUE((t * Eigen::Vector3d(0, 10, 0)).isApprox(Eigen::Vector3d(0.5, 0, -0.8), 1e-9));
}

TEST_F(RenderTest, AnaglyphPutsLeftEyeInRedAndRightEyeInCyan) {
  SceneContent content;
  content.models.push_back(testing::place(testing::marker_cloud({{{0.0, 0.0, -3.0}, {255, 255, 255}}}), 3));
  ASSERT_TRUE(renderer_->set_scene(content).ok());
  auto spec = view(Side::kFront, {0, 0, 1});
  spec.stereo = scenes::StereoMode::kAnaglyph;
  spec.ipd_m = 0.2;
  auto v = renderer_->render_view(spec);
  ASSERT_TRUE(v.ok());
  auto image = renderer_->read_view(*v);
  const auto red = testing::find_colour(*image, {255, 0, 0}, 30),
             cyan = testing::find_colour(*image, {0, 255, 255}, 30);
  ASSERT_TRUE(red && cyan);
  const auto pl = project_to_pixel(*renderer_->frustum(*v, 0), Vec3(0, 0, -3), kW, kH);
  const auto pr = project_to_pixel(*renderer_->frustum(*v, 1), Vec3(0, 0, -3), kW, kH);
  EXPECT_LT((*red - *pl).norm(), 0.75);
  EXPECT_LT((*cyan - *pr).norm(), 0.75);
  EXPECT_LT(red->x(), cyan->x());  // uncrossed parallax for a point behind the film
}

TEST_F(RenderTest, OffViewIsBlackAndIntensityDims) {
  use_markers(3);
  auto spec = view(Side::kBack, {0, 0, -2});
  spec.intensity = 0;
  auto image = renderer_->read_view(*renderer_->render_view(spec));
  for (size_t i = 0; i < image->rgba.size(); i += 4)
    ASSERT_EQ(image->rgba[i] + image->rgba[i + 1] + image->rgba[i + 2], 0);
  spec.intensity = 0.5;
  image = renderer_->read_view(*renderer_->render_view(spec));
  size_t n = 0;
  EXPECT_TRUE(testing::find_colour(*image, {128, 128, 128}, 3, &n).has_value());  // the white marker at half
}

TEST_F(RenderTest, TexturesAreUprightAndMeshesLit) {
  SceneContent content;
  content.models.push_back(testing::place(testing::textured_quad({0, 0, -0.5}, 1.0, 4)));
  content.models.push_back(testing::place(testing::lit_box({0.8, -0.5, -0.6}, {0.3, 0.3, 0.3})));
  ASSERT_TRUE(renderer_->set_scene(content).ok());
  auto v = renderer_->render_view(view(Side::kFront, {0, 0, 2}));
  auto image = renderer_->read_view(*v);
  const auto f = *renderer_->frustum(*v);
  // Just inside the quad's top edge the texture's (yellow-tinted) top row shows.
  const auto top = *project_to_pixel(f, Vec3(-0.45, 0.49, -0.5), kW, kH);
  const uint8_t* p = image->pixel(int(top.x()), int(top.y()) + 1);
  EXPECT_LT(p[2], 20);
  EXPECT_GT(p[0] + p[1], 40);
  const auto bottom = *project_to_pixel(f, Vec3(-0.45, -0.45, -0.5), kW, kH);
  p = image->pixel(int(bottom.x()), int(bottom.y()));
  EXPECT_EQ(p[0], p[2]);  // untinted grey
  // The box's faces towards the viewer get different shades from the light.
  const auto box_front = *project_to_pixel(f, Vec3(0.8, -0.5, -0.45), kW, kH);
  p = image->pixel(int(box_front.x()), int(box_front.y()));
  EXPECT_GT(p[0], 60);
  EXPECT_EQ(p[0], p[1]);
}

// ---------------------------------------------------------------------------------------------
// Golden images

SceneContent golden_scene() {
  SceneContent content;
  content.background = {0.05, 0.05, 0.1};
  content.models.push_back(
      testing::place(testing::cube_cloud({-0.35, 0.1, -0.4}, 0.6, 24), 3, scenes::PointStyle::kRound));
  content.models.push_back(testing::place(testing::lit_box({0.5, -0.3, 0.1}, {0.3, 0.5, 0.3})));
  content.models.push_back(testing::place(testing::textured_quad({0.45, 0.4, -0.9}, 0.6, 4)));
  content.models.push_back(
      testing::place(testing::coloured_triangle({-0.9, -0.7, -0.2}, {-0.2, -0.7, -0.2}, {-0.55, -0.2, -0.2})));
  content.models.push_back(
      testing::place(testing::cube_cloud({0.0, 0.0, -3.2}, 1.0, 16), 2, scenes::PointStyle::kAttenuated));
  return content;
}

fs::path golden_dir() { return FOG_GOLDEN_DIR; }

void expect_golden(const Image& actual, const std::string& name) {
  constexpr int kChannelTolerance = 24;
  constexpr double kMaxFailingFraction = 0.01;
  const fs::path golden = golden_dir() / (name + ".png");
  if (std::getenv("FOG_ACCEPT_GOLDENS")) {
    ASSERT_TRUE(write_png(golden, actual).ok());
    log().info("accepted golden {}", golden.string());
    return;
  }
  const fs::path out_dir = test::binary_dir() / "test-output" / "viewer";
  fs::create_directories(out_dir);
  auto expected = read_png(golden);
  if (!expected) {
    (void)write_png(out_dir / (name + ".actual.png"), actual);
    FAIL() << "no golden " << golden << " (" << expected.error().message << "); after checking "
           << (out_dir / (name + ".actual.png")) << " run scripts/accept-goldens.sh";
  }
  const auto diff = compare_images(*expected, actual, kChannelTolerance);
  if (!diff.same_size || diff.failing_fraction > kMaxFailingFraction) {
    (void)write_png(out_dir / (name + ".actual.png"), actual);
    if (diff.same_size) (void)write_png(out_dir / (name + ".diff.png"), diff.diff);
    FAIL() << name << ": " << diff.failing_pixels << " pixels (" << diff.failing_fraction * 100
           << "%) differ by more than " << kChannelTolerance << " (max delta " << diff.max_delta << "); see "
           << (out_dir / (name + ".diff.png")) << " and .actual.png; accept deliberate changes with "
           << "scripts/accept-goldens.sh";
  }
}

TEST_F(RenderTest, GoldenImages) {
  ASSERT_TRUE(renderer_->set_scene(golden_scene()).ok());
  scenes::OutputConfig projector;
  projector.name = "projector";
  projector.size_px = {kW, kH};
  projector.mirror_x = true;
  projector.warp_corners_px = std::array<std::array<double, 2>, 4>{{{16, 10}, {310, 4}, {300, 232}, {4, 226}}};

  auto front = renderer_->render_view(view(Side::kFront, {0.5, 0.25, 1.6}));
  ASSERT_TRUE(front.ok());
  expect_golden(*renderer_->read_view(*front), "front_view");
  projector.view = Side::kFront;
  expect_golden(*renderer_->render_output_image(*front, projector), "front_projector_mirrored_warped");

  auto back = renderer_->render_view(view(Side::kBack, {-0.4, 0.1, -1.5}));
  ASSERT_TRUE(back.ok());
  expect_golden(*renderer_->read_view(*back), "back_view");

  auto sbs_spec = view(Side::kFront, {0.0, 0.0, 1.2});
  sbs_spec.stereo = scenes::StereoMode::kSideBySide;
  auto sbs = renderer_->render_view(sbs_spec);
  ASSERT_TRUE(sbs.ok());
  expect_golden(*renderer_->read_view(*sbs), "front_side_by_side");
}

TEST_F(RenderTest, SameInputsGiveSameBytes) {
  ASSERT_TRUE(renderer_->set_scene(golden_scene()).ok());
  const auto spec = view(Side::kFront, {0.3, 0.2, 1.5});
  const auto a = *renderer_->read_view(*renderer_->render_view(spec));
  (void)renderer_->render_view(view(Side::kBack, {0, 0, -2}));
  const auto b = *renderer_->read_view(*renderer_->render_view(spec));
  EXPECT_EQ(a.rgba, b.rgba);
  auto other = Renderer::create(*context_);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE((*other)->set_scene(golden_scene()).ok());
  const auto c = *(*other)->read_view(*(*other)->render_view(spec));
  EXPECT_EQ(a.rgba, c.rgba);
}

TEST_F(RenderTest, LodKeepsEachViewWithinThePointBudget) {
  RendererOptions o;
  o.lod_min_points = 100'000;
  o.point_budget_per_view = 50'000;
  o.lod.points_per_node = 2048;
  auto r = Renderer::create(*context_, o);
  ASSERT_TRUE(r.ok());
  SceneContent content;
  content.models.push_back(testing::place(testing::cube_cloud({0, 0, -1}, 1.0, 100), 1));  // 60 000 points: no LOD
  content.models.push_back(testing::place(testing::cube_cloud({0, 0, -3}, 2.0, 160), 1));  // 153 600 points: LOD
  double last_progress = 0;
  ASSERT_TRUE((*r)->set_scene(content, [&](double f) { last_progress = f; }).ok());
  EXPECT_EQ(last_progress, 1.0);
  (*r)->reset_stats();
  ASSERT_TRUE((*r)->render_view(view(Side::kFront, {0, 0, 2})).ok());
  const auto& s = (*r)->stats();
  EXPECT_GT(s.lod_nodes_drawn, 0u);
  EXPECT_LE(s.points_drawn, 60'000u + 50'000u);
  EXPECT_GT(s.points_drawn, 60'000u + 25'000u);
}

TEST_F(RenderTest, BadModelsAndOutputsAreReportedByName) {
  SceneContent content;
  scenes::Model broken = testing::marker_cloud(markers());
  broken.colors.pop_back();
  content.models.push_back(testing::place(broken));
  content.models.back().name = "broken-colours";
  auto s = renderer_->set_scene(content);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("broken-colours"), std::string::npos);

  scenes::Model bad_index = testing::coloured_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  bad_index.indices[2] = 99;
  content.models = {testing::place(bad_index)};
  content.models.back().name = "bad-index";
  s = renderer_->set_scene(content);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("index 99"), std::string::npos);

  use_markers(3);
  auto v = renderer_->render_view(view(Side::kFront, {0, 0, 2}));
  scenes::OutputConfig folded;
  folded.name = "folded-projector";
  folded.size_px = {kW, kH};
  folded.warp_corners_px = std::array<std::array<double, 2>, 4>{{{0, 0}, {0, 240}, {320, 240}, {320, 0}}};
  auto img = renderer_->render_output_image(*v, folded);
  ASSERT_FALSE(img.ok());
  EXPECT_NE(img.error().message.find("folded-projector"), std::string::npos);
  scenes::OutputConfig other_size;
  other_size.name = "big";
  other_size.size_px = {640, 480};
  EXPECT_FALSE(renderer_->render_output_image(*v, other_size).ok());
  EXPECT_FALSE(renderer_->compose_output(*v, other_size, {0, 0, 10, 10}).ok());  // no window
}

}  // namespace
}  // namespace fog::viewer
