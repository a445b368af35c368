// fogscreen demo [--out DIR] [--duration S] [--offscreen] [--fps N] [--no-hud] [--no-video]
//                [--stats FILE] [--unplug-at S] [--screenshot FILE] [--reprojection MODE]
//                [--target-fps N] [--load-points N] [--visitors 1|2] [--switch-every S] [--cluster]
// The bundled default installation with emulated devices and no configuration: an LMS200
// emulator on a pseudo-terminal (in-process thread) measures a booth and the scripted fingers of
// fog::runtime's demo script; the touch runtime reads that pty through the real driver; two
// simulated visitors (eye paths, one tracked viewer each) come up on either side, touch the
// sculpture at the same time from both sides, and one walks through the film (--visitors 1: the
// one visitor who walks up to the film, through it and looks back). With a
// display: the preview window. Without one (or --offscreen): fixed-step off-screen frames into an
// MJPG video and PNG frames. --cluster: one rank of an MPI job (docs/cluster.md): rank 0 runs the
// emulated devices, every rank draws its outputs into --out/rank-<r>.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>

#include <fmt/format.h>

#include "cluster_mode.hpp"
#include "command.hpp"
#include "fog/core/log.hpp"
#include "fog/runtime/check.hpp"
#include "fog/runtime/demo_script.hpp"
#include "fog/runtime/runtime.hpp"
#include "fog/runtime/signals.hpp"
#include "frame_sinks.hpp"

namespace fs = std::filesystem;

namespace fog::app {
namespace {

// Fixed-step frames are rendered this long after their exhibit time at the earliest, so every
// sample and touch event of that time has come through the pty and the pipeline.
constexpr double kDeviceLatencyMarginS = 0.08;
constexpr int kVideoWidthPx = 960;  // the video frame: the outputs side by side, scaled to fit

// CPU time of the whole process so far (milliseconds).
double process_cpu_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

struct DemoArgs {
  std::string out = "fogscreen-demo";
  double duration_s = 0;  // 0: off-screen one cycle (20 s), window: until closed
  bool offscreen = false;
  double fps = 25;
  bool no_hud = false;
  bool no_video = false;
  std::string stats;
  double unplug_at_s = -1;
  std::string screenshot;
  double idle_reset_s = 2.0;
  std::string reprojection;   // empty: the installation's (alternate with --stats)
  double target_fps = -1;     // < 0: the installation's runtime.target_fps
  size_t load_points = 0;     // a synthetic cloud of this many points added to every scene
  int visitors = 2;           // simulated visitors (tracked viewers): 1 or 2
  double switch_every_s = 0;  // > 0: the next scene every this many seconds
  bool cluster = false;
  std::string record_states;
  double frame_timeout_s = 0;  // > 0: instead of the site's cluster.frame_timeout_s
};

// One JSON line per second of exhibit time: frames, RSS, frame times, CPU time per frame.
class StatsWriter {
 public:
  bool open(const std::string& file) {
    out_.open(file, std::ios::trunc);
    cpu_ms_ = process_cpu_ms();
    return out_.good();
  }
  void frame(const runtime::Runtime& rt, double exhibit_s) {
    if (!out_ || exhibit_s < next_s_) return;
    const auto& fm = rt.stats().frame_ms;
    std::vector<float> recent(fm.begin() + static_cast<std::ptrdiff_t>(std::min(from_, fm.size())), fm.end());
    from_ = fm.size();
    const auto& ss = rt.stats().sample_to_swap_ms;
    std::vector<float> swaps(ss.begin() + static_cast<std::ptrdiff_t>(std::min(swap_from_, ss.size())), ss.end());
    swap_from_ = ss.size();
    // Process CPU time (all threads: the renderer's, the devices', llvmpipe's) per frame since the
    // last row: unlike wall time it does not grow when other programs load the machine.
    const double cpu = process_cpu_ms();
    const uint64_t frames = rt.stats().frames;
    const double per_frame = frames > frames_ ? (cpu - cpu_ms_) / double(frames - frames_) : 0.0;
    cpu_ms_ = cpu;
    frames_ = frames;
    out_ << fmt::format(
                R"({{"t_s": {:.2f}, "frames": {}, "rss_kb": {}, "frame_ms_p50": {:.3f}, "frame_ms_max": {:.3f}, )"
                R"("cpu_ms_per_frame": {:.3f}, "sample_to_swap_ms_p50": {:.3f}}})",
                exhibit_s, frames, runtime::rss_kb(), runtime::percentile(recent, 50), runtime::percentile(recent, 100),
                per_frame, runtime::percentile(swaps, 50))
         << std::endl;
    next_s_ += 1.0;
  }

 private:
  std::ofstream out_;
  size_t from_ = 0;
  size_t swap_from_ = 0;
  double cpu_ms_ = 0;
  uint64_t frames_ = 0;
  double next_s_ = 1.0;
};

int fail(const std::string& message) {
  log().error("demo: {}", message);
  return 1;
}

int run_demo(const DemoArgs& args) {
  const fs::path inst_path = runtime::default_installation();
  if (inst_path.empty()) return fail("no bundled default installation (build the fog_default_content target)");
  auto site = runtime::load_site_with_scenes(inst_path);
  if (!site) return fail(site.error().message);
  if (!site->touch || !site->touch->placement) {
    return fail(inst_path.string() + ": touch.placement: the demo needs the scanner's placement to script its finger");
  }
  if (args.fps <= 0 || args.fps > 240) {
    log().error("demo: --fps must be in (0, 240]");
    return 2;
  }
  runtime::install_runtime_signals();
  std::optional<ClusterRole> role;
  if (args.cluster) {
    if (!cluster_supported()) {
      log().error("demo: --cluster: this build of fogscreen has no MPI (FOG_WITH_MPI off)");
      return 2;
    }
    auto r = join_cluster(site->installation, args.record_states, args.frame_timeout_s);
    if (!r) return fail(r.error().message);
    role = std::move(*r);
  }
  const bool device_rank = !role || role->device_rank();
  const scenes::Installation& shown = role ? role->installation : site->installation;

  // The emulated scanner: the booth and the scripted finger, mapped into the scanner's frame by
  // the installation's own placement, behind a stable link (the site's touch section points at it).
  const runtime::DemoScript script = runtime::demo_script(args.visitors);
  std::unique_ptr<runtime::EmulatedScanner> scanner;
  if (device_rank) {
    auto made = runtime::EmulatedScanner::create(*site, script.strokes);
    if (!made) return fail(made.error().message);
    scanner = std::move(*made);
  }

  // Window or off-screen. The sinks outlive the presenter that feeds them.
  viewer::PngSink pngs({}, {}, now());
  std::unique_ptr<app::VideoSink> video;
  std::string why_not = "DISPLAY is not set";
  bool offscreen = args.offscreen;
  std::unique_ptr<viewer::Presenter> presenter;
  if (!offscreen && (std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY"))) {
    viewer::WindowPresenterOptions wo;
    wo.preview = true;
    wo.title = "fogscreen demo";
    auto w = viewer::create_window_presenter(shown, wo);
    if (w) {
      presenter = std::move(*w);
    } else {
      why_not = w.error().message;
    }
  }
  if (!offscreen && !presenter) {
    std::printf("demo: no display (%s): rendering off-screen instead\n", why_not.c_str());
    offscreen = true;
  }
  const double duration_s = args.duration_s > 0 ? args.duration_s : (offscreen ? runtime::kDemoCycleS : 0.0);
  // Every rank of a cluster job writes its own outputs' frames.
  const fs::path out = role ? fs::absolute(args.out) / fmt::format("rank-{}", role->rank) : fs::absolute(args.out);
  // PNG frames: over one cycle, the script's moments (visitors arriving, touching at once from
  // both sides, walking through, touching from behind); else spread over the run.
  std::vector<double> png_times{3.5, 6.2, 12.8, 17.0};
  if (duration_s != runtime::kDemoCycleS) {
    png_times.clear();
    for (int k = 0; k < 4; ++k) png_times.push_back(duration_s * (k + 0.5) / 4.0);
  }
  pngs = viewer::PngSink(out, png_times, now());
  if (offscreen) {
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) return fail("cannot create " + out.string() + ": " + ec.message());
    std::printf("demo: rendering %.1f s of exhibit time off-screen at %.0f fps into %s\n", duration_s, args.fps,
                out.string().c_str());
    std::fflush(stdout);
    viewer::OffscreenPresenterOptions po;
    po.preview_width_px = kVideoWidthPx;
    if (!args.no_video) {
      auto v =
          app::VideoSink::open(out / "fogscreen-demo.avi", args.fps, viewer::preview_canvas_size(shown, kVideoWidthPx));
      if (!v) return fail(v.error().message);
      video = std::move(*v);
      po.sinks.push_back(video.get());
    }
    po.sinks.push_back(&pngs);
    auto p = viewer::create_offscreen_presenter(shown, po);
    if (!p) return fail(p.error().message);
    presenter = std::move(*p);
    log().info("demo: {}", presenter->describe());
  }

  runtime::DeviceSetup setup;
  if (device_rank) {
    runtime::set_demo_visitors(script, setup);
    setup.touch = site->touch;
  }
  setup.frame_clock = offscreen;
  auto devices = runtime::Devices::create(std::move(setup));
  if (!devices) return fail(devices.error().message);

  auto ro = runtime::runtime_options(site->runtime);
  ro.hud = !args.no_hud;
  ro.watch_scene = false;  // the bundled scene does not change
  // --stats compares sample-to-swap with and without late re-projection in the same run.
  const std::string reprojection = !args.reprojection.empty() ? args.reprojection
                                   : !args.stats.empty()      ? "alternate"
                                                              : "";
  if (reprojection == "auto") ro.reprojection = runtime::Reprojection::kAuto;
  if (reprojection == "on") ro.reprojection = runtime::Reprojection::kOn;
  if (reprojection == "off") ro.reprojection = runtime::Reprojection::kOff;
  if (reprojection == "alternate") ro.reprojection = runtime::Reprojection::kAlternate;
  if (args.target_fps >= 0) {
    ro.target_fps = args.target_fps;
    ro.target_refresh = false;  // given: 0 is the fixed budget, not the refresh rate
  }
  log().info("demo: late re-projection {}, frame deadline {}", runtime::to_string(ro.reprojection),
             ro.target_fps > 0 ? fmt::format("{:.1f} fps", ro.target_fps) : std::string("off"));
  if (role) {
    ro.sync = role->sync;
    ro.outputs = role->outputs;
  }
  runtime::Runtime rt(*site, **devices, *presenter, ro);
  viewer::InteractionOptions io;
  io.idle_reset_s = args.idle_reset_s;
  rt.add_exhibit(std::make_unique<runtime::DemoAttributionCheck>(script));
  if (args.switch_every_s > 0) rt.add_exhibit(std::make_unique<runtime::SceneCycle>(args.switch_every_s));
  rt.add_exhibit(std::make_unique<runtime::DirectManipulation>(io));
  if (args.load_points > 0) {
    log().info("demo: adding a synthetic load of {} points to every scene", args.load_points);
    rt.add_exhibit(std::make_unique<runtime::AddModelToEveryScene>(runtime::demo_load_cloud(args.load_points)));
  }
  if (auto failed = start_exhibit(rt, role ? &*role : nullptr, "demo")) return *failed;

  // Devices start last, so the scene upload does not eat into the exhibit's first seconds.
  if (scanner) {
    if (Status s = scanner->start(); !s) return fail(s.error().message);
  }
  const Time start = now();
  pngs.set_start(start);
  (*devices)->start();
  if (scanner) {
    log().info("demo: LMS200 emulator on {}, {} simulated visitor{} at 60 Hz", scanner->emulator().pty_path(),
               script.visitors.size(), script.visitors.size() > 1 ? "s" : "");
  }

  StatsWriter stats;
  if (!args.stats.empty() && !stats.open(args.stats)) return fail("cannot write " + args.stats);
  bool unplugged = false;
  runtime::LoopOptions lo;
  lo.duration_s = duration_s;
  if (offscreen) lo.fixed_fps = args.fps;
  lo.device_margin_s = kDeviceLatencyMarginS;
  lo.before_frame = [&](Time, double exhibit_s) {
    if (!scanner) return;
    scanner->tick();  // the script repeats every cycle
    if (args.unplug_at_s >= 0 && !unplugged && exhibit_s >= args.unplug_at_s) {
      unplugged = true;
      log().info("demo: unplugging the emulated scanner for 2 s");
      scanner->emulator().unplug(2.0);
    }
  };
  lo.after_frame = [&](Time, double exhibit_s) { stats.frame(rt, exhibit_s); };
  int rc = 0;
  auto loop = runtime::run_loop(rt, lo, start);
  if (!loop) {
    log().error("demo: {}", loop.error().message);
    rc = 1;
  }
  if (!offscreen && !args.screenshot.empty() && rc == 0) {
    presenter->request_screenshot(args.screenshot);
    if (auto r = rt.frame(now()); !r) log().error("demo: {}", r.error().message);
  }
  const double wall_s = to_seconds(now() - start);
  (*devices)->stop();
  if (scanner) scanner->stop();
  if (video) (void)video->finish();
  if (role) rc = cluster_exit_status(*role, rc);
  if (rc == cluster::kExitRankLost) {
    for (const auto& line : rt.summary(wall_s)) log().info("demo: {}", line);
    exit_now_if_rank_lost(rc);
  }

  std::printf("demo: %s\n", offscreen ? "off-screen run with emulated devices" : "windowed run with emulated devices");
  for (const auto& line : rt.summary(wall_s)) std::printf("demo: %s\n", line.c_str());
  if (offscreen) {
    if (video) {
      std::printf("demo: video %s (%llu frames, MJPG, %.0f fps)\n", video->path().string().c_str(),
                  static_cast<unsigned long long>(video->frames()), args.fps);
    }
    std::printf("demo: %zu PNG frames of %s\n", pngs.written().size(),
                role ? fmt::format("rank {}'s outputs", role->rank).c_str() : "both outputs");
    std::printf("demo: wrote %s\n", out.string().c_str());
  }
  std::fflush(stdout);
  return rc;
}

}  // namespace

FOG_COMMAND(
    demo, "demo", "The bundled installation with emulated scanner and viewer (window or off-screen video)",
    [](CLI::App& sub) {
      auto a = std::make_shared<DemoArgs>();
      sub.add_option("--out", a->out, "off-screen: folder for the video and PNG frames")
          ->capture_default_str()
          ->check(writable_dir());
      sub.add_option("--duration", a->duration_s,
                     "seconds of exhibit time (default: off-screen 20, window until closed)")
          ->check(finite_range(0, 1e9));
      sub.add_flag("--offscreen", a->offscreen, "render off-screen even when a display is available");
      sub.add_option("--fps", a->fps, "off-screen: frames per second of exhibit time")
          ->capture_default_str()
          ->check(finite_range(0.001, 1000));
      sub.add_flag("--no-hud", a->no_hud, "hide the operator HUD (H toggles it in the window)");
      sub.add_flag("--no-video", a->no_video, "off-screen: write no video (PNG frames only)");
      sub.add_option("--stats", a->stats, "write a JSON line per second: frames, RSS, frame times")
          ->check(writable_file());
      sub.add_option("--unplug-at", a->unplug_at_s, "unplug the emulated scanner for 2 s at this time")
          ->check(finite_range(0, 1e9));
      sub.add_option("--screenshot", a->screenshot, "window: write the last frame to this PNG")->check(writable_file());
      sub.add_option("--reprojection", a->reprojection,
                     "late re-projection: auto, on, off, or alternate (every other frame; the default with --stats)")
          ->check(CLI::IsMember({"auto", "on", "off", "alternate"}));
      sub.add_option("--target-fps", a->target_fps,
                     "adapt the point budget to hold this frame rate (0: fixed budget; default: runtime.target_fps)")
          ->check(finite_range(0, 1000));
      sub.add_option("--load-points", a->load_points,
                     "add a synthetic cloud of this many points to every scene (frame-deadline tests)")
          ->check(CLI::Range(size_t{0}, size_t{100'000'000}));
      sub.add_option("--visitors", a->visitors,
                     "simulated visitors: 2 (one on each side, touching at once) or 1 (the single visitor)")
          ->capture_default_str()
          ->check(CLI::Range(1, 2));
      sub.add_option("--switch-every", a->switch_every_s, "switch to the next scene every this many seconds")
          ->check(finite_range(0, 86400));
      sub.add_flag("--cluster", a->cluster,
                   "be one rank of an MPI job (mpirun -np N fogscreen demo --cluster): rank 0 runs the emulated "
                   "devices, every rank draws its outputs into --out/rank-<r>; exits 75 when a rank is lost");
      sub.add_option("--frame-timeout", a->frame_timeout_s,
                     "with --cluster: seconds a rank may keep the others waiting before it counts as lost "
                     "(default: the site's cluster.frame_timeout_s, 1.5)")
          ->check(finite_range(0.05, 3600));
      sub.add_option("--record-states", a->record_states,
                     "with --cluster: write every frame state rank 0 broadcasts to this file")
          ->check(writable_file());
      sub.add_option("--idle-reset", a->idle_reset_s, "seconds without input before the model eases back")
          ->capture_default_str()
          ->check(finite_range(0, 86400));
      return [a] { return run_demo(*a); };
    });

}  // namespace fog::app
