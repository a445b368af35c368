// The runtime's drawing through the off-screen presenter: exhibit overlays land on their side's
// output only.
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

}  // namespace
}  // namespace fog::runtime
