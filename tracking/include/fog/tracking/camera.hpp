// Camera head tracking: a face found by the Haar/LBP cascades Debian ships (metric position from
// the intrinsics and a face-width prior), or a fiducial marker (ArUco/AprilTag, solvePnP) worn on
// a cap or glasses. Positions are in the camera frame (OpenCV: x right, y down, z out of the lens);
// the tracker->S transform puts them in S. Frames come from a V4L2 camera or a video file.
// Library: fog::tracking_camera (OpenCV), which make_head_source() opens on first use; link it to
// call these directly. marker_dictionary_names() alone is in fog::tracking.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/tracking/head_source.hpp"
#include "fog/tracking/tracking_config.hpp"

namespace fog::tracking {

// Pinhole intrinsics plus OpenCV's distortion coefficients (k1 k2 p1 p2 [k3 ...]).
struct CameraIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  std::vector<double> distortion;         // empty: none
  int width_px = 0, height_px = 0;        // image size the intrinsics belong to (0: unknown)
};

// Reads OpenCV FileStorage YAML/XML as written by the calibration tool and OpenCV's calibration
// sample: camera_matrix (3x3), distortion_coefficients (optional), image_width/image_height
// (optional). Error names the file and the missing/bad node.
Result<CameraIntrinsics> load_camera_intrinsics(const std::filesystem::path& path);
// A distortion-free guess for a camera of the given size and horizontal field of view.
CameraIntrinsics guess_intrinsics(int width_px, int height_px, double horizontal_fov_deg);
// Scales intrinsics made at one resolution to another (same aspect assumed).
CameraIntrinsics scale_intrinsics(const CameraIntrinsics& k, int width_px, int height_px);

// A borrowed 8-bit grey image (row stride in bytes).
struct GrayImage {
  const uint8_t* data = nullptr;
  int width = 0, height = 0, stride = 0;
};

struct FaceBox {
  double x = 0, y = 0, width = 0, height = 0;  // pixels, top-left origin
};

// Face box -> eye midpoint in the camera frame (metres): depth from fx * face_width_m / box
// width, then back-projection of the eye point (box centre column, eye_height_fraction down).
// Distortion is ignored here (the box is already a coarse measurement).
Vec3 face_box_to_eye(const FaceBox& box, const CameraIntrinsics& k, const FaceConfig& face);

// Per-frame face tracking with ROI search between full detections. Not thread-safe.
class FaceTracker {
 public:
  static Result<std::unique_ptr<FaceTracker>> create(const FaceConfig& face, const CameraIntrinsics& k);
  ~FaceTracker();
  // Returns the eye sample (confidence 1 after a full detection, 0.8 after an ROI detection)
  // or nullopt when no face is seen. `stamp` is copied into the sample.
  // The largest face only (the single-viewer call).
  std::optional<HeadSample> process(const GrayImage& frame, Time stamp);
  // Up to max_faces faces, largest (nearest) first; target -1 (faces are told apart downstream by
  // position, MultiHeadFilter). Between full detections each face of the previous frame is
  // searched near where it was; a newcomer is found at the next full detection.
  std::vector<HeadSample> process_all(const GrayImage& frame, Time stamp, int max_faces);
  std::optional<FaceBox> last_box() const;  // largest face of the last frame
  const std::vector<FaceBox>& last_boxes() const;
  struct Impl;

 private:
  explicit FaceTracker(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Per-frame marker tracking. Not thread-safe.
class MarkerTracker {
 public:
  static Result<std::unique_ptr<MarkerTracker>> create(const MarkerConfig& marker, const CameraIntrinsics& k);
  ~MarkerTracker();
  // Eye position and head orientation (the marker's) in the camera frame of the first marker with
  // MarkerConfig::id (any id when -1), or nullopt.
  std::optional<HeadSample> process(const GrayImage& frame, Time stamp);
  // Every marker whose id is in `ids` (empty: every id), one sample per id (target = the id), in
  // detection order.
  std::vector<HeadSample> process_all(const GrayImage& frame, Time stamp, const std::vector<int>& ids);
  struct Impl;

 private:
  explicit MarkerTracker(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Known dictionary names for MarkerConfig::dictionary.
const std::vector<std::string>& marker_dictionary_names();

// The marker ids a camera-marker source follows: the viewers' targets; else marker.id for a
// single viewer (max_viewers 1, id >= 0); else empty (every id).
std::vector<int> camera_marker_ids(const TrackingConfig& config);

// A camera source (mode "camera-face" or "camera-marker") reading config.camera: up to
// max_viewers faces per frame, or every followed marker (camera_marker_ids). Intrinsics:
// from the file when given, else guessed; scaled to the actual frame size.
Result<std::unique_ptr<HeadSource>> make_camera_source(const TrackingConfig& config,
                                                       const std::filesystem::path& base_dir);

}  // namespace fog::tracking
