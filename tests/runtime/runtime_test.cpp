// The live runtime in-process: frames at simulated times with fake head and scan sources (the scan
// source runs through the real touch pipeline) and the null presenter (no GL).
#include <condition_variable>
#include <cstdio>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "fog/scenes/loaders.hpp"
#include "fog/viewer/renderer.hpp"
#include "runtime_harness.hpp"

namespace fog::runtime {
namespace {

using test::at;
using test::Harness;
using test::rotation_angle;

TEST(Runtime, TouchPicksAndDragsTheModelFromTheFront) {
  // Nobody tracked: the touch comes from the scan plane's side (front); a drag turns the cube.
  Harness h({}, {{3.0, 4.5, {0.0, 0.0}, {0.25, 0.0}}});
  h.frames(0, 5.0);
  ASSERT_FALSE(h.recorder->touches.empty());
  const auto& down = h.recorder->touches.front();
  EXPECT_EQ(down.phase, viewer::TouchPhase::kDown);
  EXPECT_EQ(down.side, Side::kFront);
  ASSERT_TRUE(down.model.has_value());
  EXPECT_EQ(*down.model, 0u);
  EXPECT_NEAR(down.hit_m.z(), 0.2, 0.02) << "the ray from the front eye enters the cube's front face";
  EXPECT_NEAR(down.hit_model.z(), 0.2, 0.02);
  EXPECT_EQ(h.runtime->stats().picks, 1u);
  EXPECT_GT(rotation_angle(h.recorder->pose, h.recorder->scene_pose), 0.2) << "the drag turned the model";
}

TEST(Runtime, TouchFromTheBackUsesTheBackViewersEye) {
  // A viewer tracked behind the film: the same touch comes from the back, picks through the back
  // face and the drag turns the model the other way round.
  Harness back({{0.0, 12.0, {0.0, 0.0, -1.5}}}, {{3.0, 4.5, {0.0, 0.0}, {0.25, 0.0}}});
  back.frames(0, 5.0);
  ASSERT_FALSE(back.recorder->touches.empty());
  const auto& down = back.recorder->touches.front();
  EXPECT_EQ(down.side, Side::kBack);
  ASSERT_TRUE(down.model.has_value());
  EXPECT_NEAR(down.hit_m.z(), -0.2, 0.02) << "the ray from the back eye enters the cube's back face";
  EXPECT_EQ(back.recorder->tracked_side, Side::kBack);
  const Eigen::Matrix3d r_back = back.recorder->scene_pose.linear().inverse() * back.recorder->pose.linear();

  Harness front({}, {{3.0, 4.5, {0.0, 0.0}, {0.25, 0.0}}});
  front.frames(0, 5.0);
  const Eigen::Matrix3d r_front = front.recorder->scene_pose.linear().inverse() * front.recorder->pose.linear();
  // The same finger motion turns the surface under it: about +y from the front, -y from the back.
  const Eigen::AngleAxisd a_back(r_back), a_front(r_front);
  EXPECT_LT((a_back.axis() * a_back.angle() + a_front.axis() * a_front.angle()).norm(), 0.3 * a_front.angle());
}

TEST(Runtime, TapOnFogShowsTheNextScene) {
  Harness h({}, {{3.0, 3.15, {0.8, 0.6}, {0.8, 0.6}}});
  h.frames(0, 3.6);
  EXPECT_EQ(h.runtime->stats().picks, 0u);
  ASSERT_TRUE(h.frames_until([&] { return h.runtime->scene_index() == 1; })) << "the tap asked for the next scene";
  EXPECT_EQ(h.runtime->scene_name(), "second");
  EXPECT_EQ(h.recorder->scenes, 2);
}

TEST(Runtime, ADeviceThatGoesDownAndComesBackShowsInTheHud) {
  auto connected = std::make_shared<std::atomic<bool>>(true);
  Harness h({{0.0, 12.0, {0.1, 0.0, 1.5}}}, {}, {}, connected);
  auto head_line = [&] {
    for (const auto& l : h.runtime->hud_lines()) {
      if (l.find("head: ") != std::string::npos) return l;
    }
    return std::string();
  };
  h.frames(0, 1.0);
  EXPECT_NE(head_line().find("tracking"), std::string::npos) << head_line();
  *connected = false;
  h.frames(1.04, 2.0);
  EXPECT_NE(head_line().find("disconnected"), std::string::npos) << head_line();
  *connected = true;
  h.frames(2.04, 3.0);
  EXPECT_NE(head_line().find("tracking"), std::string::npos) << head_line();
}

TEST(Runtime, ABrokenSceneOnReloadKeepsTheOldScene) {
  Harness h;
  h.frames(0, 0.5);
  fog::test::write_text(h.dir.path() / "first.json", "{\"version\": 1, \"models\": [");  // cut off mid-write
  request_reload();
  ASSERT_TRUE(h.frames_until([&] { return h.runtime->stats().scene_load_failures == 1; }));
  EXPECT_EQ(h.runtime->scene_name(), "first");
  bool shown = false;
  for (const auto& l : h.runtime->hud_lines()) shown = shown || l.find("reload failed") != std::string::npos;
  EXPECT_TRUE(shown) << "the HUD says the reload failed";
  h.frames(h.now_s + 0.04, h.now_s + 0.5);  // and frames go on
}

TEST(Runtime, SighupsReloadOnceAndAreCounted) {
  Harness h;
  h.frames(0, 0.5);
  for (int i = 0; i < 3; ++i) request_reload();
  ASSERT_TRUE(h.frames_until([&] { return h.runtime->stats().scene_loads == 2; }));
  EXPECT_EQ(h.runtime->stats().reloads_coalesced, 2u);
  EXPECT_EQ(h.recorder->scenes, 2);
}

TEST(Runtime, IdleResetEasesTheModelBack) {
  Harness::idle_reset_s = 1.0;
  Harness h({}, {{3.0, 4.5, {0.0, 0.0}, {0.25, 0.0}}});
  Harness::idle_reset_s = 0;
  h.frames(0, 5.0);
  EXPECT_GT(rotation_angle(h.recorder->pose, h.recorder->scene_pose), 0.2);
  h.frames(5.04, 8.0);  // idle from 4.5 s: reset at 5.5 s, eased over 1 s
  EXPECT_LT(rotation_angle(h.recorder->pose, h.recorder->scene_pose), 1e-6);
}

TEST(Runtime, AHungSceneLoadIsAbandonedAndFramesGoOn) {
  // A model loader that never returns until released (a dead share): the reload is abandoned
  // after the timeout, the old scene stays, and shutdown does not wait for the stuck thread.
  auto gate = std::make_shared<std::pair<std::mutex, std::condition_variable>>();
  auto released = std::make_shared<bool>(false);
  auto calls = std::make_shared<std::atomic<int>>(0);
  auto returned = std::make_shared<std::atomic<bool>>(false);
  RuntimeOptions o;
  o.scene_load_timeout_s = 0.3;
  o.load_model = [gate, released, calls, returned](const scenes::ModelEntry& e) -> Result<scenes::Model> {
    if ((*calls)++ == 0) return load_model_entry(e);
    std::unique_lock lock(gate->first);
    gate->second.wait(lock, [&] { return *released; });
    *returned = true;
    return Error("released");
  };
  {
    Harness h({}, {}, o);
    h.frames(0, 0.2);
    request_reload();
    ASSERT_TRUE(h.frames_until([&] { return h.runtime->stats().scene_load_failures == 1; }));
    EXPECT_EQ(h.runtime->scene_name(), "first");
    EXPECT_FALSE(h.runtime->scene_loading());
    h.frames(h.now_s + 0.04, h.now_s + 0.2);
  }
  {
    std::lock_guard lock(gate->first);
    *released = true;
  }
  gate->second.notify_all();
  // Let the abandoned thread finish before the process ends (it holds only its own state).
  while (!*returned) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

TEST(Runtime, ExhibitsCanHideAndAddModels) {
  Harness h;
  std::optional<size_t> added;
  h.recorder->script = [&](ExhibitContext& c, const ExhibitFrame& f) {
    if (f.index == 0) c.set_model_visible(0, false);
    if (f.index == 1) {
      auto m = scenes::load_model(h.dir.path() / "cube.ply");
      ASSERT_TRUE(m.ok());
      auto r = c.add_model("second cube", std::make_shared<scenes::Model>(std::move(*m)),
                           Eigen::Affine3d(Eigen::Translation3d(0.5, 0, 0)));
      ASSERT_TRUE(r.ok());
      added = *r;
    }
  };
  h.frames(0, 0.2);
  ASSERT_TRUE(added.has_value());
  EXPECT_EQ(*added, 1u);
}

}  // namespace
}  // namespace fog::runtime

namespace fog::runtime {
namespace {

TEST(Runtime, EveryFrameKeepsItsTiming) {
  test::Harness h({{0.0, 3.0, {0.1, 0.0, 1.5}}});
  h.frames(0.0, 2.0);
  const auto& timing = h.runtime->last_timing();
  ASSERT_TRUE(timing.head_stamp.has_value());
  EXPECT_LE(*timing.head_stamp, timing.t) << "a frame-clock frame only sees samples arrived by its time";
  EXPECT_GE(timing.predicted_for, timing.t);
  EXPECT_GE(timing.swap, timing.t);
  ASSERT_TRUE(timing.sample_to_swap_ms().has_value());
  EXPECT_NEAR(*timing.sample_to_swap_ms(), to_seconds(timing.swap - *timing.head_stamp) * 1e3, 1e-9);
  EXPECT_FALSE(timing.reprojected) << "the null presenter draws no views";
  const auto& stats = h.runtime->stats();
  EXPECT_EQ(stats.sample_to_swap_ms.size(), stats.head_age_ms.size());
  EXPECT_EQ(stats.sample_to_swap_plain_ms.size(), stats.sample_to_swap_ms.size());
  bool found = false;
  for (const auto& line : h.runtime->summary(1.0)) found = found || line.rfind("head sample to swap: p50", 0) == 0;
  EXPECT_TRUE(found);
  bool hud = false;
  for (const auto& line : h.runtime->hud_lines()) hud = hud || line.find("sample-swap") != std::string::npos;
  EXPECT_TRUE(hud) << "the HUD shows sample-to-swap";
}

TEST(Devices, FrameClockSamplesArePredictedToTheDisplayTime) {
  // A head moving at 0.5 m/s along x: the late sample predicted 100 ms ahead leads the one for
  // now by 5 cm (the filter's smoothing lags both alike).
  test::Harness h({{0.0, 3.0, {-0.5, 0.0, 1.5}, {0.5, 0.0, 0.0}}});
  h.frames(0.0, 1.0);
  const Time t = test::at(1.5);
  const auto now_sample = h.devices->head_late(t, t);
  const auto ahead = h.devices->head_late(t, t + from_seconds(0.1));
  ASSERT_TRUE(now_sample && ahead);
  EXPECT_EQ(now_sample->stamp, ahead->stamp);
  EXPECT_NEAR(ahead->eye_m.x() - now_sample->eye_m.x(), 0.05, 0.005);
  EXPECT_NEAR(ahead->eye_m.y(), now_sample->eye_m.y(), 1e-6);
  EXPECT_LE(now_sample->stamp, t);
  // Never further than 0.2 s past the sample.
  const auto far = h.devices->head_late(t, t + from_seconds(5.0));
  ASSERT_TRUE(far);
  EXPECT_LT(far->eye_m.x() - now_sample->eye_m.x(), 0.5 * 0.25);
}

TEST(Runtime, TheHeadIsPredictedToSwapPlusTheProjectorsLatency) {
  // The same moving head with and without 80 ms of display latency on every output: the planned
  // eye leads by the head's speed times those 80 ms.
  const std::vector<test::FakeHeadSource::Span> head{{0.0, 3.0, {-0.5, 0.0, 1.5}, {0.25, 0.0, 0.0}}};
  test::Harness plain(head);
  test::Harness late(head);
  for (auto& o : late.site.installation.outputs) o.display_latency_ms = 80;
  plain.frames(0.0, 2.0);
  late.frames(0.0, 2.0);
  const auto& a = plain.runtime->last_timing();
  const auto& b = late.runtime->last_timing();
  EXPECT_GE(to_seconds(b.predicted_for - b.t), 0.08);
  EXPECT_LT(to_seconds(a.predicted_for - a.t), 0.08);
  const double lead =
      late.runtime->plan().view(Side::kFront).eye_m.x() - plain.runtime->plan().view(Side::kFront).eye_m.x();
  EXPECT_NEAR(lead, 0.25 * 0.08, 0.005);
}

TEST(Site, ReprojectionAndDisplayLatencyAreRead) {
  fog::test::TempDir dir;
  (void)test::write_test_site(dir.path());
  fog::test::write_text(dir.path() / "m2p.json", R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
    "outputs": [{"name": "f", "view": "front", "size_px": [64, 48], "display_latency_ms": 35}], "scene": "first.json",
    "runtime": {"reprojection": "off", "target_fps": 20}})");
  auto site = load_site(dir.path() / "m2p.json");
  ASSERT_TRUE(site.ok()) << site.error().message;
  EXPECT_DOUBLE_EQ(site->installation.outputs[0].display_latency_ms, 35.0);
  EXPECT_EQ(runtime_options(site->runtime).reprojection, Reprojection::kOff);
  EXPECT_DOUBLE_EQ(site->runtime.target_fps, 20.0);
  fog::test::write_text(dir.path() / "bad_m2p.json", R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
    "outputs": [{"name": "f", "view": "front", "size_px": [64, 48], "display_latency_ms": -3}], "scene": "first.json",
    "runtime": {"reprojection": "sometimes"}})");
  auto bad = load_site(dir.path() / "bad_m2p.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("display_latency_ms"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("reprojection"), std::string::npos) << bad.error().message;
}

TEST(Site, TargetFpsIsANumberRefreshOrOff) {
  fog::test::TempDir dir;
  auto plain = load_site(test::write_test_site(dir.path()));
  ASSERT_TRUE(plain.ok()) << plain.error().message;
  EXPECT_TRUE(plain->runtime.target_refresh) << "the default: the outputs' refresh rate";
  EXPECT_TRUE(runtime_options(plain->runtime).target_refresh);
  const std::vector<std::tuple<std::string, bool, double>> cases{
      {R"("refresh")", true, 0.0}, {R"("off")", false, 0.0}, {"0", false, 0.0}, {"20", false, 20.0}};
  for (const auto& [value, refresh, fps] : cases) {
    fog::test::write_text(dir.path() / "fps.json", R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
      "outputs": [{"name": "f", "view": "front", "size_px": [64, 48]}], "scene": "first.json",
      "runtime": {"target_fps": )" + value + "}}");
    auto site = load_site(dir.path() / "fps.json");
    ASSERT_TRUE(site.ok()) << value << ": " << site.error().message;
    EXPECT_EQ(site->runtime.target_refresh, refresh) << value;
    EXPECT_DOUBLE_EQ(site->runtime.target_fps, fps) << value;
  }
  fog::test::write_text(dir.path() / "bad_fps.json", R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
    "outputs": [{"name": "f", "view": "front", "size_px": [64, 48]}], "scene": "first.json",
    "runtime": {"target_fps": "vsync"}})");
  auto bad = load_site(dir.path() / "bad_fps.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("target_fps"), std::string::npos) << bad.error().message;
}

// A presenter whose outputs swap at 30 Hz (a window presenter on a 30 Hz monitor).
class ThirtyHertz final : public viewer::Presenter {
 public:
  ThirtyHertz() {
    auto p = viewer::create_null_presenter();
    inner_ = std::move(*p);
  }
  Status set_scene(const viewer::SceneContent& c) override { return inner_->set_scene(c); }
  Status set_model_transform(size_t m, const Eigen::Affine3d& p) override { return inner_->set_model_transform(m, p); }
  Status set_model_visible(size_t m, bool v) override { return inner_->set_model_visible(m, v); }
  Status present(const viewer::PresentFrame& f) override { return inner_->present(f); }
  std::string describe() const override { return "30 Hz test presenter"; }
  void request_screenshot(const std::filesystem::path&) override {}
  std::optional<double> refresh_hz() const override { return 30.0; }

 private:
  std::unique_ptr<viewer::Presenter> inner_;
};

TEST(Runtime, TheFrameDeadlineDefaultsToTheOutputsRefreshRate) {
  Harness h;
  ThirtyHertz presenter;
  for (bool refresh : {true, false}) {
    RuntimeOptions options = runtime_options(h.site.runtime);  // the installation's default: refresh
    options.target_refresh = refresh;
    options.watch_scene = false;
    Runtime rt(h.site, *h.devices, presenter, options);
    ASSERT_TRUE(rt.load_first_scene().ok());
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(rt.frame(at(0.04 * i)).ok());
    // A deadline records the budget it used each frame; the fixed budget records nothing.
    EXPECT_EQ(rt.stats().point_budget.size(), refresh ? 5u : 0u) << (refresh ? "refresh" : "fixed");
  }
}

TEST(Site, OneReaderValidatesEverySectionAndResolvesPaths) {
  fog::test::TempDir dir;
  const auto file = test::write_test_site(dir.path());
  auto site = load_site(file);
  ASSERT_TRUE(site.ok()) << site.error().message;
  EXPECT_EQ(site->installation.scenes.size(), 2u);
  ASSERT_TRUE(site->touch.has_value());
  EXPECT_DOUBLE_EQ(site->touch->pipeline.film_size_m[0], 2.0);
  EXPECT_FALSE(site->has_tracker());
  // A misspelt field in any section is an error naming the file and the JSON path.
  fog::test::write_text(dir.path() / "bad.json", R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
    "outputs": [{"name": "f", "view": "front"}], "scene": "first.json",
    "tracking": {"source": "vrpn", "vrpn": {"trackr": "Head"}}})");
  auto bad = load_site(dir.path() / "bad.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("bad.json"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("tracking.vrpn"), std::string::npos) << bad.error().message;
  fog::test::write_text(dir.path() / "bad_runtime.json", R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
    "outputs": [{"name": "f", "view": "front"}], "scene": "first.json", "runtime": {"idle_rest_s": 3}})");
  auto typo = load_site(dir.path() / "bad_runtime.json");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message.find("idle_rest_s"), std::string::npos) << typo.error().message;
}

}  // namespace
}  // namespace fog::runtime

namespace fog::runtime {
namespace {

TEST(Runtime, SigtermEndsAFirstSceneLoadThatHangs) {
  // The first scene's model hangs (a FIFO on a dead share would): a stop request still ends the
  // start-up at once with a clear error, and nothing waits for the stuck thread.
  fog::test::TempDir dir;
  clear_stop_request();
  auto site = load_site(test::write_test_site(dir.path()));
  ASSERT_TRUE(site.ok());
  auto released = std::make_shared<std::atomic<bool>>(false);
  auto returned = std::make_shared<std::atomic<bool>>(false);
  RuntimeOptions o;
  o.load_model = [released, returned](const scenes::ModelEntry&) -> Result<scenes::Model> {
    while (!*released) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    *returned = true;
    return Error("released");
  };
  auto devices = Devices::create({});
  ASSERT_TRUE(devices.ok());
  auto presenter = viewer::create_null_presenter();
  ASSERT_TRUE(presenter.ok());
  Runtime rt(*site, **devices, **presenter, o);
  std::thread stopper([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    request_stop();
  });
  Status s = rt.load_first_scene();
  stopper.join();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("stopped while loading"), std::string::npos) << s.error().message;
  clear_stop_request();
  *released = true;
  while (!*returned) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

// Two visitors, one on each side: two heads the source names (two VRPN sensors, two marker ids)
// are viewers 0 and 1, each side is planned for its own owner.
tracking::MultiHeadOptions two_viewers() {
  tracking::MultiHeadOptions o;
  o.max_viewers = 2;
  o.fixed_targets = {0, 1};
  return o;
}

bool has_line(const std::vector<std::string>& lines, const std::string& start) {
  for (const auto& l : lines)
    if (l.rfind(start, 0) == 0) return true;
  return false;
}

TEST(RuntimeViewers, EachSideIsPlannedForItsOwnViewer) {
  const Vec3 a(0.3, 0.1, 1.5), b(-0.2, 0.0, -1.8);
  Harness h({{0.0, 3.0, a, Vec3::Zero(), 0}, {0.0, 3.0, b, Vec3::Zero(), 1}}, {}, {}, nullptr, false, two_viewers());
  h.frames(0, 2.0);
  const auto& plan = h.runtime->plan();
  EXPECT_EQ(plan.view(Side::kFront).owner, 0);
  EXPECT_EQ(plan.view(Side::kBack).owner, 1);
  EXPECT_EQ(plan.view(Side::kFront).source, viewer::EyeSource::kTracked);
  EXPECT_EQ(plan.view(Side::kBack).source, viewer::EyeSource::kTracked);
  EXPECT_LT((plan.view(Side::kFront).eye_m - a).norm(), 1e-3);
  EXPECT_LT((plan.view(Side::kBack).eye_m - b).norm(), 1e-3);
  const auto& timing = h.runtime->last_timing();
  ASSERT_TRUE(timing.head_stamp.has_value());
  EXPECT_LE(*timing.head_stamp, timing.t);
  EXPECT_TRUE(has_line(h.runtime->hud_lines(), "viewer 0 front owner")) << fmt::format("{}", h.runtime->hud_lines());
  EXPECT_TRUE(has_line(h.runtime->hud_lines(), "viewer 1 back owner"));
  const auto heads = h.devices->heads_at(at(2.0));
  ASSERT_EQ(heads.viewers.size(), 2u);
  EXPECT_EQ(heads.viewers[0].id, 0);
  EXPECT_EQ(heads.viewers[1].id, 1);
}

TEST(RuntimeViewers, OneViewerLostAndRegainedWhileTheOtherKeepsTheirSide) {
  // Viewer 1 (back) leaves at 2 s and comes back at 3.5 s; viewer 0 stays in front throughout.
  const Vec3 a(0.3, 0.1, 1.5), b(-0.2, 0.0, -1.8);
  Harness h({{0.0, 6.0, a, Vec3::Zero(), 0}, {0.0, 2.0, b, Vec3::Zero(), 1}, {3.5, 6.0, b, Vec3::Zero(), 1}}, {}, {},
            nullptr, false, two_viewers());
  double front_drift_m = 0;
  int front_not_owned = 0;
  std::vector<std::pair<double, int>> back_owner;  // (exhibit time, owner)
  h.recorder->script = [&](ExhibitContext&, const ExhibitFrame& f) {
    if (f.exhibit_s < 0.5) return;
    front_drift_m = std::max(front_drift_m, (f.eye(Side::kFront) - a).norm());
    front_not_owned += f.plan->view(Side::kFront).owner != 0;
    back_owner.emplace_back(f.exhibit_s, f.plan->view(Side::kBack).owner);
  };
  h.frames(0, 1.9);
  EXPECT_EQ(h.runtime->plan().view(Side::kBack).owner, 1);
  h.frames(1.94, 2.6);
  EXPECT_EQ(h.runtime->plan().view(Side::kBack).source, viewer::EyeSource::kHeld) << "lost for a moment: held";
  h.frames(2.64, 3.4);
  EXPECT_EQ(h.runtime->plan().view(Side::kBack).owner, -1) << "gone after the tracking timeout";
  EXPECT_NE(h.runtime->plan().view(Side::kBack).source, viewer::EyeSource::kTracked);
  h.frames(3.44, 5.5);
  EXPECT_EQ(h.runtime->plan().view(Side::kBack).owner, 1) << "regained with the same id";
  EXPECT_LT((h.runtime->plan().view(Side::kBack).eye_m - b).norm(), 1e-3) << "eased back to the viewer";
  EXPECT_EQ(front_not_owned, 0) << "the front viewer kept the front throughout";
  EXPECT_LT(front_drift_m, 1e-3);
  ASSERT_FALSE(back_owner.empty());
}

TEST(RuntimeViewers, TwoFingersAtOnceEachPickWithTheirOwnSidesEye) {
  // One visitor close in front (viewer 0), one close behind (viewer 1), each touching the cube on
  // their own side of its centre at the same time: each touch is theirs, from their side, and the
  // ray from their own eye picks the cube through the face they see.
  const Vec3 a(0.25, 0.0, 0.6), b(-0.25, 0.0, -0.6);
  const std::vector<test::FingerStroke> fingers{{3.0, 4.5, {0.1, 0.0}, {0.18, 0.0}},
                                                {3.0, 4.5, {-0.1, -0.1}, {-0.18, -0.1}}};
  Harness h({{0.0, 6.0, a, Vec3::Zero(), 0}, {0.0, 6.0, b, Vec3::Zero(), 1}}, fingers, {}, nullptr, false,
            two_viewers());
  h.frames(0, 5.0);
  std::map<uint32_t, Side> expected;  // by touch id: the side of the finger's owner
  int downs = 0, errors = 0, events = 0;
  for (const auto& t : h.recorder->touches) {
    if (t.phase == viewer::TouchPhase::kDown) {
      ++downs;
      expected[t.id] = t.position_m.x() > 0 ? Side::kFront : Side::kBack;
      const bool front = expected[t.id] == Side::kFront;
      EXPECT_EQ(t.viewer, front ? 0 : 1);
      ASSERT_TRUE(t.model.has_value());
      EXPECT_NEAR(t.hit_m.z(), front ? 0.2 : -0.2, 0.02) << "picked through the face its own viewer sees";
      EXPECT_LT((t.eye_m - (front ? a : b)).norm(), 1e-3) << "the ray starts at its own side's eye";
    }
    ASSERT_TRUE(expected.count(t.id));
    ++events;
    errors += t.side != expected[t.id];
  }
  EXPECT_EQ(downs, 2);
  EXPECT_EQ(errors, 0) << errors << " of " << events << " touch events attributed to the wrong side";
  std::printf("attribution errors: %d of %d touch events (%d downs)\n", errors, events, downs);
  EXPECT_EQ(h.runtime->stats().touches_by_side[0], 1u);
  EXPECT_EQ(h.runtime->stats().touches_by_side[1], 1u);
  EXPECT_EQ(h.runtime->stats().picks, 2u);
}

TEST(RuntimeViewers, OneViewerSitesKeepTheSingleViewerHandOver) {
  // Without several viewers a second head is not a viewer: the plan and the HUD are as before.
  Harness h({{0.0, 3.0, {0.3, 0.1, 1.5}}});
  h.frames(0, 1.0);
  EXPECT_FALSE(h.devices->several_viewers());
  EXPECT_EQ(h.runtime->plan().view(Side::kFront).owner, 0);
  EXPECT_FALSE(has_line(h.runtime->hud_lines(), "viewer "));
}

TEST(RuntimeViewers, ASiteWithTwoViewersBuildsOneFilterPerViewerAndTheirIpds) {
  // tracking.viewers with two eye paths and their IPDs: make_site_devices asks for two viewers,
  // the planner follows the site's ownership rules, and each side's stereo uses its owner's IPD.
  fog::test::TempDir dir;
  (void)test::write_test_site(dir.path());
  for (const char* name : {"front", "back"}) {
    const double z = std::string(name) == "front" ? 1.5 : -1.5;
    fog::test::write_text(dir.path() / (std::string(name) + ".json"),
                          fmt::format(R"({{"version": 1, "keys": [{{"t": 0, "eye_m": [0, 0, {}]}}]}})", z));
  }
  fog::test::write_text(dir.path() / "two.json", R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
    "outputs": [{"name": "f", "view": "front", "size_px": [64, 48], "stereo": "side-by-side"}], "scene": "first.json",
    "tracking": {"source": "path", "owner_policy": "centre", "owner_dwell_s": 0.5,
                 "viewers": [{"path_file": "front.json", "ipd_m": 0.058}, {"path_file": "back.json", "ipd_m": 0.07}]}})");
  auto site = load_site(dir.path() / "two.json");
  ASSERT_TRUE(site.ok()) << site.error().message;
  auto setup = make_site_devices(*site);
  ASSERT_TRUE(setup.ok()) << setup.error().message;
  ASSERT_TRUE(setup->viewers.has_value());
  EXPECT_EQ(setup->viewers->max_viewers, 2);
  ASSERT_EQ(setup->viewer_ipd_m.size(), 2u);
  EXPECT_EQ(setup->viewer_ipd_m[1], 0.07);
  const auto planner = view_planner_options(*site);
  EXPECT_EQ(planner.owner_policy, viewer::OwnerPolicy::kCentre);
  EXPECT_EQ(planner.owner_dwell_s, 0.5);
  // The IPD travels with the owner into the view's stereo pair.
  const std::vector<viewer::ViewerSample> viewers{{0, at(0), {0, 0, 1.5}, 0.058}, {1, at(0), {0, 0, -1.5}, 0.07}};
  viewer::ViewPlanner p(planner);
  const auto plan = p.update(at(0), viewers);
  const auto spec = viewer::make_view_spec(site->installation, site->installation.outputs[0], plan.view(Side::kFront));
  EXPECT_EQ(spec.ipd_m, 0.058);
  EXPECT_EQ(viewer::make_view_spec(site->installation, site->installation.outputs[0], plan.view(Side::kBack)).ipd_m,
            0.07);
  // One viewer: the single-viewer pipeline, as before.
  fog::test::write_text(dir.path() / "one.json", R"({"version": 1, "screen": {"width_m": 2, "height_m": 1.5},
    "outputs": [{"name": "f", "view": "front", "size_px": [64, 48]}], "scene": "first.json",
    "tracking": {"source": "path", "path": {"file": "front.json"}}})");
  auto one = load_site(dir.path() / "one.json");
  ASSERT_TRUE(one.ok()) << one.error().message;
  auto one_setup = make_site_devices(*one);
  ASSERT_TRUE(one_setup.ok()) << one_setup.error().message;
  EXPECT_FALSE(one_setup->viewers.has_value());
}

}  // namespace
}  // namespace fog::runtime
