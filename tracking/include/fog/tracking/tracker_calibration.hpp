// The tracker calibration file: the transform from a head tracker's frame to the screen frame S,
// fitted by fogscreen-calibrate from recorded samples (calibration module) and read by the
// tracking pipeline. Versioned JSON, documented in docs/tracking.md:
//   {"format": "fogscreen-tracker-calibration", "version": 1, "kind": "rigid" | "similarity",
//    "tracker_to_screen": [[r00, r01, r02, tx], [..], [..], [0, 0, 0, 1]],   // metres
//    "scale": 1.0, "residual_rms_m": 0.004, "residual_max_m": 0.009, "sample_count": 40,
//    "made_for": {"installation": "...", "source": "opentrack", "tracker": "..."},
//    "created_utc": "2026-12-12T01:00:00Z", "notes": ""}
#pragma once

#include <filesystem>
#include <string>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog::tracking {

struct TrackerCalibration {
  enum class Kind { kRigid, kSimilarity };
  Kind kind = Kind::kRigid;                   // rigid: pure rotation + translation; similarity: + uniform scale
  Mat4 tracker_to_screen = Mat4::Identity();  // p_S = T * p_tracker (homogeneous, metres)
  double residual_rms_m = 0;                  // RMS distance of the fitted samples after the fit
  double residual_max_m = 0;                  // largest such distance
  int sample_count = 0;                       // samples the fit used
  std::string made_for_installation;          // installation file (name or path) the fit was made for
  std::string made_for_source;                // tracking source kind ("opentrack", "vrpn", "camera-face", ...)
  std::string made_for_tracker;               // free text: device, serial number, marker id
  std::string created_utc;                    // ISO 8601, filled by the writer when empty
  std::string notes;

  // Uniform scale of the linear part (1 for rigid).
  double scale() const;
  // Transforms a point from the tracker frame to S.
  Vec3 apply(const Vec3& p_tracker) const { return (tracker_to_screen * p_tracker.homogeneous()).head<3>(); }
};

inline constexpr int kTrackerCalibrationVersion = 1;

// Checks that the matrix is what `kind` says (orthonormal rotation with det +1, times a positive
// uniform scale for similarity; last row 0 0 0 1; finite). Error names the problem.
Status validate_tracker_calibration(const TrackerCalibration& calibration);

// Reads a calibration file; every problem (missing field, wrong version, non-rigid matrix) is
// reported with the file name and JSON path. Thread-safe (no shared state).
Result<TrackerCalibration> load_tracker_calibration(const std::filesystem::path& path);
Result<TrackerCalibration> parse_tracker_calibration(const std::string& text, const std::string& file_name);
// Validates, then writes atomically (write + rename). Fills created_utc when empty.
Status save_tracker_calibration(const std::filesystem::path& path, TrackerCalibration calibration);
std::string serialize_tracker_calibration(const TrackerCalibration& calibration);

}  // namespace fog::tracking
