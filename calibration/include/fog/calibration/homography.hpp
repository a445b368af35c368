// Plane-to-plane homography fitting for the touch calibration: maps scan-plane points (metres, the
// scanner's frame) to film points (metres, screen frame S). Normalised DLT, RANSAC over minimal
// sets, then Levenberg-Marquardt refinement of the transfer error on the inliers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog::calibration {

struct HomographyOptions {
  double inlier_threshold_m = 0.04;      // transfer error above which a target is rejected: a few cm
                                         // of systematic LMS200 error must still count as inliers
  int max_random_samples = 2000;         // RANSAC iterations when minimal sets are too many to enumerate
  int max_enumerated_sets = 5000;        // up to this many 4-point sets, try every one (deterministic)
  uint32_t seed = 1;                     // random sampling seed (only used beyond the enumeration limit)
  int max_refine_iterations = 100;       // Levenberg-Marquardt iterations on the inliers
  double min_point_separation_m = 0.01;  // two targets closer than this are "coincident"
  double min_spread_ratio = 0.05;        // smallest/largest principal spread below this = collinear
};

struct HomographyFit {
  Mat3 h = Mat3::Identity();       // dst ~ h * [src; 1], normalised so that h(2,2) = 1
  std::vector<double> residual_m;  // per input point: |h(src) - dst| (rejected ones too)
  std::vector<bool> inlier;        // per input point
  std::vector<size_t> rejected;    // indices of points RANSAC rejected
  double rms_m = 0;                // RMS of residual_m over the inliers
  double max_inlier_m = 0;         // largest inlier residual
};

// Applies a homography to a 2D point; returns NaNs when the point maps to infinity.
Vec2 apply_homography(const Mat3& h, const Vec2& p);

// Checks that a point set can define a homography: at least 4 points, no two coincident, not all
// on one line. The error names the first offending points ("targets 2 and 5 coincide").
Status check_homography_points(const std::vector<Vec2>& points, const HomographyOptions& options,
                               const std::string& what);

// Fits dst ~ H(src). src and dst have the same size (>= 4). Errors: size mismatch, too few points,
// coincident or collinear points (in either set), or fewer than 4 consistent (inlier) points.
// Deterministic for a given seed; thread-safe (no shared state).
Result<HomographyFit> fit_homography(const std::vector<Vec2>& src, const std::vector<Vec2>& dst,
                                     const HomographyOptions& options = {});

// Plain normalised DLT on all points, no outlier rejection; nullopt-like error on degeneracy.
Result<Mat3> homography_dlt(const std::vector<Vec2>& src, const std::vector<Vec2>& dst);

}  // namespace fog::calibration
