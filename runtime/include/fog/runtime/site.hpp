// The site: an installation file read once, with every section the live runtime needs (screen,
// viewer, outputs, scenes, tracking, touch, runtime) validated in one pass and every relative path
// resolved against the file's folder. `run`, `demo`, `render`, `touch`, `track`, `check` and the
// calibration tools all read an installation through load_site(), so a section one of them accepts
// the others accept; the commands that show scenes read it with check.hpp's
// load_site_with_scenes(), which also checks every scene file.
// Library fog::site: the config readers only (no GL, OpenCV or reconstruction), so that the touch
// and tracking tools start light; the rest of fog/runtime/ is fog::runtime.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fog/core/config.hpp"
#include "fog/core/result.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/touch/touch_config.hpp"
#include "fog/tracking/tracking_config.hpp"

namespace fog::runtime {

// The installation's `runtime` section (docs/runtime.md).
struct RuntimeConfig {
  double idle_reset_s = 60;             // no touch or key for this long: models ease back; 0 = never
  bool hud = false;                     // HUD shown at start (H toggles)
  bool watch_scene = true;              // reload the scene when its file or a model file changes
  double watch_interval_s = 1.0;        // how often those files are looked at
  std::filesystem::path log_file;       // rotating log file (resolved against the installation's folder)
  double status_interval_s = 10.0;      // a status line in the log this often; 0 = never
  double device_retry_s = 2.0;          // a head tracker that cannot start is retried this often
  double scene_load_timeout_s = 120.0;  // a scene load running longer is abandoned (logged)
  std::string reprojection = "auto";    // late re-projection: "auto", "on", "off" (docs/runtime.md)
  double target_fps = 0;                // frame-deadline point budget at this rate; 0 = see target_refresh
  bool target_refresh = true;           // "target_fps": "refresh" (the default): the outputs' monitor
                                        // refresh rate where they have one; "off" or 0: fixed budget
};
void parse_runtime_section(JsonObject& section, RuntimeConfig& out);

// One film's touch scanner (its film's `films[].touch` section, docs/files.md), paths resolved and
// pipeline.film_size_m set to that film's size.
struct FilmTouch {
  size_t film = 0;      // index into Installation::films
  std::string section;  // the top-level section it was read from ("touch", "touch_side")
  touch::TouchConfig config;
};

struct Site {
  scenes::Installation installation;
  // The scanner single-film code uses: the `touch` section's (whichever film names it), else the
  // first film's that has one; nullopt: no film has a scanner. Its film is touch_film.
  std::optional<touch::TouchConfig> touch;
  size_t touch_film = 0;
  // Every film's scanner, by film index (`touch` among them): several films, one LMS200 each.
  std::vector<FilmTouch> film_touch;
  std::optional<tracking::TrackingConfig> tracking;  // absent section = none; source "none" = no tracker
  bool has_tracker() const { return tracking && tracking->source != "none"; }
  RuntimeConfig runtime;
  // The folder relative paths of the file are resolved against.
  std::filesystem::path folder() const { return installation.file.parent_path(); }
};

// Reads and validates the whole installation (every problem of the file reported at once, each
// naming the file and the field). Thread-safe (reads files only). `fogscreen check` (check.hpp)
// goes further: models loaded, calibration against the devices, ports, hosts, monitors.
Result<Site> load_site(const std::filesystem::path& installation_file);

// The bundled default installation of the build tree, else of the install prefix; empty if neither.
using scenes::default_installation;

}  // namespace fog::runtime
