// A 2D pose graph (nodes = scanner poses, edges = pairwise registrations) optimised over all poses
// at once by sparse Gauss-Newton (Eigen::SimplicialLDLT), the first node held fixed. Used by the
// localization (odometry chain + loop closures); public so that it can be tested on its own.
#pragma once

#include <vector>

#include "fog/core/geometry.hpp"

namespace fog::reconstruction {

struct PoseEdge {
  int from = 0, to = 0;                                       // node indices
  Pose2 measurement;                                          // pose of `to` in the frame of `from`
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // inverse covariance of (x, y, theta)
  bool robust = false;  // loop closures get a Huber kernel: a false match cannot drag the map far
};

// Not thread-safe; plain data plus an in-place optimiser.
class PoseGraph {
 public:
  std::vector<Pose2> nodes;
  std::vector<PoseEdge> edges;  // every index must be < nodes.size()

  // Gauss-Newton (iteratively reweighted for robust edges, Huber threshold `huber_k` in units of
  // the edge's standard deviation) until the largest update is below 1e-6 or `max_iterations`.
  // Returns the iterations run (0 with fewer than 2 nodes or no edges, or when the system is
  // singular).
  int optimize(int max_iterations = 10, double huber_k = 1.0);
  // Sum over edges of e' Omega e at the current nodes (no robust weights).
  double chi2() const;
  // Removes the robust edges whose error at the current nodes exceeds `max_sigma` standard
  // deviations (sqrt(e' Omega e)): a Huber kernel bounds a false loop closure's pull but does not
  // cancel it, so after optimising, the closures the rest of the graph contradicts are dropped and
  // the graph is optimised again. Returns how many were removed.
  size_t remove_outliers(double max_sigma);
};

}  // namespace fog::reconstruction
