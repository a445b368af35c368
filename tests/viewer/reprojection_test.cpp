// Late re-projection (Renderer::reproject_view) against full renders: a marker scene rendered at
// P0 and re-projected to P1 puts every marker within 1 px (per axis: one step of the pixel grid)
// of where a full render at P1 puts it,
// for eye moves of a few centimetres on both sides; disocclusions are filled; stereo views are
// left alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "fog/viewer/projection.hpp"
#include "fog/viewer/renderer.hpp"
#include "render_fixtures.hpp"

namespace fog::viewer {
namespace {

using testing::Marker;

constexpr int kW = 640, kH = 400;

// Markers at depths from in front of the film to behind it, spread over the image.
const std::vector<Marker>& markers() {
  static const std::vector<Marker> m{
      {{-0.6, 0.4, 0.3}, {255, 0, 0}},       {{0.5, -0.3, 0.2}, {0, 255, 0}},     {{0.0, 0.0, 0.0}, {0, 0, 255}},
      {{0.7, 0.45, -0.6}, {255, 255, 0}},    {{-0.4, -0.5, -1.2}, {255, 0, 255}}, {{0.2, 0.3, -2.5}, {0, 255, 255}},
      {{-0.8, -0.1, -0.3}, {255, 255, 255}},
  };
  return m;
}

// The marker's position as the per-axis median of its pixels (pixel centres): the hole fill may
// add a pixel at a marker's edge where a neighbour was farther away, which moves a centroid by
// a tenth of a pixel but not the median.
std::optional<Vec2> marker_median(const Image& image, std::array<uint8_t, 3> rgb) {
  std::vector<double> xs, ys;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(p[c]) - int(rgb[c])));
      if (d > 60) continue;
      xs.push_back(x + 0.5);
      ys.push_back(y + 0.5);
    }
  }
  if (xs.empty()) return std::nullopt;
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  const size_t n = xs.size();
  auto median = [n](const std::vector<double>& v) { return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]); };
  return Vec2(median(xs), median(ys));
}

// Parameter: the compute-shader path (OpenGL 4.3, llvmpipe has it) or the OpenGL 3.3 point pass.
class ReprojectionTest : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    std::string why;
    context_ = testing::offscreen(&why);
    if (!context_) GTEST_SKIP() << "no OSMesa context: " << why;
    RendererOptions options;
    options.compute_reprojection = GetParam();
    auto r = Renderer::create(*context_, options);
    ASSERT_TRUE(r.ok()) << r.error().message;
    renderer_ = std::move(*r);
    if (!GetParam()) {
      EXPECT_FALSE(renderer_->reprojects_with_compute());
    }
    if (GetParam() && !renderer_->reprojects_with_compute()) GTEST_SKIP() << "the context has no compute shaders";
  }
  ViewSpec view(Side side, const Vec3& eye) const {
    ViewSpec v;
    v.side = side;
    v.eye_m = eye;
    v.size_px = {kW, kH};
    v.near_m = 0.02;
    return v;
  }
  GlContext* context_ = nullptr;
  std::unique_ptr<Renderer> renderer_;
};

struct Move {
  Side side;
  Vec3 p0, delta;
  const char* name;
};
const Move kMoves[] = {
    {Side::kFront, {0.0, 0.0, 2.0}, {0.03, 0.0, 0.0}, "front, 3 cm right"},
    {Side::kFront, {0.4, 0.1, 1.5}, {-0.02, 0.03, 0.0}, "front off-centre, 2 cm left 3 cm up"},
    {Side::kFront, {0.0, 0.0, 1.2}, {0.0, 0.0, -0.05}, "front, 5 cm closer"},
    {Side::kFront, {-0.3, 0.0, 1.8}, {0.04, -0.02, 0.03}, "front, diagonal 5 cm"},
    {Side::kBack, {0.0, 0.0, -2.0}, {0.03, 0.0, 0.0}, "back, 3 cm along +x"},
    {Side::kBack, {-0.5, 0.2, -1.4}, {0.0, -0.03, 0.02}, "back off-centre, 3 cm down 2 cm closer"},
    {Side::kBack, {0.2, 0.0, -1.6}, {-0.04, 0.02, -0.03}, "back, diagonal 5 cm"},
};

TEST_P(ReprojectionTest, MarkersLandWithinOnePixelOfAFullRenderAtTheNewEye) {
  SceneContent content;
  // 3 px fixed-size splats: a splat keeps its pixel size in a full render at any distance, while
  // the re-projection moves each of its pixels like a patch of surface (5 cm closer grows it by
  // ~4 %), so small markers keep the comparison about position.
  content.models.push_back(testing::place(testing::marker_cloud(markers()), 3));
  ASSERT_TRUE(renderer_->set_scene(content).ok());
  double sum_px = 0;
  int total = 0;
  for (const auto& m : kMoves) {
    const Vec3 p1 = m.p0 + m.delta;
    auto full = renderer_->render_view(view(m.side, p1), 1);
    ASSERT_TRUE(full.ok()) << full.error().message;
    auto full_image = renderer_->read_view(*full);
    ASSERT_TRUE(full_image.ok());
    const auto f1 = renderer_->frustum(*full);
    ASSERT_TRUE(f1);

    auto late = renderer_->render_view(view(m.side, m.p0), 0);
    ASSERT_TRUE(late.ok()) << late.error().message;
    auto done = renderer_->reproject_view(*late, p1);
    ASSERT_TRUE(done.ok()) << done.error().message;
    EXPECT_TRUE(*done) << m.name;
    auto late_image = renderer_->read_view(*late);
    ASSERT_TRUE(late_image.ok());
    const auto late_frustum = renderer_->frustum(*late);
    ASSERT_TRUE(late_frustum);
    EXPECT_LT((late_frustum->eye_m - p1).norm(), 1e-9) << m.name << ": the slot's frustum is P1's";

    int checked = 0;
    for (const auto& marker : markers()) {
      const auto p = project_to_pixel(*f1, marker.position_m, kW, kH);
      if (!p || p->x() < 6 || p->y() < 6 || p->x() > kW - 6 || p->y() > kH - 6) continue;
      bool crowded = false;  // another marker overlapping it would move its centroid
      for (const auto& other : markers()) {
        const auto q = project_to_pixel(*f1, other.position_m, kW, kH);
        if (&other != &marker && q && (*q - *p).norm() < 10) crowded = true;
      }
      if (crowded) continue;
      const auto a = marker_median(*full_image, marker.rgb);
      const auto b = marker_median(*late_image, marker.rgb);
      ASSERT_TRUE(a) << m.name << ": marker not in the full render near " << p->transpose();
      ASSERT_TRUE(b) << m.name << ": marker lost by the re-projection near " << p->transpose();
      // Both images put the marker on the pixel grid: the full render rounds P1's projection
      // once, the re-projection rounds P0's and then the moved pixel centres, so the two may
      // differ by one pixel step per axis, never more.
      const Vec2 d = (*a - *b).cwiseAbs();
      EXPECT_LE(d.maxCoeff(), 1.0 + 1e-9)
          << m.name << ": re-projected at " << b->transpose() << ", full render at " << a->transpose();
      sum_px += d.norm();
      ++checked;
      ++total;
    }
    EXPECT_GE(checked, 3) << m.name;
  }
  const double mean_px = sum_px / std::max(1, total);
  EXPECT_LT(mean_px, 0.6) << "mean distance over " << total << " markers";
  std::printf("re-projection vs full render: mean %.2f px over %d markers\n", mean_px, total);
}

TEST_P(ReprojectionTest, DisocclusionsAreFilledFromBehind) {
  // A lit box in front of a textured wall: moving the eye uncovers wall the first render did not
  // see. Filled from the farthest neighbours, the re-projected image differs from a full render
  // at P1 in few pixels, and none is left at the hole colour.
  SceneContent content;
  content.background = {1.0, 0.0, 1.0};  // magenta: an unfilled hole or border would show
  content.models.push_back(testing::place(testing::textured_quad({0, 0, -0.5}, 3.0, 12)));
  content.models.push_back(testing::place(testing::lit_box({0.1, 0.0, 0.4}, {0.4, 0.4, 0.4})));
  ASSERT_TRUE(renderer_->set_scene(content).ok());
  for (Side side : {Side::kFront, Side::kBack}) {
    const double s = side == Side::kFront ? 1.0 : -1.0;
    const Vec3 p0(0.0, 0.0, 2.0 * s), p1 = p0 + Vec3(0.04, 0.02, 0.0);
    auto full = renderer_->render_view(view(side, p1), 1);
    ASSERT_TRUE(full.ok());
    auto a = renderer_->read_view(*full);
    auto late = renderer_->render_view(view(side, p0), 0);
    ASSERT_TRUE(late.ok());
    ASSERT_TRUE(renderer_->reproject_view(*late, p1).ok());
    auto b = renderer_->read_view(*late);
    ASSERT_TRUE(a.ok() && b.ok());
    size_t differ = 0, magenta = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const uint8_t* pa = a->pixel(x, y);
        const uint8_t* pb = b->pixel(x, y);
        int dmax = 0;
        for (int c = 0; c < 3; ++c) dmax = std::max(dmax, std::abs(int(pa[c]) - int(pb[c])));
        if (dmax > 48) ++differ;
        if (pb[0] > 200 && pb[1] < 50 && pb[2] > 200) ++magenta;
      }
    }
    const double fraction = double(differ) / (kW * kH);
    EXPECT_LT(fraction, 0.03) << to_string(side) << ": " << differ << " pixels differ from the full render";
    EXPECT_EQ(magenta, 0u) << to_string(side) << ": holes left unfilled";
  }
}

TEST_P(ReprojectionTest, StereoViewsAreLeftAsRendered) {
  SceneContent content;
  content.models.push_back(testing::place(testing::marker_cloud(markers()), 5));
  ASSERT_TRUE(renderer_->set_scene(content).ok());
  ViewSpec v = view(Side::kFront, {0, 0, 2});
  v.stereo = scenes::StereoMode::kSideBySide;
  auto h = renderer_->render_view(v, 0);
  ASSERT_TRUE(h.ok());
  auto before = renderer_->read_view(*h);
  auto done = renderer_->reproject_view(*h, {0.03, 0, 2});
  ASSERT_TRUE(done.ok());
  EXPECT_FALSE(*done);
  auto after = renderer_->read_view(*h);
  ASSERT_TRUE(before.ok() && after.ok());
  EXPECT_EQ(before->rgba, after->rgba);
  EXPECT_FALSE(renderer_->reproject_view(ViewHandle{7}, {0, 0, 2}).ok()) << "an empty slot is an error";
}

INSTANTIATE_TEST_SUITE_P(Paths, ReprojectionTest, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "ComputeSplat" : "PointPass";
                         });

}  // namespace
}  // namespace fog::viewer
