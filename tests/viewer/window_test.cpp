// A GLFW window context drives the same renderer: the composed window framebuffer matches the
// off-screen output image. Skips without a display (ctest runs it again under xvfb-run).
#include <gtest/gtest.h>

#include <cstdlib>

#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/renderer.hpp"
#include "render_fixtures.hpp"

namespace fog::viewer {
namespace {

TEST(Window, ComposedOutputMatchesTheOffscreenImage) {
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) GTEST_SKIP() << "no display (DISPLAY unset)";
  constexpr int kW = 200, kH = 150;
  WindowOptions wo;
  wo.size_px = {kW, kH};
  wo.visible = false;
  wo.vsync = false;
  auto window = create_window(wo);
  if (!window) GTEST_SKIP() << "cannot open a window here: " << window.error().message;
  EXPECT_NE((*window)->description().find("GLFW"), std::string::npos);

  SceneContent content;
  content.background = {0.1, 0.1, 0.2};
  content.models.push_back(testing::place(testing::cube_cloud({0, 0, -0.5}, 0.8, 20), 3));
  content.models.push_back(testing::place(testing::lit_box({0.5, -0.3, 0.1}, {0.3, 0.3, 0.3})));
  scenes::OutputConfig out;
  out.name = "window";
  out.size_px = {kW, kH};
  out.mirror_x = true;
  ViewSpec spec;
  spec.eye_m = {0.3, 0.1, 1.5};
  spec.size_px = {kW, kH};

  ASSERT_TRUE((*window)->make_current().ok());
  auto r = Renderer::create(**window);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_TRUE((*r)->set_scene(content).ok());
  auto v = (*r)->render_view(spec);
  ASSERT_TRUE(v.ok());
  const auto fb = (*window)->framebuffer_size_px();
  ASSERT_GE(fb[0], kW);
  ASSERT_GE(fb[1], kH);
  ASSERT_TRUE((*r)->compose_output(*v, out, {0, 0, kW, kH}).ok());
  auto shown = (*r)->read_default_framebuffer({0, 0, kW, kH});
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  (*window)->swap_buffers();
  poll_window_events();
  r->reset();

  std::string why;
  GlContext* off = testing::offscreen(&why);
  if (!off) GTEST_SKIP() << why;
  auto ro = Renderer::create(*off);
  ASSERT_TRUE(ro.ok());
  ASSERT_TRUE((*ro)->set_scene(content).ok());
  auto image = (*ro)->render_output_image(*(*ro)->render_view(spec), out);
  ASSERT_TRUE(image.ok());
  const auto diff = compare_images(*image, *shown, 8);
  EXPECT_LT(diff.failing_fraction, 0.01) << "max delta " << diff.max_delta;
}

}  // namespace
}  // namespace fog::viewer
