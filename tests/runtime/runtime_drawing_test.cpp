// The runtime's drawing through the off-screen presenter: exhibit overlays land on their side's
// output only; the frame deadline counts what the outputs do after the swap.
#include "runtime_harness.hpp"

namespace fog::runtime {
namespace {

using test::Harness;

TEST(RuntimeDrawing, TextOnOneSideIsDrawnOnThatSidesOutputOnly) {
  Harness h({}, {}, {}, nullptr, true);
  h.recorder->script = [](ExhibitContext& c, const ExhibitFrame& f) {
    if (f.index == 0) c.show_text(Side::kBack, "HELLO BACK", {0.1, 0.1}, 0, "t");
  };
  h.sink.keep = true;
  h.frames(0, 0.1);
  ASSERT_EQ(h.sink.last.size(), 2u);
  EXPECT_EQ(test::caption_pixels(h.sink.last[0]), 0u) << "front output";
  EXPECT_GT(test::caption_pixels(h.sink.last[1]), 20u) << "back output";
}

TEST(RuntimeDrawing, AlternateFramesAreReProjectedToTheLateHeadSample) {
  // A tracked viewer walking along the film: with Reprojection::kAlternate every other frame's
  // tracked view is re-projected (its late eye moved), and the run keeps sample-to-swap apart
  // for frames with and without it.
  RuntimeOptions options;
  options.reprojection = Reprojection::kAlternate;
  Harness h({{0.0, 3.0, {-0.5, 0.0, 1.5}, {0.5, 0.0, 0.0}}}, {}, options, nullptr, true);
  h.sink.keep = true;
  h.frames(0, 1.0);
  const auto& stats = h.runtime->stats();
  EXPECT_FALSE(stats.sample_to_swap_reprojected_ms.empty());
  EXPECT_FALSE(stats.sample_to_swap_plain_ms.empty());
  EXPECT_FALSE(stats.reproject_ms.empty());
  EXPECT_EQ(stats.render_ms.size(), 2 * stats.frames) << "two outputs, one view each";
  const auto& timing = h.runtime->last_timing();
  ASSERT_EQ(timing.views.size(), 2u);
  for (const auto& v : timing.views) {
    EXPECT_LE(timing.t, v.render_start);
    EXPECT_LE(v.render_start, v.render_end);
    EXPECT_LE(v.render_end, timing.swap);
  }
  bool with = false, without = false;
  for (const auto& line : h.runtime->summary(1.0)) {
    with = with || line.rfind("head sample to swap with re-projection", 0) == 0;
    without = without || line.rfind("head sample to swap without re-projection", 0) == 0;
  }
  EXPECT_TRUE(with && without);
}

TEST(RuntimeDrawing, ReprojectionOffNeverReProjects) {
  RuntimeOptions options;
  options.reprojection = Reprojection::kOff;
  Harness h({{0.0, 3.0, {-0.5, 0.0, 1.5}, {0.5, 0.0, 0.0}}}, {}, options, nullptr, true);
  h.sink.keep = true;
  h.frames(0, 0.5);
  EXPECT_TRUE(h.runtime->stats().reproject_ms.empty());
  EXPECT_TRUE(h.runtime->stats().sample_to_swap_reprojected_ms.empty());
  EXPECT_FALSE(h.runtime->stats().sample_to_swap_plain_ms.empty());
}

TEST(RuntimeDrawing, TheFrameDeadlineCountsTheWritersAfterTheSwap) {
  // An output sink that takes 40 ms after the swap (off-screen: the video and PNG writers): the
  // deadline holds the frame rate, so it counts that time; the swap time does not.
  RuntimeOptions options;
  options.target_fps = 5;
  Harness h({}, {}, options, nullptr, true);
  h.sink.keep = true;
  h.sink.delay_ms = 40;
  h.frames(0, 0.4);
  const auto& stats = h.runtime->stats();
  ASSERT_EQ(stats.to_end_ms.size(), stats.frames);
  ASSERT_EQ(stats.to_swap_ms.size(), stats.frames);
  for (size_t i = 0; i < stats.frames; ++i) {
    EXPECT_GE(stats.to_end_ms[i], stats.to_swap_ms[i] + 40.0 - 0.5) << "frame " << i;
  }
  EXPECT_EQ(stats.point_budget.size(), stats.frames);
}

}  // namespace
}  // namespace fog::runtime
