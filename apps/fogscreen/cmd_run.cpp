// fogscreen run INSTALLATION [--preview] [--duration S] [--screenshot FILE] [--hud]
//               [--offscreen --out DIR --fps N] [--cluster] [--record-states FILE] [--replay-states FILE]
// The live exhibit: one full-screen window per output on its configured monitor (or one preview
// window tiling every output), the head tracker and the touch scanner of the installation, view
// planning, touch and keyboard interaction, the operator HUD. Runs until Esc, a closed window,
// SIGINT/SIGTERM or --duration; SIGHUP (or a changed scene file) reloads the scene. --offscreen:
// fixed-step frames, PNGs of every output each second. --cluster: this process is one rank of an
// MPI job (docs/cluster.md); it exits 75 when another rank is lost.
#include <spdlog/spdlog.h>

#include <fmt/format.h>

#include "cluster_mode.hpp"
#include "command.hpp"
#include "fog/core/log.hpp"
#include "fog/runtime/check.hpp"
#include "fog/runtime/demo_script.hpp"
#include "fog/runtime/runtime.hpp"
#include "fog/runtime/signals.hpp"

namespace fs = std::filesystem;

namespace fog::app {
namespace {

struct RunArgs {
  std::string installation;
  bool preview = false;
  double duration_s = 0;
  std::string screenshot;
  bool hud = false;
  size_t point_budget = viewer::RendererOptions{}.point_budget_per_view;
  bool offscreen = false;
  std::string out = "fogscreen-run";
  double fps = 10;
  bool cluster = false;
  std::string record_states;
  double frame_timeout_s = 0;  // > 0: instead of the site's cluster.frame_timeout_s
  std::string replay_states;
  double switch_every_s = 0;
};

// Off-screen frames are drawn this long after their time, so every device sample of that time
// has come in (as the demo does).
constexpr double kDeviceMarginS = 0.08;

int run_live(const RunArgs& args) {
  auto site = runtime::load_site_with_scenes(args.installation);
  if (!site) {
    log().error("{}", site.error().message);
    return 1;
  }
  const auto& inst = site->installation;
  if (!site->runtime.log_file.empty()) {
    // Keep the level chosen with --log-level; add the rotating file.
    const auto level = spdlog::level::to_string_view(log().level());
    init_logging({.level = std::string(level.data(), level.size()), .file = site->runtime.log_file});
    log().info("run: logging to {}", site->runtime.log_file.string());
  }
  runtime::install_runtime_signals();
  // Calibration files made for other devices (another scanner, film size, camera) still load, but
  // the operator must know: one warning each, naming the file and what to re-run.
  for (const auto& w : runtime::calibration_warnings(*site)) log().warn("{}", w);

  // A cluster rank (or a replay) draws its own outputs; only rank 0 opens the devices.
  std::optional<ClusterRole> role;
  if (args.cluster && !cluster_supported()) {
    log().error(
        "run: --cluster: this build of fogscreen has no MPI (FOG_WITH_MPI off; install libopenmpi-dev "
        "openmpi-bin and rebuild)");
    return 2;
  }
  if (args.cluster || !args.replay_states.empty()) {
    auto r = args.cluster ? join_cluster(inst, args.record_states, args.frame_timeout_s)
                          : replay_cluster(inst, args.replay_states);
    if (!r) {
      log().error("run: {}", r.error().message);
      return 1;
    }
    role = std::move(*r);
  }
  const scenes::Installation& shown = role ? role->installation : inst;
  const bool device_rank = !role || role->device_rank();

  runtime::DeviceSetup setup;
  if (device_rank) {
    auto made = runtime::make_site_devices(*site);
    if (!made) {
      log().error("{}", made.error().message);
      return 1;
    }
    setup = std::move(*made);
  }
  setup.frame_clock = args.offscreen;
  auto devices = runtime::Devices::create(std::move(setup));
  if (!devices) {
    log().error("{}: {}", inst.file.string(), devices.error().message);
    return 1;
  }

  // Off-screen: a PNG of every output (and the preview) each second of exhibit time.
  // Every rank of a cluster job writes its own outputs' frames (--out/rank-<r>).
  const fs::path out =
      role && args.cluster ? fs::absolute(args.out) / fmt::format("rank-{}", role->rank) : fs::absolute(args.out);
  std::vector<double> png_times;
  if (args.offscreen) {
    const double span = args.duration_s > 0 ? args.duration_s : 600;
    for (double t = 0.5; t < span; t += 1.0) png_times.push_back(t);
  }
  viewer::PngSink pngs(out, png_times, now());
  std::unique_ptr<viewer::Presenter> presenter;
  if (args.offscreen) {
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) {
      log().error("run: cannot create {}: {}", out.string(), ec.message());
      return 1;
    }
    viewer::OffscreenPresenterOptions po;
    po.renderer.point_budget_per_view = args.point_budget;
    po.sinks.push_back(&pngs);
    auto p = viewer::create_offscreen_presenter(shown, po);
    if (!p) {
      log().error("run: {}", p.error().message);
      return 1;
    }
    presenter = std::move(*p);
  } else {
    viewer::WindowPresenterOptions wo;
    wo.preview = args.preview;
    wo.title = inst.name.empty() ? "fogscreen" : inst.name;
    wo.renderer.point_budget_per_view = args.point_budget;
    auto p = viewer::create_window_presenter(shown, wo);
    if (!p) {
      log().error(
          "run: cannot open the output windows: {} (without a display use --offscreen, `fogscreen render` or "
          "`fogscreen demo --offscreen`)",
          p.error().message);
      return 1;
    }
    presenter = std::move(*p);
  }
  log().info("run: {} for {} outputs", presenter->describe(), shown.outputs.size());

  auto ro = runtime::runtime_options(site->runtime);
  ro.hud = args.hud || site->runtime.hud;
  if (role) {
    ro.sync = role->sync;
    ro.outputs = role->outputs;
  }
  runtime::Runtime rt(*site, **devices, *presenter, ro);
  viewer::InteractionOptions io;
  io.idle_reset_s = site->runtime.idle_reset_s;
  rt.add_exhibit(std::make_unique<runtime::DirectManipulation>(io));
  if (args.switch_every_s > 0) rt.add_exhibit(std::make_unique<runtime::SceneCycle>(args.switch_every_s));
  if (auto failed = start_exhibit(rt, role ? &*role : nullptr, "run")) return *failed;
  (*devices)->start();

  int rc = 0;
  const Time start = now();
  pngs.set_start(start);
  if (args.offscreen) {
    runtime::LoopOptions lo;
    // A replay runs until its recording ends (the last state says quit).
    lo.duration_s = args.duration_s > 0 ? args.duration_s : (role && !args.replay_states.empty() ? 1e7 : 60);
    lo.fixed_fps = args.fps;
    lo.device_margin_s = kDeviceMarginS;
    if (auto loop = runtime::run_loop(rt, lo, start); !loop) {
      log().error("run: {}", loop.error().message);
      rc = 1;
    }
  } else {
    while (true) {
      const Time t = now();
      if (args.duration_s > 0 && to_seconds(t - start) >= args.duration_s) break;
      auto r = rt.frame(t);
      if (!r) {
        log().error("run: {}", r.error().message);
        rc = 1;
        break;
      }
      if (!*r) break;
    }
  }
  if (!args.screenshot.empty() && rc == 0 && !role) {
    // Also on SIGTERM: a stop request ends the loop, the screenshot frame is drawn regardless.
    presenter->request_screenshot(args.screenshot);
    const bool stopping = runtime::stop_requested();
    if (stopping) runtime::clear_stop_request();
    if (auto r = rt.frame(now()); !r) {
      log().error("run: {}", r.error().message);
      rc = 1;
    }
    if (stopping) runtime::request_stop();
  }
  const double wall_s = to_seconds(now() - start);
  log().info("run: stopping{}", runtime::stop_requested() ? " (signal)" : "");
  (*devices)->stop();
  for (const auto& line : rt.summary(wall_s)) log().info("run: {}", line);
  if (args.offscreen) log().info("run: {} PNG frames in {}", pngs.written().size(), out.string());
  if (role) {
    rc = cluster_exit_status(*role, rc);
    exit_now_if_rank_lost(rc);
  }
  return rc;
}

}  // namespace

FOG_COMMAND(run, "run", "Run an installation live: output windows, head tracking, touch, HUD", [](CLI::App& sub) {
  auto a = std::make_shared<RunArgs>();
  sub.add_option("installation", a->installation, "installation file")->required();
  sub.add_flag("--preview", a->preview, "one preview window tiling every output instead of full-screen windows");
  sub.add_option("--duration", a->duration_s, "stop after this many seconds (0 = until Esc or SIGTERM)")
      ->check(finite_range(0, 1e9));
  sub.add_option("--screenshot", a->screenshot, "on exit, write the (first) window's last frame to this PNG")
      ->check(writable_file());
  sub.add_flag("--hud", a->hud, "show the operator HUD at start (H toggles it)");
  sub.add_option("--point-budget", a->point_budget, "points drawn per view for level-of-detail clouds")
      ->capture_default_str();
  sub.add_flag("--offscreen", a->offscreen,
               "render off-screen (OSMesa) in fixed steps; PNGs of every output each second go to --out");
  sub.add_option("--out", a->out, "with --offscreen: folder for the PNG frames")
      ->capture_default_str()
      ->check(writable_dir());
  sub.add_option("--fps", a->fps, "with --offscreen: frames per second of exhibit time")
      ->capture_default_str()
      ->check(finite_range(0.001, 1000));
  sub.add_option("--switch-every", a->switch_every_s,
                 "switch to the next scene every this many seconds (an unattended scene rotation)")
      ->check(finite_range(0, 86400));
  sub.add_flag("--cluster", a->cluster,
               "be one rank of an MPI job (mpirun -np N fogscreen run SITE --cluster; docs/cluster.md): rank 0 "
               "owns the devices, every rank draws its outputs; exits 75 when a rank is lost");
  sub.add_option("--frame-timeout", a->frame_timeout_s,
                 "with --cluster: seconds a rank may keep the others waiting before it counts as lost "
                 "(default: the site's cluster.frame_timeout_s, 1.5)")
      ->check(finite_range(0.05, 3600));
  auto* record = sub.add_option("--record-states", a->record_states,
                                "with --cluster: write every frame state rank 0 broadcasts to this file")
                     ->check(writable_file());
  sub.add_option("--replay-states", a->replay_states,
                 "draw every output, in one process, from a --record-states file (no devices)")
      ->check(CLI::ExistingFile)
      ->excludes("--cluster")
      ->excludes(record);
  return [a] { return run_live(*a); };
});

}  // namespace fog::app
