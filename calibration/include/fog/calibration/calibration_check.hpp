// The runtime's check that an installation's calibration files still fit its devices: the touch
// calibration against the scanner port and the film size, the tracker calibration against the
// tracking source, the camera intrinsics against the capture size. Mismatches are warnings (the
// runtime keeps running on the stale calibration and says so), unreadable files are warnings too.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace fog::calibration {

struct CalibrationWarning {
  std::string file;     // the calibration file concerned
  std::string message;  // what no longer matches and what to do ("re-run fogscreen-calibrate touch")
};

// Reads the installation's `touch`, `tracking` and `screen` members and the calibration files they
// name. Never fails: problems are returned as warnings. Thread-safe (reads files only).
std::vector<CalibrationWarning> check_calibrations(const std::filesystem::path& installation_file);

}  // namespace fog::calibration
