// Attract loop: while nobody is tracked, the exhibit cycles through the installation's scenes and
// shows an invitation on both sides; when a visitor arrives it stops on the scene on show, greets
// them on their side and hands over to interaction (turn, pinch, scale). When they leave for long
// enough, it starts cycling again.
//
//   fog_example_attract_loop [--installation FILE] [--offscreen DIR] [--duration S]
//
// Off-screen (--offscreen, or no display) it runs a scripted day at the exhibit: nobody for the
// first 9 s, then a visitor walks up in front; PNGs of both outputs go to DIR at 2, 8 and 12 s.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fog/core/log.hpp"
#include "fog/runtime/runtime.hpp"
#include "fog/runtime/signals.hpp"
#include "fog/tracking/simulated.hpp"

using namespace fog;

namespace {

class AttractLoop final : public runtime::Exhibit {
 public:
  AttractLoop(double scene_s, double leave_s) : scene_s_(scene_s), leave_s_(leave_s) {}

  // A new scene clears overlays: put back what is still due (a load asked for by the loop may
  // finish just after the visitor arrived).
  void on_scene(runtime::ExhibitContext& c) override {
    if (attracting_) {
      invite(c);
    } else if (welcome_until_ && c.now() < *welcome_until_) {
      welcome(c, to_seconds(*welcome_until_ - c.now()));
    }
  }

  void on_frame(runtime::ExhibitContext& c, const runtime::ExhibitFrame& f) override {
    if (f.tracked()) {
      last_seen_ = f.t;
      if (attracting_) {
        attracting_ = false;
        c.clear_overlays("invite");
        welcome_side_ = *f.tracked_side;
        welcome_until_ = f.t + from_seconds(4.0);
        welcome(c, 4.0);
        c.note("visitor arrived on the " + std::string(to_string(*f.tracked_side)) + ": attract loop paused");
      }
      return;
    }
    const bool gone = !last_seen_ || to_seconds(f.t - *last_seen_) >= leave_s_;
    if (!attracting_ && gone) {
      attracting_ = true;
      next_switch_ = f.t + from_seconds(scene_s_);
      invite(c);
      c.note("nobody tracked: attract loop");
    }
    if (attracting_) {
      if (!next_switch_) next_switch_ = f.t + from_seconds(scene_s_);
      if (f.t >= *next_switch_ && c.scene_count() > 1) {
        c.switch_scene(c.scene_index() + 1, "attract loop");
        next_switch_ = f.t + from_seconds(scene_s_);
      }
    }
  }

  // While attracting, touches only wake the exhibit up; interaction sees them once someone is here.
  bool on_touch(runtime::ExhibitContext&, const runtime::ExhibitTouch&) override { return attracting_; }
  std::string summary() const override { return attracting_ ? "attract loop on" : "attract loop paused"; }

 private:
  void welcome(runtime::ExhibitContext& c, double seconds) {
    c.show_text(welcome_side_, "Welcome! Touch the model to turn it", {0.05, 0.85}, seconds, "welcome");
  }
  void invite(runtime::ExhibitContext& c) {
    for (Side s : {Side::kFront, Side::kBack}) c.show_text(s, "Walk up to the screen", {0.05, 0.85}, 0, "invite");
  }
  double scene_s_;
  double leave_s_;
  bool attracting_ = true;
  std::optional<Time> last_seen_;
  std::optional<Time> next_switch_;
  std::optional<Time> welcome_until_;
  Side welcome_side_ = Side::kFront;
};

}  // namespace

int main(int argc, char** argv) {
  std::string installation, offscreen_dir;
  double duration_s = 14.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "usage: %s [--installation FILE] [--offscreen DIR] [--duration S]\n", argv[0]);
      return 2;
    }
    const std::string value = argv[++i];
    if (arg == "--installation") {
      installation = value;
    } else if (arg == "--offscreen") {
      offscreen_dir = value;
    } else if (arg == "--duration") {
      duration_s = std::atof(value.c_str());
    } else {
      std::fprintf(stderr, "usage: %s [--installation FILE] [--offscreen DIR] [--duration S]\n", argv[0]);
      return 2;
    }
  }
  init_logging({.level = "info"});
  const auto file = installation.empty() ? runtime::default_installation() : std::filesystem::path(installation);
  auto site = runtime::load_site(file);
  if (!site) {
    std::fprintf(stderr, "attract_loop: %s\n", site.error().message.c_str());
    return 1;
  }
  const bool offscreen = !offscreen_dir.empty() || !std::getenv("DISPLAY");
  const std::filesystem::path out = offscreen_dir.empty() ? "attract-loop-out" : offscreen_dir;

  runtime::DeviceSetup setup;
  if (offscreen) {
    // Nobody for 9 s, then a visitor walks up to the front of the film.
    EyePath visitor({{0.0, {0.4, 0.1, 3.0}}, {9.0, {0.4, 0.1, 3.0}}, {11.0, {0.0, 0.1, 1.5}}, {60.0, {0.0, 0.1, 1.5}}},
                    EyePath::Interpolation::kLinear, false);
    setup.head_source = tracking::make_path_source(std::move(visitor),
                                                   {.rate_hz = 60, .loop = false, .absent_until_s = 9.0}, "visitor");
    setup.frame_clock = true;
    site->touch.reset();  // no scanner off-screen: this example is about tracking
  } else {
    auto s = runtime::make_site_devices(*site);
    if (!s) {
      std::fprintf(stderr, "attract_loop: %s\n", s.error().message.c_str());
      return 1;
    }
    setup = std::move(*s);
  }
  auto devices = runtime::Devices::create(std::move(setup));
  if (!devices) return 1;

  viewer::PngSink pngs(out, {2.0, 8.0, 12.0}, now());
  std::unique_ptr<viewer::Presenter> presenter;
  if (offscreen) {
    std::filesystem::create_directories(out);
    auto p = viewer::create_offscreen_presenter(site->installation, {.sinks = {&pngs}});
    if (!p) {
      std::fprintf(stderr, "attract_loop: %s\n", p.error().message.c_str());
      return 1;
    }
    presenter = std::move(*p);
  } else {
    auto p = viewer::create_window_presenter(site->installation, {.preview = true, .title = "attract loop"});
    if (!p) {
      std::fprintf(stderr, "attract_loop: %s\n", p.error().message.c_str());
      return 1;
    }
    presenter = std::move(*p);
  }

  runtime::install_runtime_signals();
  auto ro = runtime::runtime_options(site->runtime);
  ro.watch_scene = false;
  runtime::Runtime rt(*site, **devices, *presenter, ro);
  rt.add_exhibit(std::make_unique<AttractLoop>(offscreen ? 3.0 : 20.0, offscreen ? 5.0 : 30.0));
  rt.add_exhibit(std::make_unique<runtime::DirectManipulation>());
  if (Status s = rt.load_first_scene(); !s) {
    std::fprintf(stderr, "attract_loop: %s\n", s.error().message.c_str());
    return 1;
  }
  const Time start = now();
  pngs.set_start(start);
  (*devices)->start();
  runtime::LoopOptions lo;
  lo.duration_s = offscreen ? duration_s : 0;
  if (offscreen) lo.fixed_fps = 10;
  auto r = runtime::run_loop(rt, lo, start);
  (*devices)->stop();
  if (!r) {
    std::fprintf(stderr, "attract_loop: %s\n", r.error().message.c_str());
    return 1;
  }
  std::printf("attract_loop: scene on show at the end: \"%s\" (%zu)\n", rt.scene_name().c_str(), rt.scene_index());
  for (const auto& line : rt.summary(r->wall_s)) std::printf("attract_loop: %s\n", line.c_str());
  return 0;
}
