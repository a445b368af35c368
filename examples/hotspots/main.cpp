// Hotspots: touching a marked region of a model shows its caption on the side that touched, at the
// point that was touched, for a few seconds; the rest of the exhibit behaves as `fogscreen run`
// (turn, pinch, scale). The regions are boxes in fractions of a model's bounds, so they follow the
// model when it is turned or scaled.
//
//   fog_example_hotspots [--installation FILE] [--offscreen DIR] [--duration S]
//
// Off-screen (--offscreen, or no display) it runs a scripted visit with the emulated LMS200 of the
// bundled demo: a visitor in front touches the sculpture's top, walks through the film and touches
// its base from the back; PNGs of both outputs go to DIR at 5.5 s and 9.5 s.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fog/core/log.hpp"
#include "fog/runtime/demo_script.hpp"
#include "fog/runtime/runtime.hpp"
#include "fog/runtime/signals.hpp"
#include "fog/tracking/simulated.hpp"

using namespace fog;

namespace {

struct Hotspot {
  std::string model;             // model name in the scene (file stem unless the scene names it)
  Eigen::Vector3d min_f, max_f;  // the region as fractions 0..1 of the model's bounds
  std::string caption;
};

class Hotspots final : public runtime::Exhibit {
 public:
  explicit Hotspots(std::vector<Hotspot> spots) : spots_(std::move(spots)) {}

  bool on_touch(runtime::ExhibitContext& c, const runtime::ExhibitTouch& t) override {
    if (t.phase != viewer::TouchPhase::kDown || !t.model) return false;
    const auto b = c.model_bounds(*t.model);
    for (const auto& s : spots_) {
      if (c.model_name(*t.model) != s.model) continue;
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        const double extent = b.max[a] - b.min[a];
        const double f = extent > 0 ? (t.hit_model[a] - b.min[a]) / extent : 0.5;
        inside = inside && f >= s.min_f[a] - 1e-6 && f <= s.max_f[a] + 1e-6;
      }
      if (!inside) continue;
      // Only the viewer who touched sees it: their side's view, above the touched point.
      c.show_text_at(t.hit_m, s.caption, t.side, 3.0, "hotspot");
      c.note("hotspot \"" + s.caption + "\" from the " + to_string(t.side));
      return false;  // the touch still turns the model
    }
    return false;
  }

 private:
  std::vector<Hotspot> spots_;
};

struct Args {
  std::string installation;
  std::string offscreen;
  double duration_s = 10.0;
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hotspots: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--installation") {
      a.installation = value();
    } else if (arg == "--offscreen") {
      a.offscreen = value();
    } else if (arg == "--duration") {
      a.duration_s = std::atof(value().c_str());
    } else {
      std::fprintf(stderr, "usage: %s [--installation FILE] [--offscreen DIR] [--duration S]\n", argv[0]);
      return 2;
    }
  }
  init_logging({.level = "info"});
  const auto file = a.installation.empty() ? runtime::default_installation() : std::filesystem::path(a.installation);
  auto site = runtime::load_site(file);
  if (!site) {
    std::fprintf(stderr, "hotspots: %s\n", site.error().message.c_str());
    return 1;
  }
  const bool offscreen = !a.offscreen.empty() || !std::getenv("DISPLAY");
  const std::filesystem::path out = a.offscreen.empty() ? "hotspots-out" : a.offscreen;

  // The scripted visit (the scanner answers after about 1 s and learns the empty booth for 2 s): a
  // finger on the sculpture's top from the front at 4 s, on its base from the back at 8 s; the
  // visitor stands in front, then walks through the film at 5.5-6.5 s.
  std::unique_ptr<runtime::EmulatedScanner> scanner;
  runtime::DeviceSetup setup;
  if (offscreen) {
    auto s = runtime::EmulatedScanner::create(
        *site, {{{4.0, 0.0, 0.22}, {4.3, 0.0, 0.22}}, {{8.0, 0.0, -0.12}, {8.3, 0.0, -0.12}}});
    if (!s) {
      std::fprintf(stderr, "hotspots: %s\n", s.error().message.c_str());
      return 1;
    }
    scanner = std::move(*s);
    EyePath visitor({{0.0, {0.0, 0.1, 1.8}}, {5.5, {0.0, 0.1, 1.8}}, {6.5, {0.0, 0.1, -1.8}}, {60.0, {0.0, 0.1, -1.8}}},
                    EyePath::Interpolation::kLinear, false);
    setup.head_source = tracking::make_path_source(std::move(visitor), {.rate_hz = 60, .loop = false}, "visitor");
    setup.frame_clock = true;
  } else {
    auto s = runtime::make_site_devices(*site);
    if (!s) {
      std::fprintf(stderr, "hotspots: %s\n", s.error().message.c_str());
      return 1;
    }
    setup = std::move(*s);
  }
  setup.touch = site->touch;
  auto devices = runtime::Devices::create(std::move(setup));
  if (!devices) return 1;

  viewer::PngSink pngs(out, {5.5, 9.5}, now());
  std::unique_ptr<viewer::Presenter> presenter;
  if (offscreen) {
    std::filesystem::create_directories(out);
    auto p = viewer::create_offscreen_presenter(site->installation, {.sinks = {&pngs}});
    if (!p) {
      std::fprintf(stderr, "hotspots: %s\n", p.error().message.c_str());
      return 1;
    }
    presenter = std::move(*p);
  } else {
    auto p = viewer::create_window_presenter(site->installation, {.preview = true, .title = "hotspots"});
    if (!p) {
      std::fprintf(stderr, "hotspots: %s\n", p.error().message.c_str());
      return 1;
    }
    presenter = std::move(*p);
  }

  runtime::install_runtime_signals();
  runtime::Runtime rt(*site, **devices, *presenter, runtime::runtime_options(site->runtime));
  rt.add_exhibit(std::make_unique<Hotspots>(std::vector<Hotspot>{
      {"sculpture", {0, 0.6, 0}, {1, 1, 1}, "the crown"},
      {"sculpture", {0, 0, 0}, {1, 0.4, 1}, "the plinth"},
  }));
  rt.add_exhibit(std::make_unique<runtime::DirectManipulation>());
  if (Status s = rt.load_first_scene(); !s) {
    std::fprintf(stderr, "hotspots: %s\n", s.error().message.c_str());
    return 1;
  }
  if (scanner && !scanner->start().ok()) return 1;
  const Time start = now();
  pngs.set_start(start);
  (*devices)->start();
  runtime::LoopOptions lo;
  lo.duration_s = offscreen ? a.duration_s : 0;
  if (offscreen) lo.fixed_fps = 10;
  auto r = runtime::run_loop(rt, lo, start);
  (*devices)->stop();
  if (!r) {
    std::fprintf(stderr, "hotspots: %s\n", r.error().message.c_str());
    return 1;
  }
  for (const auto& line : rt.summary(r->wall_s)) std::printf("hotspots: %s\n", line.c_str());
  if (offscreen) std::printf("hotspots: wrote %zu PNGs to %s\n", pngs.written().size(), out.string().c_str());
  return 0;
}
