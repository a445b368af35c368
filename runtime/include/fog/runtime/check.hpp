// `fogscreen check`: everything `run` would validate about a site, reported at once — the
// installation and its sections, every scene of `scene` and `scenes[]` and every model they name
// (loaded with the real loaders), the calibration files against the devices they were made for,
// the scanner's port, uinput, the TUIO and tracker addresses, and the monitors outputs name.
// The device-free part (check_scene_files) is also what load_site_with_scenes() runs for `run`,
// `render` and `demo`, so render refuses what run refuses.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/scenes/model.hpp"
#include "fog/scenes/scene.hpp"

namespace fog::runtime {

struct Site;

enum class Severity {
  kError,    // the site would not start cleanly (a command refuses it, or a device would be down)
  kWarning,  // it starts, but the operator should know (a texture left out, a stale calibration)
};
const char* to_string(Severity severity);  // "error" / "warning"

struct Problem {
  Severity severity = Severity::kError;
  std::string file;   // the file the problem is in, as the installation names it (resolved path)
  std::string field;  // JSON path ("touch.scanner.fov_deg", "scenes[1]"), "line:col", or "" (whole file)
  std::string message;
};
// "file: field: message" (errors), "file: field: warning: message" (warnings); no field: "file: message".
std::string format_problem(const Problem& problem);
// Splits a library error (one or more lines "file: field: message") into problems; a line that
// names no file gets `default_file`.
std::vector<Problem> problems_from_error(const std::string& message, const std::string& default_file,
                                         Severity severity = Severity::kError);

struct CheckOptions {
  bool load_models = true;  // load every model file with the real loaders (bounded by their limits);
                            // false: only that each exists. Data sets are validated, not rebuilt.
  bool devices = true;      // scanner port or USB adapter present, /dev/uinput writable, TUIO and
                            // tracker hosts resolvable, a TUIO TCP port free
  bool display = true;      // monitors named by outputs exist (only when a display is there)
  // Loads one model entry (file paths only; data sets are validated without it). Tests hand in
  // their own; default: scenes::load_model with the default limits, warnings kept in the model.
  std::function<Result<scenes::Model>(const scenes::ModelEntry& entry)> load_model;
  // Lists the monitors of the display (names, in index order), or fails when there is no display.
  // Default: none (monitors are not checked); cmd_check hands in the viewer's lister.
  std::function<Result<std::vector<std::string>>()> list_monitors;
};

struct SiteReport {
  std::filesystem::path installation;
  std::vector<Problem> problems;  // in the order found: installation, scenes, models, calibration, devices
  size_t scenes_checked = 0;      // scene files read
  size_t models_checked = 0;      // model entries loaded (or, without load_models, found)
  size_t errors() const;
  size_t warnings() const;
  // Whether the site would start cleanly: no errors (and, with `strict`, no warnings either).
  bool clean(bool strict = false) const;
};

// Checks the whole site. Never stops at the first problem and never throws; bounded by the
// loaders' limits (docs/limits.md). Resolving hosts uses the system resolver (its own timeouts).
// Thread-safe (reads files and probes devices only; opens nothing for writing).
SiteReport check_site(const std::filesystem::path& installation, const CheckOptions& options = {});

// The device-free scene pass: every scene file of `scene` and `scenes[]` read and validated, and
// every model file it names present (a data set folder: readable as a data set). Appends to `out`;
// returns the number of scene files read.
size_t check_scene_files(const scenes::Installation& installation, std::vector<Problem>& out);

// load_site() (site.hpp) and then check_scene_files(): how `run`, `render` and `demo` read a
// site, so a site one of them starts the others start. The error lists every scene problem, one
// "file: field: message" line each. Thread-safe (reads files only).
Result<Site> load_site_with_scenes(const std::filesystem::path& installation_file);

// Calibration files that no longer fit the site's devices (another scanner, film size, tracking
// source, camera size): one line each, naming the file and what to re-run; every film's scanner
// against its own film. Never fails.
std::vector<std::string> calibration_warnings(const Site& site);

// The report as one JSON object: {"installation", "ok", "errors", "warnings", "scenes_checked",
// "models_checked", "problems": [{"severity", "file", "field", "message"}]}.
std::string report_json(const SiteReport& report, bool strict = false);

}  // namespace fog::runtime
