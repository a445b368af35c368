// The runtime test harness: a test site, fake sources, a presenter (null, or off-screen for tests
// that look at pixels), a Runtime with a recording exhibit and DirectManipulation, and frames at
// simulated times.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "fog/runtime/runtime.hpp"
#include "fog/runtime/signals.hpp"
#include "fog/test/support.hpp"
#include "fog/touch/touch_runtime.hpp"
#include "fog/tracking/multi_head_filter.hpp"
#include "runtime_fakes.hpp"

namespace fog::runtime::test {

// Records what exhibits see.
class Recorder final : public Exhibit {
 public:
  bool on_touch(ExhibitContext&, const ExhibitTouch& t) override {
    touches.push_back(t);
    return false;
  }
  void on_frame(ExhibitContext& c, const ExhibitFrame& f) override {
    if (c.model_count() > 0) pose = c.model_pose(0);
    tracked_side = f.tracked_side;
    if (script) script(c, f);
  }
  void on_scene(ExhibitContext& c) override {
    ++scenes;
    scene_pose = c.model_count() ? c.model_scene_pose(0) : Eigen::Affine3d::Identity();
  }
  std::vector<ExhibitTouch> touches;
  Eigen::Affine3d pose = Eigen::Affine3d::Identity();
  Eigen::Affine3d scene_pose = Eigen::Affine3d::Identity();
  std::optional<Side> tracked_side;
  int scenes = 0;
  std::function<void(ExhibitContext&, const ExhibitFrame&)> script;
};

struct Harness {
  fog::test::TempDir dir;
  Site site;
  std::unique_ptr<Devices> devices;
  KeepFrames sink;
  std::unique_ptr<viewer::Presenter> presenter;
  std::unique_ptr<Runtime> runtime;
  Recorder* recorder = nullptr;

  // `head`: spans of a tracked eye (none: nobody tracked); `strokes`: fingers on the film;
  // `viewers`: several viewers (the spans' targets tell them apart), else one.
  explicit Harness(std::vector<FakeHeadSource::Span> head = {}, std::vector<FingerStroke> strokes = {},
                   RuntimeOptions options = {}, std::shared_ptr<std::atomic<bool>> head_connected = nullptr,
                   bool draw = false, std::optional<tracking::MultiHeadOptions> viewers = std::nullopt) {
    clear_stop_request();
    auto s = load_site(write_test_site(dir.path()));
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    site = std::move(*s);
    DeviceSetup setup;
    if (!head.empty()) setup.head_source = std::make_unique<FakeHeadSource>(head, head_connected);
    setup.viewers = std::move(viewers);
    setup.touch = site.touch;
    auto source = std::make_unique<ScriptedScanSource>(strokes, 12.0);
    total_scans = source->total();
    setup.scan_source = std::move(source);
    setup.touch_options.lossless = true;
    setup.frame_clock = true;
    auto d = Devices::create(std::move(setup));
    EXPECT_TRUE(d.ok());
    devices = std::move(*d);
    // Pixels only where a test looks at them: the null presenter keeps the rest GL-free (and fast
    // under the sanitizers).
    auto p = draw ? viewer::create_offscreen_presenter(site.installation, {.preview_width_px = 320, .sinks = {&sink}})
                  : viewer::create_null_presenter();
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().message);
    presenter = std::move(*p);
    options.watch_scene = false;
    runtime = std::make_unique<Runtime>(site, *devices, *presenter, options);
    auto rec = std::make_unique<Recorder>();
    recorder = rec.get();
    runtime->add_exhibit(std::move(rec));
    viewer::InteractionOptions io;
    io.idle_reset_s = idle_reset_s;
    runtime->add_exhibit(std::make_unique<DirectManipulation>(io));
    Status first = runtime->load_first_scene();
    EXPECT_TRUE(first.ok()) << (first.ok() ? "" : first.error().message);
    devices->start();
    // Every scripted scan through the pipeline before frames start: frames at simulated times
    // then see exactly the events up to their time.
    for (int i = 0; i < 500 && devices->touch_runtime()->stats().scans < total_scans; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~Harness() { devices->stop(); }

  // Frames at 25 Hz of simulated time from `from_s` to `to_s`.
  void frames(double from_s, double to_s) {
    for (double t = from_s; t <= to_s + 1e-9; t += 0.04) {
      auto r = runtime->frame(at(t));
      ASSERT_TRUE(r.ok()) << r.error().message;
      ASSERT_TRUE(*r);
      now_s = t;
    }
  }
  // Frames (in simulated time, real time passing too) until `done` or 5 s of real time.
  bool frames_until(const std::function<bool()>& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!done() && std::chrono::steady_clock::now() < deadline) {
      now_s += 0.04;
      auto r = runtime->frame(at(now_s));
      if (!r.ok() || !*r) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return done();
  }
  uint64_t total_scans = 0;
  double now_s = 0;
  static inline double idle_reset_s = 0;
};

inline double rotation_angle(const Eigen::Affine3d& a, const Eigen::Affine3d& b) {
  return Eigen::AngleAxisd(a.linear().inverse() * b.linear()).angle();
}

}  // namespace fog::runtime::test
