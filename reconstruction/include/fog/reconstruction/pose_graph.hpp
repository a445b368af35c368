// Private: a 2D pose graph (nodes = scanner poses, edges = pairwise registrations) optimised over
// all poses at once by sparse Gauss-Newton (Eigen::SimplicialLDLT), first node held fixed.
#pragma once

#include <vector>

#include "fog/core/geometry.hpp"

namespace fog::reconstruction {

struct PoseEdge {
  int from = 0, to = 0;
  Pose2 measurement;  // pose of `to` in the frame of `from`
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  bool robust = false;  // loop closures get a Huber kernel: a false match cannot drag the map far
};

class PoseGraph {
 public:
  std::vector<Pose2> nodes;
  std::vector<PoseEdge> edges;
  // Returns the iterations run.
  int optimize(int max_iterations = 10, double huber_k = 1.0);
};

}  // namespace fog::reconstruction
