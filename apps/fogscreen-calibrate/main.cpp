// fogscreen-calibrate: touch, tracker, projector corner-pin and camera calibration, in a window or
// headless. Each sub-command lives in its own file (commands.hpp).
#include <exception>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "fog/core/log.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fogscreen-calibrate: touch, tracker, projector and camera calibration for a FogScreen installation"};
  app.require_subcommand(1);
  std::string log_level = "warn";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  std::map<std::string, fog::calibrate::Runner> runners;
  runners["touch"] = fog::calibrate::add_touch_command(app);
  runners["tracker"] = fog::calibrate::add_tracker_command(app);
  runners["projector"] = fog::calibrate::add_projector_command(app);
  runners["camera"] = fog::calibrate::add_camera_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  fog::LogOptions log;
  log.level = log_level;
  fog::init_logging(log);
  try {
    for (auto* sub : app.get_subcommands()) return runners.at(sub->get_name())();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fogscreen-calibrate: %s\n", e.what());
    return fog::calibrate::kExitFailed;
  }
  return fog::calibrate::kExitUsage;
}
