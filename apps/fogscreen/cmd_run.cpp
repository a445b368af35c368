// fogscreen run INSTALLATION [--preview] [--duration S] [--screenshot FILE] [--hud]
// The live exhibit: one full-screen window per output on its configured monitor (or one preview
// window tiling every output), the head tracker and the touch scanner of the installation, view
// planning, touch and keyboard interaction, the operator HUD. Runs until Esc, a closed window,
// SIGINT/SIGTERM or --duration; SIGHUP (or a changed scene file) reloads the scene.
#include <spdlog/spdlog.h>

#include "command.hpp"
#include "fog/core/log.hpp"
#include "fog/runtime/check.hpp"
#include "fog/runtime/runtime.hpp"
#include "fog/runtime/signals.hpp"

namespace fog::app {
namespace {

struct RunArgs {
  std::string installation;
  bool preview = false;
  double duration_s = 0;
  std::string screenshot;
  bool hud = false;
  size_t point_budget = viewer::RendererOptions{}.point_budget_per_view;
};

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

  auto setup = runtime::make_site_devices(*site);
  if (!setup) {
    log().error("{}", setup.error().message);
    return 1;
  }
  auto devices = runtime::Devices::create(std::move(*setup));
  if (!devices) {
    log().error("{}: {}", inst.file.string(), devices.error().message);
    return 1;
  }

  viewer::WindowPresenterOptions wo;
  wo.preview = args.preview;
  wo.title = inst.name.empty() ? "fogscreen" : inst.name;
  wo.renderer.point_budget_per_view = args.point_budget;
  auto presenter = viewer::create_window_presenter(inst, wo);
  if (!presenter) {
    log().error(
        "run: cannot open the output windows: {} (without a display use `fogscreen render` or "
        "`fogscreen demo --offscreen`)",
        presenter.error().message);
    return 1;
  }
  log().info("run: {} for {} outputs", (*presenter)->describe(), inst.outputs.size());

  auto ro = runtime::runtime_options(site->runtime);
  ro.hud = args.hud || site->runtime.hud;
  runtime::Runtime rt(*site, **devices, **presenter, ro);
  viewer::InteractionOptions io;
  io.idle_reset_s = site->runtime.idle_reset_s;
  rt.add_exhibit(std::make_unique<runtime::DirectManipulation>(io));
  if (Status s = rt.load_first_scene(); !s) {
    log().error("{}", s.error().message);
    return 1;
  }
  (*devices)->start();

  int rc = 0;
  const Time start = now();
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
  if (!args.screenshot.empty() && rc == 0) {
    // Also on SIGTERM: a stop request ends the loop, the screenshot frame is drawn regardless.
    (*presenter)->request_screenshot(args.screenshot);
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
  return [a] { return run_live(*a); };
});

}  // namespace fog::app
