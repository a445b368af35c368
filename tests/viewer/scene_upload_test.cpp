// Renderer::set_scene keeps what the scene before already showed: a model whose data is shared
// with the previous scene (an exhibit's model added to every scene), or taken out and added back
// before the next render, keeps its buffers and LOD tree, takes its new placement, and draws
// exactly as if it had been uploaded again.
#include <gtest/gtest.h>

#include <random>

#include "fog/viewer/renderer.hpp"
#include "render_fixtures.hpp"

namespace fog::viewer {
namespace {

std::shared_ptr<const scenes::Model> cloud(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-0.8f, 0.8f), y(-0.6f, 0.6f), z(-0.5f, 0.3f);
  auto m = std::make_shared<scenes::Model>();
  for (size_t i = 0; i < n; ++i) {
    m->positions.insert(m->positions.end(), {x(rng), y(rng), z(rng)});
    m->colors.insert(m->colors.end(), {uint8_t(40 + i % 200), uint8_t(255 - i % 200), 128, 255});
  }
  return m;
}

SceneModel entry(std::shared_ptr<const scenes::Model> model, const std::string& name, double shift_x) {
  SceneModel e;
  e.name = name;
  e.model = std::move(model);
  e.point_size_px = 2;
  e.point_style = scenes::PointStyle::kFixed;
  e.model_to_screen = Eigen::Translation3d(shift_x, 0, 0) * Eigen::Affine3d::Identity();
  return e;
}

TEST(SceneUpload, ASharedModelKeepsItsBuffersAndDrawsAsIfUploadedAgain) {
  std::string why;
  GlContext* context = testing::offscreen(&why);
  if (!context) GTEST_SKIP() << "no OSMesa context: " << why;
  RendererOptions options;
  options.lod_min_points = 1000;  // the shared cloud gets an LOD tree
  options.lod_cache = false;
  auto kept = Renderer::create(*context, options);
  auto fresh = Renderer::create(*context, options);
  ASSERT_TRUE(kept.ok() && fresh.ok());
  const auto shared = cloud(20'000, 1), first = cloud(500, 2), second = cloud(800, 3);

  SceneContent a;
  a.models = {entry(first, "first", 0.0), entry(shared, "shared", 0.0)};
  ASSERT_TRUE((*kept)->set_scene(a).ok());
  EXPECT_EQ((*kept)->stats().models_uploaded, 2u);
  (*kept)->reset_stats();

  // The next scene: another model, and the shared one moved and listed first.
  SceneContent b;
  b.models = {entry(shared, "shared here", 0.2), entry(second, "second", 0.0)};
  ASSERT_TRUE((*kept)->set_scene(b).ok());
  EXPECT_EQ((*kept)->stats().models_kept, 1u);
  EXPECT_EQ((*kept)->stats().models_uploaded, 1u);
  ASSERT_TRUE((*fresh)->set_scene(b).ok());
  EXPECT_EQ((*fresh)->stats().models_kept, 0u);

  ViewSpec v;
  v.side = Side::kFront;
  v.eye_m = {0.1, 0.05, 2.0};
  v.size_px = {320, 200};
  auto hk = (*kept)->render_view(v, 0);
  auto hf = (*fresh)->render_view(v, 0);
  ASSERT_TRUE(hk.ok() && hf.ok());
  auto ik = (*kept)->read_view(*hk);
  auto iff = (*fresh)->read_view(*hf);
  ASSERT_TRUE(ik.ok() && iff.ok());
  EXPECT_EQ(ik->rgba, iff->rgba) << "the kept model draws differently from a fresh upload";

  // Taken out and added back before anything is drawn (the runtime's scene switch: the new scene,
  // then an exhibit adds its model again): kept.
  SceneContent c;
  c.models = {entry(second, "second", 0.0)};
  ASSERT_TRUE((*kept)->set_scene(c).ok());
  (*kept)->reset_stats();
  ASSERT_TRUE((*kept)->set_scene(b).ok());
  EXPECT_EQ((*kept)->stats().models_kept, 2u);
  EXPECT_EQ((*kept)->stats().models_uploaded, 0u);
  auto again = (*kept)->render_view(v, 0);
  ASSERT_TRUE(again.ok()) << again.error().message;
  auto ia = (*kept)->read_view(*again);
  ASSERT_TRUE(ia.ok());
  EXPECT_EQ(ia->rgba, iff->rgba);

  // Taken out and a frame drawn without it: freed, so the same data shown again is uploaded again.
  ASSERT_TRUE((*kept)->set_scene(c).ok());
  ASSERT_TRUE((*kept)->render_view(v, 0).ok());
  (*kept)->reset_stats();
  ASSERT_TRUE((*kept)->set_scene(b).ok());
  EXPECT_EQ((*kept)->stats().models_kept, 1u);  // "second"
  EXPECT_EQ((*kept)->stats().models_uploaded, 1u);
}

}  // namespace
}  // namespace fog::viewer
