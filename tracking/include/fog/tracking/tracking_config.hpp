// The `tracking` section of the installation file, and building the configured source from it.
// The installation loader (scenes) calls parse_tracking_section through a SectionParser; tracking
// itself does not depend on scenes. Field reference: docs/tracking.md.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fog/core/config.hpp"
#include "fog/core/result.hpp"
#include "fog/tracking/head_filter.hpp"
#include "fog/tracking/head_source.hpp"
#include "fog/tracking/multi_head_filter.hpp"

namespace fog::tracking {

struct CameraConfig {
  int device = 0;               // V4L2 index (/dev/videoN) when video_file is empty
  std::string video_file;       // a recorded video instead of a live camera (relative: base_dir)
  std::string intrinsics_file;  // OpenCV FileStorage YAML/XML (camera_matrix, distortion_coefficients);
                                // empty: a pinhole guess from horizontal_fov_deg
  int width_px = 640;           // requested capture size
  int height_px = 480;
  double fps = 60;                 // requested capture rate
  double horizontal_fov_deg = 60;  // only used without an intrinsics file
  bool loop_video = false;         // restart a video file at its end
};

struct FaceConfig {
  std::string cascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
  double face_width_m = 0.15;         // width of the detected face box at the viewer (calibratable)
  double eye_height_fraction = 0.40;  // eyes sit this far down the box, as a fraction of its height
  int full_detect_interval = 15;      // frames between full-frame detections (ROI tracking between)
  double detect_scale = 0.5;          // full-frame detection runs on the image scaled by this
  int min_face_px = 40;               // smallest face box searched (full-resolution pixels)
};

struct MarkerConfig {
  std::string dictionary = "DICT_4X4_50";          // any cv::aruco predefined name, incl. DICT_APRILTAG_36h11
  int id = 0;                                      // marker id to follow; -1: the first one seen
  double size_m = 0.08;                            // side of the black square
  std::array<double, 3> marker_to_eye_m{0, 0, 0};  // eye midpoint in the marker's frame (OpenCV's:
                                                   // x right, y up, z out of the printed face toward the camera)
};

struct NetworkConfig {
  std::string host = "127.0.0.1";  // bind address (opentrack) / server address (VRPN)
  int port = 0;                    // 0: the protocol default (opentrack 4242, VRPN 3883)
};

struct VrpnConfig {
  std::string host = "127.0.0.1";
  int port = 3883;
  std::string tracker = "Tracker0";  // VRPN device name ("Tracker0" of "Tracker0@host")
  int sensor = 0;                    // sensor number of the head target
  double expected_rate_hz = 60;      // the tracker's report rate; sets the idle timeout (VrpnClientOptions)
  double idle_timeout_s = 0;         // silent this long: reconnect; 0 = from expected_rate_hz (>= 2 s)
};

// A viewer the site expects (tracking.viewers[i] is viewer id i where identities are fixed).
struct ExpectedViewer {
  std::string name;       // for logs and `fogscreen track` (empty: "viewer <i>")
  int target = -1;        // camera-marker: marker id; vrpn: sensor; -1: not fixed
  int port = 0;           // opentrack: the UDP port this viewer's tracker sends to (0: opentrack.port)
  std::string path_file;  // path: this viewer's eye path (empty: path.file)
  double ipd_m = 0;       // this viewer's interpupillary distance for stereo; 0: the installation's
};

struct TrackingConfig {
  std::string source = "none";          // camera-face, camera-marker, opentrack, vrpn, path, replay, none
  int max_viewers = 1;                  // most viewers tracked at once (default: viewers.size(), at least 1)
  std::vector<ExpectedViewer> viewers;  // empty: anonymous viewers, ids in order of appearance
  int confirm_samples = 1;              // camera-face: detections in a row before a face is a viewer
  double forget_after_s = 2.0;          // a lost viewer keeps its id this long
  // Which viewer on a side owns its view (the view planner's): nearest (the film), first
  // (longest-standing), centre (nearest the centre line); a challenger must be better by
  // owner_hysteresis_m (metres; any for "first") for owner_dwell_s.
  std::string owner_policy = "nearest";
  double owner_hysteresis_m = 0.25;
  double owner_dwell_s = 1.0;
  CameraConfig camera;
  FaceConfig face;
  MarkerConfig marker;
  NetworkConfig opentrack{.host = "127.0.0.1", .port = 4242};
  VrpnConfig vrpn;
  std::string path_file;     // eye path (core/eye_path.hpp format), in S
  double path_rate_hz = 60;  // rate the simulated viewer is sampled at
  bool path_loop = true;
  std::string replay_file;                     // a head recording (docs/tracking.md)
  bool replay_realtime = true;                 // false: as fast as possible
  HeadFilterOptions filter;                    // filter {min_cutoff_hz, beta, d_cutoff_hz, max_jump_m, prediction_s}
                                               // and timeout_s; tracker_to_screen resolved by the functions below
  std::string calibration_file;                // tracker calibration file (relative: base_dir); wins over
  std::optional<Isometry3> tracker_to_screen;  // the section's {position_m, rotation_deg}
};

inline const std::vector<std::string>& owner_policy_names() {
  static const std::vector<std::string> k{"nearest", "first", "centre"};
  return k;
}

inline const std::vector<std::string>& tracking_source_names() {
  static const std::vector<std::string> k{"camera-face", "camera-marker", "opentrack", "vrpn",
                                          "path",        "replay",        "none"};
  return k;
}

// Reads the section into `out` (which keeps its defaults for absent keys). Problems go to the
// section's Diagnostics with their JSON path ("tracking.filter.beta: ..."); unknown keys too.
void parse_tracking_section(JsonObject& section, TrackingConfig& out);
// Whole installation files are read by fog::runtime::load_site (one reader for every tool).

// Tracker -> S: the calibration file when set (an unreadable one is an error), else the section's
// tracker_to_screen, else identity.
Result<Mat4> resolve_tracker_to_screen(const TrackingConfig& config, const std::filesystem::path& base_dir);
// The filter options with tracker_to_screen resolved.
Result<HeadFilterOptions> resolve_filter_options(const TrackingConfig& config, const std::filesystem::path& base_dir);
// The multi-viewer options: filter (resolved), max_viewers, confirm_samples, forget_after_s, and
// fixed identities: viewer i is the head with target viewers[i].target (camera-marker, vrpn), or
// the i-th port / path (opentrack, path with several viewers).
Result<MultiHeadOptions> resolve_multi_head_options(const TrackingConfig& config,
                                                    const std::filesystem::path& base_dir);
// The viewer's name: viewers[id].name, else "viewer <id>".
std::string viewer_name(const TrackingConfig& config, int viewer_id);

// The section narrowed to one viewer, for calibrating the tracker with that viewer's target (the
// transform is the tracker's, so any one viewer's target serves): camera-marker follows
// viewers[k].target, vrpn its sensor, opentrack its port, path its file, camera-face the largest
// face; max_viewers 1, viewers cleared. A section without viewers has only viewer 0 (returned as
// is). Error: k is not a listed viewer.
Result<TrackingConfig> config_for_one_viewer(const TrackingConfig& config, int viewer);

// Builds (does not start) the configured source (several viewers: every face, the followed markers,
// the viewers' VRPN sensors, one opentrack listener per viewer port, one eye path per viewer); relative paths resolve
// against base_dir (the installation's folder). "none" is an error (nothing to build). Files named in the config are
// opened here, so a missing one is reported now with its path.
Result<std::unique_ptr<HeadSource>> make_head_source(const TrackingConfig& config,
                                                     const std::filesystem::path& base_dir);

}  // namespace fog::tracking
