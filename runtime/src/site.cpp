#include "fog/runtime/site.hpp"

#include <algorithm>
#include <map>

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

namespace {

// The top-level sections the file's films name as their touch scanners (`touch` when present,
// and every films[].touch naming an object), read before the one validating pass so that each gets
// the touch parser in it. Which film has which is the installation's to say (films[].touch_section).
std::vector<std::string> touch_sections(const Json& root) {
  std::vector<std::string> out;
  if (!root.is_object()) return out;
  if (root.contains("touch")) out.push_back("touch");
  const auto films = root.find("films");
  if (films == root.end() || !films->is_array()) return out;
  for (const auto& f : *films) {
    const auto t = f.is_object() ? f.find("touch") : f.end();
    if (t == f.end() || !t->is_string()) continue;
    const std::string key = t->get<std::string>();
    const auto section = root.find(key);
    if (section == root.end() || !section->is_object() || scenes::is_reserved_installation_key(key)) continue;
    if (std::find(out.begin(), out.end(), key) == out.end()) out.push_back(key);
  }
  return out;
}

// The `touch` section when the first film names another one and no film names it: it would be
// nobody's scanner. Empty: none.
std::string orphan_touch_problem(const Json& root) {
  if (!root.is_object() || !root.contains("touch")) return {};
  const auto films = root.find("films");
  if (films == root.end() || !films->is_array() || films->empty()) return {};
  std::string first;
  for (size_t i = 0; i < films->size(); ++i) {
    const Json& f = (*films)[i];
    const auto t = f.is_object() ? f.find("touch") : f.end();
    if (t == f.end() || !t->is_string()) continue;
    if (t->get<std::string>() == "touch") return {};
    if (i == 0) first = t->get<std::string>();
  }
  if (first.empty()) return {};  // the first film's by default
  return "no film uses this section: films[0] names \"" + first +
         "\" (give it to a film with \"touch\": \"touch\", or remove it)";
}

}  // namespace

Result<Site> load_site(const fs::path& file) {
  // Which optional sections are present decides which parsers run (a parser sees an absent
  // section as an empty object, and touch would then ask for a placement).
  auto json = read_json_file(file);
  if (!json) return json.error();
  const bool has_tracking = json->is_object() && json->contains("tracking");
  Site site;
  // One touch parser per film's section, in the same pass as the rest (std::map: stable addresses).
  std::map<std::string, touch::TouchConfig> touch_configs;
  const std::string orphan = orphan_touch_problem(*json);
  tracking::TrackingConfig tracking_config;
  std::vector<scenes::SectionParser> parsers;
  for (const auto& key : touch_sections(*json)) {
    touch::TouchConfig& config = touch_configs[key];
    parsers.push_back({key, [&config, &orphan, key](JsonObject& s) {
                         touch::parse_touch_section(s, config);
                         if (key == "touch" && !orphan.empty()) s.diagnostics().error("touch", orphan);
                       }});
  }
  if (has_tracking) {
    parsers.push_back({"tracking", [&](JsonObject& s) { tracking::parse_tracking_section(s, tracking_config); }});
  }
  parsers.push_back({"runtime", [&](JsonObject& s) { parse_runtime_section(s, site.runtime); }});
  auto inst = scenes::load_installation(file, parsers);
  if (!inst) return inst.error();
  site.installation = std::move(*inst);
  const std::string name = file.string();
  if (!site.runtime.log_file.empty()) site.runtime.log_file = site.installation.resolve(site.runtime.log_file);
  auto resolve = [&](fs::path& p) {
    if (!p.empty()) p = site.installation.resolve(p);
  };
  std::string problems;
  const auto& films = site.installation.films;
  for (size_t i = 0; i < films.size(); ++i) {
    const auto config = touch_configs.find(films[i].touch_section);
    if (films[i].touch_section.empty() || config == touch_configs.end()) continue;
    FilmTouch ft{i, films[i].touch_section, config->second};
    ft.config.pipeline.film_size_m = {films[i].width_m, films[i].height_m};
    resolve(ft.config.calibration_file);
    resolve(ft.config.record_file);
    resolve(ft.config.debug_view.snapshot_dir);
    if (Status s = touch::validate_lms200_options(ft.config.scanner); !s) {
      problems += (problems.empty() ? "" : "\n") + name + ": " + ft.section + ".scanner: " + s.error().message;
    }
    site.film_touch.push_back(std::move(ft));
  }
  if (!problems.empty()) return Error(problems);
  // Single-film code's scanner: the `touch` section's, else the first film's.
  for (const auto& ft : site.film_touch) {
    if (ft.section == "touch" || !site.touch) {
      site.touch = ft.config;
      site.touch_film = ft.film;
    }
    if (ft.section == "touch") break;
  }
  if (has_tracking) site.tracking = std::move(tracking_config);
  return site;
}

}  // namespace fog::runtime
