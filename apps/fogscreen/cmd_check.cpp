// fogscreen check INSTALLATION [--json] [--strict] [--no-devices]: everything `run` would validate
// about a site, every problem at once (runtime/check.hpp), one line each; exit 0 only when the site
// would start cleanly (warnings are printed but pass unless --strict).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "command.hpp"
#include "fog/runtime/check.hpp"
#include "fog/viewer/monitors.hpp"

namespace fog::app {
namespace {

struct CheckArgs {
  std::string installation;
  bool json = false;
  bool strict = false;
  bool no_devices = false;
};

int run_check(const CheckArgs& a) {
  runtime::CheckOptions options;
  options.devices = !a.no_devices;
  // Monitors are looked at only where a display is (on the exhibit's machine, not in CI).
  if (std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY")) options.list_monitors = viewer::list_monitors;
  const auto report = runtime::check_site(a.installation, options);
  const bool ok = report.clean(a.strict);
  if (a.json) {
    std::printf("%s\n", runtime::report_json(report, a.strict).c_str());
    return ok ? 0 : 1;
  }
  for (const auto& p : report.problems) std::printf("%s\n", runtime::format_problem(p).c_str());
  auto count = [](size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  std::printf(
      "check: %s: %s, %s (%s, %s checked): %s\n", a.installation.c_str(),
      count(report.errors(), "error", "errors").c_str(), count(report.warnings(), "warning", "warnings").c_str(),
      count(report.scenes_checked, "scene", "scenes").c_str(), count(report.models_checked, "model", "models").c_str(),
      ok                ? "the site would start cleanly"
      : report.errors() ? "the site would not start cleanly"
                        : "warnings fail with --strict");
  return ok ? 0 : 1;
}

}  // namespace

FOG_COMMAND(check, "check", "Check an installation as `run` would: every section, scene, model, calibration, device",
            [](CLI::App& sub) {
              auto a = std::make_shared<CheckArgs>();
              sub.add_option("installation", a->installation, "installation file")->required();
              sub.add_flag("--json", a->json, "one JSON object with every problem instead of lines");
              sub.add_flag("--strict", a->strict, "warnings fail too (exit code 1)");
              sub.add_flag("--no-devices", a->no_devices,
                           "skip the scanner port, uinput, TUIO and tracker addresses (checking on another machine)");
              return [a] { return run_check(*a); };
            });

}  // namespace fog::app
