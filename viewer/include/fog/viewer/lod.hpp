// Spatial level of detail for large point clouds: a nested octree (each node holds an evenly
// spread sample of the points below it, its children add detail) over one reordered vertex
// buffer, and a per-view selection that fills a point budget with the nodes that are largest on
// screen first — measured against the view's off-axis frustum, not a symmetric field of view.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "fog/core/result.hpp"
#include "fog/viewer/projection.hpp"

namespace fog::viewer {

struct LodOptions {
  uint32_t points_per_node = 8192;  // sample size of an inner node; leaves hold up to twice this
  int max_depth = 20;               // octree levels below the root (Morton keys have 21 bits per axis)
};

struct LodNode {
  std::array<float, 3> center{};  // cell centre, model frame, metres
  float half_size = 0;            // half the cell's edge
  uint32_t first = 0;             // range in the reordered vertex buffer
  uint32_t count = 0;
  int32_t first_child = -1;  // children are nodes[first_child .. first_child + child_count)
  uint8_t child_count = 0;
  uint8_t depth = 0;
};

// The nodes drawn for one view, as glMultiDrawArrays ranges.
struct LodSelection {
  std::vector<int32_t> firsts;
  std::vector<int32_t> counts;
  size_t points = 0;
  size_t nodes = 0;
  void clear() { firsts.clear(), counts.clear(), points = 0, nodes = 0; }
};

class PointLod {
 public:
  PointLod() = default;

  // Builds the tree over `positions` (x, y, z per point, model frame) on all cores (keys, sort
  // and the root's subtrees run in parallel; clouds under 200 k points use one thread). `progress`
  // (0..1) is called from the calling thread only, at most ~100 times; may be empty.
  // Deterministic: the same tree whatever the number of threads. Thread-safe w.r.t. other
  // builds. Clouds of up to 2^32 - 1 points.
  static PointLod build(std::span<const float> positions, const LodOptions& options = {},
                        const std::function<void(double)>& progress = {});

  // Vertex i of the LOD buffer is point order()[i] of the original model.
  const std::vector<uint32_t>& order() const { return order_; }
  const std::vector<LodNode>& nodes() const { return nodes_; }
  size_t point_count() const { return order_.size(); }

  // Appends to `out` the nodes to draw in a view image `height_px` tall: inside the frustum, in
  // order of projected size (largest first; a node containing the eye first), parents before
  // children, stopping when the next node would exceed `budget_points`. `model_to_screen` places
  // the cloud in S (may scale uniformly). Thread-safe (const).
  void select(const Frustum& frustum, const Eigen::Affine3d& model_to_screen, int height_px, size_t budget_points,
              LodSelection& out) const;

  // A 64-bit content fingerprint of `positions` (the same on every machine of one endianness;
  // about 0.1 s per 100 M points on two cores). A built tree records the one of its input.
  static uint64_t fingerprint(std::span<const float> positions);
  uint64_t source_fingerprint() const { return fingerprint_; }

  // A cache file next to the model ("<model>.foglod", format FOGLOD02): saved after a build with
  // the model file's size and time stamp and the positions' fingerprint; loaded instead of
  // rebuilding only while all of them still match (`expected_fingerprint` empty: not checked), so
  // a stale cache ("stale (...)" errors) is rebuilt. Errors name the file.
  Status save(const std::filesystem::path& path, uint64_t source_bytes, int64_t source_mtime) const;
  static Result<PointLod> load(const std::filesystem::path& path, uint64_t source_bytes, int64_t source_mtime,
                               size_t expected_points, std::optional<uint64_t> expected_fingerprint = {});
  // The same over bytes in memory (`name` for messages); never reads out of bounds (fuzzed).
  static Result<PointLod> parse(std::string_view data, const std::string& name, uint64_t source_bytes,
                                int64_t source_mtime, size_t expected_points,
                                std::optional<uint64_t> expected_fingerprint = {});

 private:
  std::vector<uint32_t> order_;
  std::vector<LodNode> nodes_;
  uint64_t fingerprint_ = 0;
};

}  // namespace fog::viewer
