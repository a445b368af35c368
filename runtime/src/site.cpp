#include "fog/runtime/site.hpp"

namespace fs = std::filesystem;

namespace fog::runtime {

void parse_runtime_section(JsonObject& s, RuntimeConfig& out) {
  s.get("idle_reset_s", out.idle_reset_s, false, 0.0, 86400.0);
  s.get("hud", out.hud);
  s.get("watch_scene", out.watch_scene);
  s.get("watch_interval_s", out.watch_interval_s, false, 0.05, 3600.0);
  std::string log_file;
  if (s.get("log_file", log_file)) out.log_file = log_file;
  s.get("status_interval_s", out.status_interval_s, false, 0.0, 86400.0);
  s.get("device_retry_s", out.device_retry_s, false, 0.1, 3600.0);
  s.get("scene_load_timeout_s", out.scene_load_timeout_s, false, 1.0, 86400.0);
  s.get_enum("reprojection", out.reprojection, {"auto", "on", "off"});
  if (const Json* fps = s.has("target_fps") ? s.raw("target_fps") : nullptr; fps && fps->is_string()) {
    std::string mode = "refresh";
    s.get_enum("target_fps", mode, {"refresh", "off"});
    out.target_refresh = mode == "refresh";
    out.target_fps = 0;
  } else if (fps) {
    if (s.get("target_fps", out.target_fps, false, 0.0, 1000.0)) out.target_refresh = false;
  }
  s.finish();
}

Result<Site> load_site(const fs::path& file) {
  // Which optional sections are present decides which parsers run (a parser sees an absent
  // section as an empty object, and touch would then ask for a placement).
  auto json = read_json_file(file);
  if (!json) return json.error();
  const bool has_touch = json->is_object() && json->contains("touch");
  const bool has_tracking = json->is_object() && json->contains("tracking");
  Site site;
  touch::TouchConfig touch_config;
  tracking::TrackingConfig tracking_config;
  std::vector<scenes::SectionParser> parsers;
  if (has_touch) parsers.push_back({"touch", [&](JsonObject& s) { touch::parse_touch_section(s, touch_config); }});
  if (has_tracking) {
    parsers.push_back({"tracking", [&](JsonObject& s) { tracking::parse_tracking_section(s, tracking_config); }});
  }
  parsers.push_back({"runtime", [&](JsonObject& s) { parse_runtime_section(s, site.runtime); }});
  auto inst = scenes::load_installation(file, parsers);
  if (!inst) return inst.error();
  site.installation = std::move(*inst);
  const std::string name = file.string();
  if (!site.runtime.log_file.empty()) site.runtime.log_file = site.installation.resolve(site.runtime.log_file);
  if (has_touch) {
    touch_config.pipeline.film_size_m = {site.installation.screen_width_m, site.installation.screen_height_m};
    auto resolve = [&](fs::path& p) {
      if (!p.empty()) p = site.installation.resolve(p);
    };
    resolve(touch_config.calibration_file);
    resolve(touch_config.record_file);
    resolve(touch_config.debug_view.snapshot_dir);
    if (Status s = touch::validate_lms200_options(touch_config.scanner); !s) {
      return Error(name + ": touch.scanner: " + s.error().message);
    }
    site.touch = std::move(touch_config);
  }
  if (has_tracking) site.tracking = std::move(tracking_config);
  return site;
}

}  // namespace fog::runtime
