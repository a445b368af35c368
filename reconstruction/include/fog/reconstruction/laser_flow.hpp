// The laser flow (source paper, section 4): the vertical scanners' (L2, L3) returns projected
// into the world with the cart poses of the localization (L1, interpolated to each sweep's time),
// coloured from the panorama nearest in time through the mirror model with an occlusion check;
// a coloured point cloud, optionally meshed along the sweeps. Registered as flow "laser".
#pragma once

#include <string>

#include "fog/core/config.hpp"
#include "fog/core/result.hpp"
#include "fog/reconstruction/acquisition.hpp"
#include "fog/reconstruction/flows.hpp"
#include "fog/reconstruction/localization.hpp"
#include "fog/scenes/model.hpp"

namespace fog::reconstruction::laser {

// Parameters; each maps to the key of FlowOptions::params named in brackets (docs/reconstruction.md).
struct LaserFlowOptions {
  // Cart poses: "localized" runs localize_dataset on L1 now; "trajectory" reads `trajectory_file`
  // in the data set (what `fogscreen localize DATASET` wrote); "ground_truth" uses the data set's
  // ground truth (simulation) ("poses", "trajectory").
  std::string poses = "localized";
  std::string trajectory_file = "trajectory.txt";
  // Localized poses live in a map frame whose origin is the first cart pose. With a ground-truth
  // trajectory present, this aligns them rigidly to it first, so the model can be scored against
  // the ground-truth geometry ("align_to_ground_truth").
  bool align_to_ground_truth = false;
  double max_pose_gap_s = 0.5;  // sweeps farther than this outside the trajectory are dropped ("max_pose_gap_s")
  double min_range_m = 0.15;    // closer returns are the cart itself ("min_range_m")
  double max_range_m = 20.0;    // farther ones are sparse and noisy; also below the laser's own ("max_range_m")
  // Colour: a point takes the colour of the panorama nearest in time in which it is in view and
  // not occluded, trying up to `color_candidates` panoramas by time ("color", "color_candidates").
  bool color = true;
  int color_candidates = 3;
  // Occlusion: every point of the cloud is splatted into a depth buffer per panorama (azimuth x
  // elevation bins of `occlusion_bin_deg`); a point farther than the nearest depth in its bin by
  // more than occlusion_tolerance_m + occlusion_relative x depth is hidden ("occlusion_bin_deg",
  // "occlusion_tolerance_m", "occlusion_relative").
  double occlusion_bin_deg = 0.5;
  double occlusion_tolerance_m = 0.05;
  double occlusion_relative = 0.03;
  double max_color_distance_m = 12.0;  // farther from the camera: too few pixels ("max_color_distance_m")
  uint8_t uncolored_grey = 160;        // points no panorama sees
  // Mesh: consecutive sweeps of one scanner and neighbouring beams make two triangles when every
  // edge is shorter than mesh_max_edge_m + mesh_edge_factor x range ("mesh", "mesh_max_edge_m",
  // "mesh_edge_factor"); FlowOptions::mesh also switches it on.
  bool mesh = false;
  double mesh_max_edge_m = 0.08;
  double mesh_edge_factor = 0.02;
  int threads = 0;  // depth-buffer threads, 0 = hardware concurrency ("threads")
  LocalizationOptions localization;
};

// Reads the params object of FlowOptions; unknown keys and bad values are errors naming the key.
Result<LaserFlowOptions> parse_laser_options(const Json& params);

// Cart poses of the run by options.poses (see above); errors name the data set file.
Result<std::vector<TimedPose2>> flow_trajectory(const AcquisitionDataset& dataset, const LaserFlowOptions& options,
                                                const ProgressFn& progress = {});

// The whole flow on a loaded data set. Errors: no geometry laser, no usable poses, an unreadable
// panorama (naming the file). Progress 0..1 over localization, projection, colouring.
Result<scenes::Model> run_laser_flow(const AcquisitionDataset& dataset, const LaserFlowOptions& options,
                                     const ProgressFn& progress = {});

}  // namespace fog::reconstruction::laser
