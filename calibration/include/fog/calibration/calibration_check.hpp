// The runtime's check that an installation's calibration files still fit its devices: the touch
// calibration against the scanner port and the film size, the tracker calibration against the
// tracking source, the camera intrinsics against the capture size. Mismatches are warnings (the
// runtime keeps running on the stale calibration and says so), unreadable files are warnings too.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fog/touch/touch_config.hpp"
#include "fog/tracking/tracking_config.hpp"

namespace fog::calibration {

struct CalibrationWarning {
  std::string file;     // the calibration file concerned
  std::string message;  // what no longer matches and what to do ("re-run fogscreen-calibrate touch")
};

// The parsed sections of an installation (fog::runtime::load_site reads them; this library does
// not read the installation itself).
struct CalibrationCheckInput {
  std::filesystem::path folder;                        // the installation's folder (relative tracking paths)
  const touch::TouchConfig* touch = nullptr;           // paths already resolved; null = no touch section
  const tracking::TrackingConfig* tracking = nullptr;  // null = no tracking section
};

// Reads the calibration files the sections name. Never fails: problems are returned as warnings.
// Thread-safe (reads files only).
std::vector<CalibrationWarning> check_calibrations(const CalibrationCheckInput& input);

}  // namespace fog::calibration
