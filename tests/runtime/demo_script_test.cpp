// The demo's two visitors through the real devices: an LMS200 emulator on a pseudo-terminal
// measures both visitors' fingers, the real driver and touch pipeline read it, two eye paths are
// two tracked viewers, and the runtime (null presenter, fixed-step frames) attributes every touch
// to a side. Real time passes (the emulator scans at its own rate), so the run is a few seconds.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "fog/runtime/demo_script.hpp"
#include "fog/runtime/runtime.hpp"
#include "fog/runtime/signals.hpp"
#include "fog/runtime/site.hpp"

namespace fs = std::filesystem;

namespace fog::runtime {
namespace {

TEST(DemoScript, TwoVisitorsTouchAtOnceFromBothSidesThroughTheEmulatedScanner) {
  clear_stop_request();
  auto site = load_site(fs::path(FOG_CONTENT_DIR) / "default" / "installation.json");
  ASSERT_TRUE(site.ok()) << site.error().message;
  const DemoScript script = demo_script(2);
  ASSERT_EQ(script.visitors.size(), 2u);
  auto scanner = EmulatedScanner::create(*site, script.strokes);
  ASSERT_TRUE(scanner.ok()) << scanner.error().message;
  DeviceSetup setup;
  set_demo_visitors(script, setup);
  setup.touch = site->touch;
  setup.frame_clock = true;
  auto devices = Devices::create(std::move(setup));
  ASSERT_TRUE(devices.ok());
  auto presenter = viewer::create_null_presenter();
  ASSERT_TRUE(presenter.ok());
  RuntimeOptions options;
  options.watch_scene = false;
  options.status_interval_s = 0;
  Runtime rt(*site, **devices, **presenter, options);
  auto check = std::make_unique<DemoAttributionCheck>(script);
  const DemoAttributionCheck* attribution = check.get();
  rt.add_exhibit(std::move(check));
  rt.add_exhibit(std::make_unique<DirectManipulation>());
  ASSERT_TRUE(rt.load_first_scene().ok());
  ASSERT_TRUE((*scanner)->start().ok());
  const Time start = now();
  (*devices)->start();
  // The first 8 s of the cycle: both visitors come up and turn the sculpture at the same time
  // (5 to 7.3 s), one from each side.
  LoopOptions loop;
  loop.duration_s = 8.0;
  loop.fixed_fps = 25;
  loop.before_frame = [&](Time, double) { (*scanner)->tick(); };
  std::array<int, 2> owners_seen{-1, -1};
  loop.after_frame = [&](Time, double exhibit_s) {
    if (exhibit_s > 6.0 && exhibit_s < 6.1) {
      owners_seen = {rt.plan().view(Side::kFront).owner, rt.plan().view(Side::kBack).owner};
    }
  };
  auto ran = run_loop(rt, loop, start);
  (*devices)->stop();
  (*scanner)->stop();
  ASSERT_TRUE(ran.ok()) << ran.error().message;
  EXPECT_EQ(owners_seen[0], 0) << "visitor 0 owns the front";
  EXPECT_EQ(owners_seen[1], 1) << "visitor 1 owns the back";
  const auto& stats = rt.stats();
  std::printf("%s; downs per side: front %llu, back %llu; picks %llu\n", attribution->summary().c_str(),
              static_cast<unsigned long long>(stats.touches_by_side[0]),
              static_cast<unsigned long long>(stats.touches_by_side[1]), static_cast<unsigned long long>(stats.picks));
  EXPECT_EQ(attribution->downs(), 2u);
  EXPECT_EQ(attribution->unmatched(), 0u);
  EXPECT_EQ(attribution->errors(), 0u) << attribution->summary();
  EXPECT_EQ(stats.touches_by_side[0], 1u);
  EXPECT_EQ(stats.touches_by_side[1], 1u);
  EXPECT_EQ(stats.picks, 2u) << "each finger picked the sculpture under its own side's eye";
}

}  // namespace
}  // namespace fog::runtime
