#include "fog/viewer/lod.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <atomic>
#include <limits>
#include <queue>
#include <thread>

#include "fog/core/big_arrays.hpp"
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

// Builds the subtree of one node into `nodes`. Several builders run at once over disjoint item
// ranges (sharing `scratch`, sized like `items`); only the one given `progress` reports, counting
// the points all of them placed.
class Builder {
 public:
  Builder(std::vector<Item>& items, std::vector<Item>& scratch, std::vector<LodNode>& nodes, const LodOptions& options,
          std::atomic<size_t>& placed, const std::function<void(double)>* progress)
      : items_(items), scratch_(scratch), nodes_(nodes), options_(options), placed_(placed), progress_(progress) {}

  // Places the node's own sample and creates its children (appended to `nodes`); returns the
  // children's item ranges as (node index, begin, end) without descending into them.
  std::vector<std::array<uint32_t, 3>> split(size_t node, uint32_t begin, uint32_t end, int level) {
    std::vector<std::array<uint32_t, 3>> out;
    const uint32_t count = end - begin;
    const uint32_t sample = std::max<uint32_t>(1, options_.points_per_node);
    LodNode& n = nodes_[node];
    n.first = begin;
    n.depth = static_cast<uint8_t>(level);
    if (count <= 2 * sample || level >= std::min(options_.max_depth, kMortonBits - 1)) {
      n.count = count;
      report(count);
      return out;
    }
    // Every stride-th point in Morton order: an evenly spread sample of the cell.
    const uint32_t stride = count / sample;
    uint32_t taken = 0, rest = begin + sample, phase = 0;
    for (uint32_t i = 0; i < count; ++i) {
      if (phase == 0 && taken < sample) {
        scratch_[begin + taken++] = items_[begin + i];
      } else {
        scratch_[rest++] = items_[begin + i];
      }
      if (++phase == stride) phase = 0;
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
    for (int digit = 0; digit < 8; ++digit) {
      if (bounds[digit + 1] == bounds[digit]) continue;
      LodNode child;
      child.half_size = half / 2;
      child.center = {center[0] + ((digit >> 2) & 1 ? half / 2 : -half / 2),
                      center[1] + ((digit >> 1) & 1 ? half / 2 : -half / 2),
                      center[2] + (digit & 1 ? half / 2 : -half / 2)};
      out.push_back({static_cast<uint32_t>(nodes_.size()), bounds[digit], bounds[digit + 1]});
      nodes_.push_back(child);
    }
    nodes_[node].first_child = first_child;
    nodes_[node].child_count = static_cast<uint8_t>(out.size());
    return out;
  }

  void build(size_t node, uint32_t begin, uint32_t end, int level) {
    for (const auto& c : split(node, begin, end, level)) build(c[0], c[1], c[2], level + 1);
  }

 private:
  void report(uint32_t placed) {
    const size_t total = placed_ += placed;
    if (!progress_ || !*progress_ || items_.empty()) return;
    const int step = static_cast<int>(total * kProgressSteps / items_.size());
    if (step != last_step_) {
      last_step_ = step;
      (*progress_)(0.5 + 0.5 * double(total) / double(items_.size()));
    }
  }

  std::vector<Item>& items_;
  std::vector<Item>& scratch_;
  std::vector<LodNode>& nodes_;
  const LodOptions& options_;
  std::atomic<size_t>& placed_;
  const std::function<void(double)>* progress_;
  int last_step_ = -1;
};

unsigned build_threads(size_t n) {
  const unsigned hw = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  return n < 200000 ? 1u : hw;
}

// Calls fn(part, begin, end) over `threads` contiguous parts of [0, n), part 0 on this thread.
template <class Fn>
void parallel_parts(size_t n, unsigned threads, Fn&& fn) {
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t)
    pool.emplace_back([&fn, n, t, threads] { fn(t, n * t / threads, n * (t + 1) / threads); });
  fn(0u, size_t{0}, n / threads);
  for (auto& t : pool) t.join();
}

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
constexpr char kCacheMagic[8] = {'F', 'O', 'G', 'L', 'O', 'D', '0', '2'};
constexpr char kOldCacheMagic[8] = {'F', 'O', 'G', 'L', 'O', 'D', '0', '1'};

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

  const unsigned threads = build_threads(n);
  std::vector<Item> items;
  resize_big(items, n);
  const double cells = double(1u << kMortonBits);
  const double to_cells = cells / (2.0 * half);
  const std::array<double, 3> origin{center[0] - half, center[1] - half, center[2] - half};
  parallel_parts(n, threads, [&](unsigned, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      uint64_t key = 0;
      for (int a = 0; a < 3; ++a) {
        double v = (positions[i * 3 + a] - origin[a]) * to_cells;
        if (!std::isfinite(v)) v = 0;
        const uint64_t q = static_cast<uint64_t>(std::clamp(v, 0.0, cells - 1));
        key |= spread_bits(q) << (2 - a);
      }
      items[i] = {key, static_cast<uint32_t>(i)};
    }
  });
  if (progress) progress(0.1);
  // Sorted by (key, index): one stable scatter into 4096 buckets by the key's top 12 bits (each
  // thread scatters its own index range, so equal keys keep index order), then each bucket is
  // sorted on its own (small, cache-friendly, spread over the threads). The result does not depend
  // on the number of threads.
  std::vector<Item> scratch;
  resize_big(scratch, n);
  {
    constexpr int kBucketBits = 12;
    constexpr size_t kBuckets = size_t{1} << kBucketBits;
    constexpr int kShift = 3 * kMortonBits - kBucketBits;
    std::vector<std::vector<size_t>> offsets(threads, std::vector<size_t>(kBuckets, 0));
    parallel_parts(n, threads, [&](unsigned part, size_t begin, size_t end) {
      auto& h = offsets[part];
      for (size_t i = begin; i < end; ++i) ++h[items[i].key >> kShift];
    });
    std::vector<size_t> bucket_begin(kBuckets + 1, 0);
    size_t at = 0;
    for (size_t bkt = 0; bkt < kBuckets; ++bkt) {
      bucket_begin[bkt] = at;
      for (unsigned t = 0; t < threads; ++t) {
        const size_t c = offsets[t][bkt];
        offsets[t][bkt] = at;
        at += c;
      }
    }
    bucket_begin[kBuckets] = n;
    parallel_parts(n, threads, [&](unsigned part, size_t begin, size_t end) {
      auto& o = offsets[part];
      for (size_t i = begin; i < end; ++i) scratch[o[items[i].key >> kShift]++] = items[i];
    });
    std::atomic<size_t> next_bucket{0};
    auto sort_buckets = [&] {
      for (size_t bkt; (bkt = next_bucket++) < kBuckets;) {
        std::sort(scratch.begin() + bucket_begin[bkt], scratch.begin() + bucket_begin[bkt + 1],
                  [](const Item& x, const Item& y) { return x.key != y.key ? x.key < y.key : x.index < y.index; });
      }
    };
    std::vector<std::thread> sorters;
    for (unsigned t = 1; t < threads; ++t) sorters.emplace_back(sort_buckets);
    sort_buckets();
    for (auto& t : sorters) t.join();
    items.swap(scratch);
  }
  if (progress) progress(0.5);

  LodNode root;
  root.center = center;
  root.half_size = half;
  lod.nodes_.push_back(root);
  std::atomic<size_t> placed{0};
  // The root's children are built as independent subtrees, spread over the threads, each into a
  // node list of its own that is then appended (indices shifted) in child order.
  Builder top(items, scratch, lod.nodes_, options, placed, &progress);
  const auto children = top.split(0, 0, static_cast<uint32_t>(n), 0);
  std::vector<std::vector<LodNode>> subtrees(children.size());
  std::atomic<size_t> next{0};
  auto work = [&](bool reporting) {
    for (size_t c; (c = next++) < children.size();) {
      subtrees[c].push_back(lod.nodes_[children[c][0]]);
      Builder(items, scratch, subtrees[c], options, placed, reporting ? &progress : nullptr)
          .build(0, children[c][1], children[c][2], 1);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  for (size_t c = 0; c < children.size(); ++c) {
    // Local node 0 is the child itself (already in place); local k > 0 goes to base + k - 1.
    const auto base = static_cast<int32_t>(lod.nodes_.size());
    auto shift = [base](LodNode node) {
      if (node.first_child > 0) node.first_child = base + node.first_child - 1;
      return node;
    };
    lod.nodes_[children[c][0]] = shift(subtrees[c][0]);
    for (size_t k = 1; k < subtrees[c].size(); ++k) lod.nodes_.push_back(shift(subtrees[c][k]));
    subtrees[c] = {};
  }
  resize_big(lod.order_, n);
  parallel_parts(n, threads, [&](unsigned, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) lod.order_[i] = items[i].index;
  });
  lod.fingerprint_ = fingerprint(positions);
  if (progress) progress(1.0);
  return lod;
}

uint64_t PointLod::fingerprint(std::span<const float> positions) {
  // 1 MiB blocks hashed in parallel, their hashes folded in order: independent of thread count.
  const auto* bytes = reinterpret_cast<const unsigned char*>(positions.data());
  const size_t size = positions.size() * sizeof(float);
  constexpr size_t kBlock = size_t{1} << 20;
  const size_t blocks = (size + kBlock - 1) / kBlock;
  std::vector<uint64_t> hashes(blocks);
  auto hash_block = [&](size_t b) {
    uint64_t h = 0x9e3779b97f4a7c15ULL ^ b;
    const size_t begin = b * kBlock, end = std::min(size, begin + kBlock);
    size_t i = begin;
    for (; i + 8 <= end; i += 8) {
      uint64_t w;
      std::memcpy(&w, bytes + i, 8);
      h = (h ^ (w * 0xff51afd7ed558ccdULL));
      h = ((h << 31) | (h >> 33)) * 0xc4ceb9fe1a85ec53ULL;
    }
    for (; i < end; ++i) h = (h ^ bytes[i]) * 0x100000001b3ULL;
    return h;
  };
  parallel_parts(blocks, build_threads(positions.size() / 3), [&](unsigned, size_t begin, size_t end) {
    for (size_t b = begin; b < end; ++b) hashes[b] = hash_block(b);
  });
  uint64_t h = 0xcbf29ce484222325ULL ^ size;
  for (uint64_t x : hashes) {
    h ^= x + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  }
  return h;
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
  put(out, fingerprint_);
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
                                size_t expected_points, std::optional<uint64_t> expected_fingerprint) {
  auto data = MappedFile::open(path);
  if (!data) return data.error();
  return parse(data->view(), path.string(), source_bytes, source_mtime, expected_points, expected_fingerprint);
}

Result<PointLod> PointLod::parse(std::string_view in, const std::string& name, uint64_t source_bytes,
                                 int64_t source_mtime, size_t expected_points,
                                 std::optional<uint64_t> expected_fingerprint) {
  if (in.size() >= sizeof(kOldCacheMagic) && std::memcmp(in.data(), kOldCacheMagic, sizeof(kOldCacheMagic)) == 0) {
    return Error(name + ": byte 0: an older LOD cache version (FOGLOD01, no content fingerprint)");
  }
  if (in.size() < sizeof(kCacheMagic) || std::memcmp(in.data(), kCacheMagic, sizeof(kCacheMagic)) != 0) {
    return Error(name + ": byte 0: not a fogscreen LOD cache (magic)");
  }
  size_t pos = sizeof(kCacheMagic);
  uint64_t bytes = 0, points = 0, node_count = 0, print = 0;
  int64_t mtime = 0;
  if (!get(in, pos, bytes) || !get(in, pos, mtime) || !get(in, pos, print) || !get(in, pos, points) ||
      !get(in, pos, node_count)) {
    return Error(name + ": byte " + std::to_string(pos) + ": truncated header");
  }
  if (bytes != source_bytes || mtime != source_mtime) {
    return Error(name + ": stale (the model file changed: size or time stamp differs)");
  }
  if (expected_fingerprint && print != *expected_fingerprint) {
    return Error(name + ": stale (built over other points than the model's: content fingerprint differs)");
  }
  if (points != expected_points) return Error(name + ": byte 32: point count does not match the model");
  constexpr size_t kNodeBytes = 4 * 4 + 4 + 4 + 4 + 1 + 1;
  if (node_count == 0 || node_count > (in.size() - pos) / kNodeBytes) {
    return Error(name + ": byte 40: node count " + std::to_string(node_count) + " exceeds the file");
  }
  PointLod lod;
  lod.fingerprint_ = print;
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
