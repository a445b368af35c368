// A texture the GL refuses (issue #20) fails only that texture: the model is drawn in its base
// colour with a warning, and the rest of the frame renders (it used to fail the whole render with
// GL error 0x0501).
#include <gtest/gtest.h>

#include "fog/viewer/renderer.hpp"
#include "render_fixtures.hpp"

namespace fog::viewer {
namespace {

TEST(HostileRender, ATextureOverTheGlLimitFallsBackToTheBaseColour) {
  std::string why;
  GlContext* context = testing::offscreen(&why);
  if (!context) GTEST_SKIP() << "no OSMesa context: " << why;
  auto renderer = Renderer::create(*context, {});
  ASSERT_TRUE(renderer.ok()) << renderer.error().message;
  // A quad whose texture is one pixel wider than any GL this runs on allows (llvmpipe: 16384).
  scenes::Model quad = testing::textured_quad({0, 0, -1}, 1.0, 2);
  scenes::Texture& t = quad.textures[0];
  t.width = 65537;
  t.height = 1;
  t.rgba.assign(size_t(t.width) * 4, 255);
  t.source = "too-wide";
  quad.submeshes[0].base_color = {1, 0, 0, 1};
  SceneContent content;
  content.models.push_back(testing::place(std::move(quad)));
  content.models.push_back(testing::place(testing::marker_cloud({{{0.5, 0.4, -1.0}, {0, 255, 0}}}), 6));
  ASSERT_TRUE((*renderer)->set_scene(content).ok());
  ViewSpec v;
  v.side = Side::kFront;
  v.eye_m = {0, 0, 2};
  v.size_px = {160, 120};
  v.screen_width_m = 2.0;
  v.screen_height_m = 1.5;
  auto frame = (*renderer)->render_view(v);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  auto image = (*renderer)->read_view(*frame);
  ASSERT_TRUE(image.ok()) << image.error().message;
  size_t reddish = 0;
  for (int y = 0; y < image->height; ++y) {
    for (int x = 0; x < image->width; ++x) {
      const uint8_t* p = image->pixel(x, y);
      if (p[0] > 40 && p[1] < 20 && p[2] < 20) ++reddish;
    }
  }
  EXPECT_GT(reddish, 100u);                                            // the quad, in its (lit) base colour
  EXPECT_TRUE(testing::find_colour(*image, {0, 255, 0}).has_value());  // the rest of the scene
}

}  // namespace
}  // namespace fog::viewer
