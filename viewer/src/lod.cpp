#include "fog/viewer/lod.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <queue>

#include "fog/core/file.hpp"

namespace fog::viewer {
namespace {

constexpr int kMortonBits = 21;  // per axis: 63-bit keys
constexpr int kProgressSteps = 100;

struct Item {
  uint64_t key;
  uint32_t index;
};

uint64_t spread_bits(uint64_t v) {
  // Inserts two zero bits between each of the low 21 bits.
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

int child_digit(uint64_t key, int level) { return static_cast<int>((key >> (3 * (kMortonBits - 1 - level))) & 7); }

class Builder {
 public:
  Builder(std::vector<Item>& items, std::vector<LodNode>& nodes, const LodOptions& options,
          const std::function<void(double)>& progress)
      : items_(items), scratch_(items.size()), nodes_(nodes), options_(options), progress_(progress) {}

  void build(size_t node, uint32_t begin, uint32_t end, int level) {
    const uint32_t count = end - begin;
    const uint32_t sample = std::max<uint32_t>(1, options_.points_per_node);
    LodNode& n = nodes_[node];
    n.first = begin;
    n.depth = static_cast<uint8_t>(level);
    if (count <= 2 * sample || level >= std::min(options_.max_depth, kMortonBits - 1)) {
      n.count = count;
      report(count);
      return;
    }
    // Every stride-th point in Morton order: an evenly spread sample of the cell.
    const uint32_t stride = count / sample;
    uint32_t taken = 0, rest = begin + sample;
    for (uint32_t i = 0; i < count; ++i) {
      if (i % stride == 0 && taken < sample) {
        scratch_[begin + taken++] = items_[begin + i];
      } else {
        scratch_[rest++] = items_[begin + i];
      }
    }
    std::copy(scratch_.begin() + begin, scratch_.begin() + end, items_.begin() + begin);
    n.count = sample;
    report(sample);

    // The rest is still in Morton order, so each child cell is a contiguous run.
    std::array<uint32_t, 9> bounds{};
    uint32_t pos = begin + sample;
    for (int digit = 0; digit < 8; ++digit) {
      bounds[digit] = pos;
      while (pos < end && child_digit(items_[pos].key, level) == digit) ++pos;
    }
    bounds[8] = end;
    const std::array<float, 3> center = n.center;
    const float half = n.half_size;
    const int32_t first_child = static_cast<int32_t>(nodes_.size());
    std::vector<std::pair<int, size_t>> children;
    for (int digit = 0; digit < 8; ++digit) {
      if (bounds[digit + 1] == bounds[digit]) continue;
      LodNode child;
      child.half_size = half / 2;
      child.center = {center[0] + ((digit >> 2) & 1 ? half / 2 : -half / 2),
                      center[1] + ((digit >> 1) & 1 ? half / 2 : -half / 2),
                      center[2] + (digit & 1 ? half / 2 : -half / 2)};
      children.emplace_back(digit, nodes_.size());
      nodes_.push_back(child);
    }
    nodes_[node].first_child = first_child;
    nodes_[node].child_count = static_cast<uint8_t>(children.size());
    for (auto [digit, index] : children) build(index, bounds[digit], bounds[digit + 1], level + 1);
  }

 private:
  void report(uint32_t placed) {
    placed_ += placed;
    if (!progress_ || items_.empty()) return;
    const int step = static_cast<int>(placed_ * kProgressSteps / items_.size());
    if (step != last_step_) {
      last_step_ = step;
      progress_(0.5 + 0.5 * double(placed_) / double(items_.size()));
    }
  }

  std::vector<Item>& items_;
  std::vector<Item> scratch_;
  std::vector<LodNode>& nodes_;
  const LodOptions& options_;
  const std::function<void(double)>& progress_;
  size_t placed_ = 0;
  int last_step_ = -1;
};

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
bool get(std::string_view in, size_t& pos, T& v) {
  if (pos + sizeof(T) > in.size()) return false;
  std::memcpy(&v, in.data() + pos, sizeof(T));
  pos += sizeof(T);
  return true;
}
constexpr char kCacheMagic[8] = {'F', 'O', 'G', 'L', 'O', 'D', '0', '1'};

}  // namespace

PointLod PointLod::build(std::span<const float> positions, const LodOptions& options,
                         const std::function<void(double)>& progress) {
  PointLod lod;
  const size_t n = positions.size() / 3;
  if (n == 0) return lod;
  std::array<float, 3> lo{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                          std::numeric_limits<float>::max()};
  std::array<float, 3> hi{std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                          std::numeric_limits<float>::lowest()};
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const float v = positions[i * 3 + a];
      if (!std::isfinite(v)) continue;
      lo[a] = std::min(lo[a], v);
      hi[a] = std::max(hi[a], v);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (lo[a] > hi[a]) lo[a] = hi[a] = 0;
  }
  float half = 0;
  std::array<float, 3> center{};
  for (int a = 0; a < 3; ++a) {
    center[a] = (lo[a] + hi[a]) / 2;
    half = std::max(half, (hi[a] - lo[a]) / 2);
  }
  half = std::max(half * 1.0001f, 1e-6f);

  std::vector<Item> items(n);
  const double cells = double(1u << kMortonBits);
  for (size_t i = 0; i < n; ++i) {
    uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      double v = (positions[i * 3 + a] - (center[a] - half)) / (2.0 * half) * cells;
      if (!std::isfinite(v)) v = 0;
      const uint64_t q = static_cast<uint64_t>(std::clamp(v, 0.0, cells - 1));
      key |= spread_bits(q) << (2 - a);
    }
    items[i] = {key, static_cast<uint32_t>(i)};
  }
  if (progress) progress(0.1);
  std::sort(items.begin(), items.end(),
            [](const Item& a, const Item& b) { return a.key != b.key ? a.key < b.key : a.index < b.index; });
  if (progress) progress(0.5);

  LodNode root;
  root.center = center;
  root.half_size = half;
  lod.nodes_.push_back(root);
  Builder(items, lod.nodes_, options, progress).build(0, 0, static_cast<uint32_t>(n), 0);
  lod.order_.resize(n);
  for (size_t i = 0; i < n; ++i) lod.order_[i] = items[i].index;
  if (progress) progress(1.0);
  return lod;
}

void PointLod::select(const Frustum& frustum, const Eigen::Affine3d& model_to_screen, int height_px,
                      size_t budget_points, LodSelection& out) const {
  if (nodes_.empty()) return;
  const Eigen::Matrix4d model_view = frustum.view * model_to_screen.matrix();
  const Eigen::Matrix3d linear = model_to_screen.linear();
  const double scale = std::max({linear.col(0).norm(), linear.col(1).norm(), linear.col(2).norm()});
  const double n = frustum.near_m, l = frustum.left, r = frustum.right, b = frustum.bottom, t = frustum.top;
  // Side planes of the off-axis frustum through the eye (eye frame; inside = positive).
  const std::array<Eigen::Vector3d, 4> planes{
      Eigen::Vector3d(n, 0, l).normalized(), Eigen::Vector3d(-n, 0, -r).normalized(),
      Eigen::Vector3d(0, n, b).normalized(), Eigen::Vector3d(0, -n, -t).normalized()};
  const double pixels_per_m_at_unit_depth = height_px * n / (t - b);
  constexpr double kContainsEye = std::numeric_limits<double>::infinity();

  using Entry = std::pair<double, int32_t>;
  auto cmp = [](const Entry& a, const Entry& c) {
    return a.first != c.first ? a.first < c.first : a.second > c.second;
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(cmp)> queue(cmp);
  auto consider = [&](int32_t index) {
    const LodNode& node = nodes_[index];
    const Eigen::Vector4d c = model_view * Eigen::Vector4d(node.center[0], node.center[1], node.center[2], 1.0);
    const double radius = node.half_size * std::sqrt(3.0) * scale;
    const Eigen::Vector3d p = c.head<3>();
    const double depth = -p.z();
    if (depth + radius < n || depth - radius > frustum.far_m) return;
    for (const auto& plane : planes) {
      if (plane.dot(p) < -radius) return;
    }
    const double priority = depth - radius <= n ? kContainsEye : 2 * radius * pixels_per_m_at_unit_depth / depth;
    queue.emplace(priority, index);
  };

  const size_t start = out.firsts.size();
  consider(0);
  while (!queue.empty()) {
    const int32_t index = queue.top().second;
    queue.pop();
    const LodNode& node = nodes_[index];
    if (out.points + node.count > budget_points) continue;
    out.firsts.push_back(static_cast<int32_t>(node.first));
    out.counts.push_back(static_cast<int32_t>(node.count));
    out.points += node.count;
    ++out.nodes;
    for (int c = 0; c < node.child_count; ++c) consider(node.first_child + c);
  }
  // Buffer order, with touching ranges merged: fewer, longer draws.
  std::vector<std::pair<int32_t, int32_t>> ranges;
  for (size_t i = start; i < out.firsts.size(); ++i) ranges.emplace_back(out.firsts[i], out.counts[i]);
  std::sort(ranges.begin(), ranges.end());
  out.firsts.resize(start);
  out.counts.resize(start);
  for (const auto& [first, count] : ranges) {
    if (out.firsts.size() > start && out.firsts.back() + out.counts.back() == first) {
      out.counts.back() += count;
    } else {
      out.firsts.push_back(first);
      out.counts.push_back(count);
    }
  }
}

Status PointLod::save(const std::filesystem::path& path, uint64_t source_bytes, int64_t source_mtime) const {
  std::string out(kCacheMagic, sizeof(kCacheMagic));
  put(out, source_bytes);
  put(out, source_mtime);
  put(out, static_cast<uint64_t>(order_.size()));
  put(out, static_cast<uint64_t>(nodes_.size()));
  for (const LodNode& node : nodes_) {
    for (float c : node.center) put(out, c);
    put(out, node.half_size);
    put(out, node.first);
    put(out, node.count);
    put(out, node.first_child);
    put(out, node.child_count);
    put(out, node.depth);
  }
  out.append(reinterpret_cast<const char*>(order_.data()), order_.size() * sizeof(uint32_t));
  return write_file_atomic(path, out);
}

Result<PointLod> PointLod::load(const std::filesystem::path& path, uint64_t source_bytes, int64_t source_mtime,
                                size_t expected_points) {
  auto data = read_file(path);
  if (!data) return data.error();
  return parse(*data, path.string(), source_bytes, source_mtime, expected_points);
}

Result<PointLod> PointLod::parse(std::string_view in, const std::string& name, uint64_t source_bytes,
                                 int64_t source_mtime, size_t expected_points) {
  if (in.size() < sizeof(kCacheMagic) || std::memcmp(in.data(), kCacheMagic, sizeof(kCacheMagic)) != 0) {
    return Error(name + ": byte 0: not a fogscreen LOD cache (magic)");
  }
  size_t pos = sizeof(kCacheMagic);
  uint64_t bytes = 0, points = 0, node_count = 0;
  int64_t mtime = 0;
  if (!get(in, pos, bytes) || !get(in, pos, mtime) || !get(in, pos, points) || !get(in, pos, node_count)) {
    return Error(name + ": byte " + std::to_string(pos) + ": truncated header");
  }
  if (bytes != source_bytes || mtime != source_mtime) return Error(name + ": stale (the model file changed)");
  if (points != expected_points) return Error(name + ": byte 24: point count does not match the model");
  constexpr size_t kNodeBytes = 4 * 4 + 4 + 4 + 4 + 1 + 1;
  if (node_count == 0 || node_count > (in.size() - pos) / kNodeBytes) {
    return Error(name + ": byte 32: node count " + std::to_string(node_count) + " exceeds the file");
  }
  PointLod lod;
  lod.nodes_.resize(node_count);
  for (auto& node : lod.nodes_) {
    for (float& c : node.center) get(in, pos, c);
    get(in, pos, node.half_size);
    get(in, pos, node.first);
    get(in, pos, node.count);
    get(in, pos, node.first_child);
    get(in, pos, node.child_count);
    get(in, pos, node.depth);
  }
  if (in.size() - pos != points * sizeof(uint32_t)) {
    return Error(name + ": byte " + std::to_string(pos) + ": order table size does not match the point count");
  }
  lod.order_.resize(points);
  std::memcpy(lod.order_.data(), in.data() + pos, points * sizeof(uint32_t));
  // Validate so a corrupt cache can never index outside the vertex buffer.
  for (size_t i = 0; i < node_count; ++i) {
    const LodNode& node = lod.nodes_[i];
    if (uint64_t(node.first) + node.count > points ||
        (node.child_count > 0 &&
         (node.first_child <= int64_t(i) || uint64_t(node.first_child) + node.child_count > node_count))) {
      return Error(name + ": node " + std::to_string(i) + ": range or children out of bounds");
    }
  }
  for (uint32_t index : lod.order_) {
    if (index >= points) return Error(name + ": order table entry " + std::to_string(index) + " out of range");
  }
  return lod;
}

}  // namespace fog::viewer
