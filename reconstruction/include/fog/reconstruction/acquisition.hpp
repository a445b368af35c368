// The acquisition data set: what the cart (the "Waegele") records while pushed through a building
// — laser scans of L1 (horizontal, localization) and L2/L3 (vertical, geometry), panoramic images of
// C1, the platform calibration — plus optional ground truth. On-disk format: docs/acquisition.md.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/reconstruction/panoramic_camera.hpp"
#include "fog/reconstruction/synthetic_scene.hpp"

namespace fog::reconstruction {

inline constexpr int kAcquisitionFormatVersion = 1;
inline constexpr const char* kAcquisitionFileName = "acquisition.json";

// One sweep of a 2D scanner. Time stamps are seconds on the data set's clock (any epoch, strictly
// increasing per sensor).
struct LaserScan {
  double stamp_s = 0;
  std::vector<float> range_m;  // one per beam; 0 = no return (also written for out-of-range)
};

// A LMS200 on the cart. Sensor frame: beams in its x-y plane, beam i at angle
// start_angle_rad + i * angle_step_rad counter-clockwise from +x; a return is r (cos a, sin a, 0).
struct LaserSensor {
  std::string name;                         // "L1", "L2", "L3"
  std::string role = "geometry";            // "localization" (L1) or "geometry" (L2, L3)
  Isometry3 mount = Isometry3::Identity();  // sensor frame -> cart frame
  int beam_count = 361;
  double start_angle_rad = -1.5707963267948966;
  double angle_step_rad = 0.008726646259971648;  // 0.5 deg
  double max_range_m = 30.0;                     // returns at or beyond this are "no return"
  double range_noise_m = 0.01;                   // 1-sigma range noise (calibration/simulation; informative)
  std::vector<LaserScan> scans;                  // increasing stamp_s

  double beam_angle(int i) const { return start_angle_rad + i * angle_step_rad; }
  // Valid returns of one scan as points in the sensor frame (z = 0).
  std::vector<Vec3> points(const LaserScan& scan) const;
};

struct PanoramaFrame {
  double stamp_s = 0;
  std::filesystem::path file;  // absolute once loaded (relative to the data set in the file)
};

struct PanoramicCamera {
  std::string name = "C1";
  PanoramicCameraModel model;
  Isometry3 mount = Isometry3::Identity();  // camera frame -> cart frame
  std::vector<PanoramaFrame> frames;        // increasing stamp_s
};

// A cart pose at a time: (x, y, theta) of the cart frame in the world (floor plane, z up).
struct TimedPose2 {
  double stamp_s = 0;
  Pose2 pose;
};

struct GroundTruth {
  std::vector<TimedPose2> trajectory;      // cart poses (simulation: at every L1 scan)
  std::optional<SyntheticScene> geometry;  // the synthetic building, when simulated
};

struct AcquisitionDataset {
  std::filesystem::path dir;  // where it was loaded from / is saved to
  std::string description;
  std::vector<LaserSensor> lasers;  // usually L1, L2, L3
  std::optional<PanoramicCamera> camera;
  GroundTruth ground_truth;  // empty trajectory / no geometry when unknown

  const LaserSensor* find_laser(const std::string& name) const;
  // The first sensor with role "localization", or nullptr.
  const LaserSensor* localization_laser() const;
};

// Reads <dir>/acquisition.json and every file it names (scans, ground truth; panoramas only
// checked to exist, not decoded). Errors name the file and the JSON field or the line.
Result<AcquisitionDataset> load_acquisition(const std::filesystem::path& dir);
// Writes acquisition.json, scans/<name>.txt, ground_truth/* into `dir` (created). Panorama PNGs
// are written by whoever renders them; `frames[i].file` must already lie inside `dir`.
// Files are written atomically, one by one.
Status save_acquisition(const AcquisitionDataset& dataset, const std::filesystem::path& dir);

// The cart pose at `stamp_s`: linear in x, y, shortest arc in theta, between the two neighbouring
// poses. Outside [first, last] it holds the end pose for up to `max_extrapolation_s`, then nullopt.
// Requires increasing stamps; nullopt when empty.
std::optional<Pose2> interpolate_pose(const std::vector<TimedPose2>& trajectory, double stamp_s,
                                      double max_extrapolation_s = 0.0);
// The cart frame in the world for a 2D pose (rotation theta about z, floor at z = 0).
Isometry3 cart_to_world(const Pose2& cart);

// Plain text trajectories, one line per pose: "stamp_s x_m y_m theta_rad" (# starts a comment).
// The output of `fogscreen localize`; errors name the file and the line.
Status write_trajectory(const std::filesystem::path& path, const std::vector<TimedPose2>& poses);
Result<std::vector<TimedPose2>> read_trajectory(const std::filesystem::path& path);

}  // namespace fog::reconstruction
