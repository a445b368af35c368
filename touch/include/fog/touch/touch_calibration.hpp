// The touch calibration file: a homography that maps scan-plane metres (scanner frame x, y) to film
// metres (S x, y), what it was made for, and how well it fitted. Written by fogscreen-calibrate,
// read by the touch pipeline (a calibration wins over the installation's placement).
// Format (docs/touch.md), JSON:
//   {"version": 1, "kind": "fogscreen-touch-calibration", "scanner": "/dev/ttyUSB0",
//    "film_size_m": [2.0, 1.5], "homography": [[h00, h01, h02], [h10, h11, h12], [h20, h21, h22]],
//    "residuals": {"rms_m": 0.004, "max_m": 0.009, "points": 9}, "created_utc": "2026-12-12T00:00:00Z"}
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog::touch {

inline constexpr int kTouchCalibrationVersion = 1;

struct TouchCalibration {
  Mat3 scan_to_screen = Mat3::Identity();       // homogeneous scanner (x, y, 1) -> S (x, y, 1)
  std::string scanner;                          // port or serial number it was made for; may be empty
  std::array<double, 2> film_size_m{0.0, 0.0};  // film width, height it was made for; 0 = unknown
  double rms_residual_m = 0.0;                  // fit residuals on the calibration points
  double max_residual_m = 0.0;
  int points = 0;           // calibration points used
  std::string created_utc;  // ISO 8601, informational
};

// Parses calibration text; errors name the file and field ("touch.cal: homography[2]: ...").
// A homography that is not finite or not invertible is an error. Thread-safe.
Result<TouchCalibration> parse_touch_calibration(const std::string& text, const std::string& file_name);
Result<TouchCalibration> load_touch_calibration(const std::filesystem::path& path);
// The file's JSON text (always the current version).
std::string format_touch_calibration(const TouchCalibration& calibration);
// Writes atomically (a crash never leaves half a file); the error names the file.
Status save_touch_calibration(const TouchCalibration& calibration, const std::filesystem::path& path);

}  // namespace fog::touch
