// The installation's `touch` section: the scanner (touch.scanner, read by the LMS200 driver's
// parser), where the scan plane lies on the film (placement, or a calibration file that wins), the
// pipeline's tuning, and the outputs (TUIO, uinput, recording, debug view). Fields: docs/touch.md.
// touch depends on core only; the viewer hands parse_touch_section to the installation loader.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "fog/core/config.hpp"
#include "fog/touch/lms200_source.hpp"
#include "fog/touch/pipeline.hpp"
#include "fog/touch/placement.hpp"
#include "fog/touch/tuio.hpp"
#include "fog/touch/uinput.hpp"

namespace fog::touch {

struct DebugViewOptions {
  std::filesystem::path snapshot_dir;  // empty = no snapshots; else PNGs written here
  double snapshot_interval_s = 1.0;    // one snapshot per this many seconds of scans
  int size_px = 800;                   // square image side
};

struct TouchConfig {
  Lms200Options scanner;                   // touch.scanner
  std::optional<Placement> placement;      // touch.placement
  std::filesystem::path calibration_file;  // touch.calibration_file (resolved by the caller); wins
  PipelineOptions pipeline;                // touch.background / clusters / tracking
  TuioOptions tuio;                        // touch.tuio
  UinputOptions uinput;                    // touch.uinput
  std::filesystem::path record_file;       // touch.record_file: raw scans recorded here; empty = off
  DebugViewOptions debug_view;             // touch.debug_view
};

// Reads the `touch` section into `out` (which keeps its defaults for absent fields). Every problem
// goes to the section's Diagnostics with its JSON path; unknown keys get a did-you-mean. Relative
// paths are kept as written (resolve them against the installation's folder). Needs `placement`
// or `calibration_file`.
void parse_touch_section(JsonObject& section, TouchConfig& out);

// Whole installation files are read by fog::runtime::load_site (one reader for every tool), which
// calls parse_touch_section and resolves the paths.

// Scanner frame -> S from the config: the calibration file if set (loaded now), else the placement.
Result<ScanToScreen> touch_map_from_config(const TouchConfig& config);

}  // namespace fog::touch
