#include "fog/reconstruction/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/config_version.hpp"

namespace fog::reconstruction {
namespace {

constexpr int kBvhLeafSize = 4;
constexpr const char* kSceneFormat = "fog-synthetic-scene";
constexpr int kSceneVersion = 1;
// Every pattern is modulated by fine value noise (+-kNoiseAmplitude) so surfaces carry texture a
// stereo matcher can lock onto, as real walls do.
constexpr double kNoiseAmplitude = 0.18;
constexpr double kNoiseCellM = 0.04;

struct Box {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max());
  Vec3 hi = Vec3::Constant(std::numeric_limits<double>::lowest());
  void extend(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void extend(const Box& b) {
    extend(b.lo);
    extend(b.hi);
  }
  double distance(const Vec3& p) const {
    Vec3 d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec3::Zero());
    return d.norm();
  }
};

uint32_t hash3(int32_t x, int32_t y, uint32_t seed) {
  uint32_t h = static_cast<uint32_t>(x) * 0x8da6b343u ^ static_cast<uint32_t>(y) * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}

double value_noise(double x, double y, uint32_t seed) {
  double fx = std::floor(x), fy = std::floor(y);
  int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  auto v = [&](int dx, int dy) { return (hash3(ix + dx, iy + dy, seed) & 0xffff) / 65535.0; };
  double a = v(0, 0) + (v(1, 0) - v(0, 0)) * tx;
  double b = v(0, 1) + (v(1, 1) - v(0, 1)) * tx;
  return a + (b - a) * ty;  // 0..1
}

double fractal_noise(double x, double y, uint32_t seed) {
  double sum = 0, amp = 0.5, norm = 0;
  for (int octave = 0; octave < 3; ++octave) {
    sum += amp * value_noise(x, y, seed + octave);
    norm += amp;
    x *= 2.03;
    y *= 2.03;
    amp *= 0.5;
  }
  return sum / norm;
}

}  // namespace

struct SyntheticScene::Bvh {
  struct Node {
    Box box;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // range in `order` for a leaf
  };
  struct Prepared {
    Vec3 normal;  // unit
    Vec3 dual_u;  // a = (p - origin) . dual_u
    Vec3 dual_v;
    Box box;
  };
  std::vector<Node> nodes;
  std::vector<int> order;
  std::vector<Prepared> prepared;

  int build(const std::vector<SyntheticQuad>& quads, int first, int count) {
    Node node;
    for (int i = first; i < first + count; ++i) node.box.extend(prepared[order[i]].box);
    int index = static_cast<int>(nodes.size());
    nodes.push_back(node);
    if (count <= kBvhLeafSize) {
      nodes[index].first = first;
      nodes[index].count = count;
      return index;
    }
    Vec3 extent = node.box.hi - node.box.lo;
    int axis = 0;
    if (extent.y() > extent[axis]) axis = 1;
    if (extent.z() > extent[axis]) axis = 2;
    auto center = [&](int q) { return (prepared[q].box.lo[axis] + prepared[q].box.hi[axis]) * 0.5; };
    std::nth_element(order.begin() + first, order.begin() + first + count / 2, order.begin() + first + count,
                     [&](int a, int b) { return center(a) < center(b); });
    int l = build(quads, first, count / 2);
    int r = build(quads, first + count / 2, count - count / 2);
    nodes[index].left = l;
    nodes[index].right = r;
    return index;
  }
};

SyntheticScene::SyntheticScene() = default;
SyntheticScene::~SyntheticScene() = default;
SyntheticScene::SyntheticScene(SyntheticScene&&) noexcept = default;
SyntheticScene& SyntheticScene::operator=(SyntheticScene&&) noexcept = default;
SyntheticScene::SyntheticScene(const SyntheticScene& other) : materials(other.materials), quads(other.quads) {
  if (other.bvh_) bvh_ = std::make_unique<Bvh>(*other.bvh_);
}
SyntheticScene& SyntheticScene::operator=(const SyntheticScene& other) {
  if (this != &other) {
    materials = other.materials;
    quads = other.quads;
    bvh_ = other.bvh_ ? std::make_unique<Bvh>(*other.bvh_) : nullptr;
  }
  return *this;
}

void SyntheticScene::finalize() {
  bvh_ = std::make_unique<Bvh>();
  bvh_->prepared.resize(quads.size());
  for (size_t i = 0; i < quads.size(); ++i) {
    const auto& q = quads[i];
    auto& p = bvh_->prepared[i];
    Vec3 n = q.edge_u.cross(q.edge_v);
    p.normal = n.normalized();
    Vec3 du = q.edge_v.cross(n), dv = n.cross(q.edge_u);
    p.dual_u = du / du.dot(q.edge_u);
    p.dual_v = dv / dv.dot(q.edge_v);
    for (double a : {0.0, 1.0}) {
      for (double b : {0.0, 1.0}) p.box.extend(q.origin + a * q.edge_u + b * q.edge_v);
    }
    bvh_->order.push_back(static_cast<int>(i));
  }
  if (!quads.empty()) bvh_->build(quads, 0, static_cast<int>(quads.size()));
}

std::optional<RayHit> SyntheticScene::raycast(const Vec3& origin, const Vec3& dir, double max_m, double min_m) const {
  if (!bvh_ || bvh_->nodes.empty()) return std::nullopt;
  const auto& bvh = *bvh_;
  Vec3 inv(1.0 / dir.x(), 1.0 / dir.y(), 1.0 / dir.z());
  RayHit best;
  best.distance_m = max_m;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const auto& node = bvh.nodes[stack[--top]];
    // Slab test; NaN from 0 * inf is excluded by the ordered comparisons below.
    double t0 = min_m, t1 = best.distance_m;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      double a = (node.box.lo[k] - origin[k]) * inv[k];
      double b = (node.box.hi[k] - origin[k]) * inv[k];
      if (a > b) std::swap(a, b);
      if (std::isnan(a) || std::isnan(b)) continue;  // ray parallel and inside the slab
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      miss = t0 > t1;
    }
    if (miss) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        int qi = bvh.order[i];
        const auto& p = bvh.prepared[qi];
        const auto& q = quads[qi];
        double denom = p.normal.dot(dir);
        if (std::abs(denom) < 1e-12) continue;
        double t = p.normal.dot(q.origin - origin) / denom;
        if (!(t > min_m && t < best.distance_m)) continue;
        Vec3 rel = origin + t * dir - q.origin;
        double a = rel.dot(p.dual_u), b = rel.dot(p.dual_v);
        if (a < 0 || a > 1 || b < 0 || b > 1) continue;
        best.distance_m = t;
        best.quad = qi;
        best.a = a;
        best.b = b;
      }
    } else if (top + 2 <= 64) {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  if (best.quad < 0) return std::nullopt;
  return best;
}

double SyntheticScene::distance(const Vec3& point) const {
  double best = std::numeric_limits<double>::infinity();
  if (!bvh_ || bvh_->nodes.empty()) return best;
  const auto& bvh = *bvh_;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const auto& node = bvh.nodes[stack[--top]];
    if (node.box.distance(point) >= best) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        int qi = bvh.order[i];
        const auto& p = bvh.prepared[qi];
        const auto& q = quads[qi];
        Vec3 rel = point - q.origin;
        // Quads are rectangles, so clamping the edge coordinates gives the nearest point.
        double a = std::clamp(rel.dot(p.dual_u), 0.0, 1.0), b = std::clamp(rel.dot(p.dual_v), 0.0, 1.0);
        best = std::min(best, (q.origin + a * q.edge_u + b * q.edge_v - point).norm());
      }
    } else if (top + 2 <= 64) {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return best;
}

std::array<uint8_t, 3> SyntheticScene::color_at(const RayHit& hit) const {
  std::array<uint8_t, 3> out{128, 128, 128};
  if (hit.quad < 0 || hit.quad >= static_cast<int>(quads.size())) return out;
  const auto& q = quads[hit.quad];
  if (q.material < 0 || q.material >= static_cast<int>(materials.size())) return out;
  const auto& m = materials[q.material];
  double x = hit.a * q.edge_u.norm(), y = hit.b * q.edge_v.norm();
  double s = m.scale_m > 0 ? m.scale_m : 1.0;
  double mix = 0;  // 0 = color_a, 1 = color_b
  if (m.pattern == "checker") {
    mix = ((static_cast<int64_t>(std::floor(x / s)) + static_cast<int64_t>(std::floor(y / s))) & 1) ? 1 : 0;
  } else if (m.pattern == "stripes") {
    mix = (static_cast<int64_t>(std::floor(x / s)) & 1) ? 1 : 0;
  } else if (m.pattern == "bricks") {
    double row_h = s * 0.5;
    int64_t row = static_cast<int64_t>(std::floor(y / row_h));
    double xs = x / s + ((row & 1) ? 0.5 : 0.0);
    double fx = xs - std::floor(xs), fy = y / row_h - std::floor(y / row_h);
    mix = (fx < 0.06 || fy < 0.12) ? 1 : 0;  // mortar
  } else if (m.pattern == "noise") {
    mix = fractal_noise(x / s, y / s, static_cast<uint32_t>(q.material) * 7919u);
  }
  double grain = (fractal_noise(x / kNoiseCellM, y / kNoiseCellM, static_cast<uint32_t>(hit.quad) + 17u) - 0.5) * 2 *
                 kNoiseAmplitude;
  for (int c = 0; c < 3; ++c) {
    double v = m.color_a[c] + (m.color_b[c] - m.color_a[c]) * mix;
    v *= 1.0 + grain;
    out[c] = static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
  }
  return out;
}

Status SyntheticScene::save(const std::filesystem::path& path) const {
  Json j;
  j["format"] = kSceneFormat;
  j["version"] = kSceneVersion;
  Json mats = Json::array();
  for (const auto& m : materials) {
    mats.push_back({{"name", m.name},
                    {"pattern", m.pattern},
                    {"color_a", {m.color_a[0], m.color_a[1], m.color_a[2]}},
                    {"color_b", {m.color_b[0], m.color_b[1], m.color_b[2]}},
                    {"scale_m", m.scale_m}});
  }
  j["materials"] = mats;
  Json qs = Json::array();
  for (const auto& q : quads) {
    qs.push_back({{"origin", {q.origin.x(), q.origin.y(), q.origin.z()}},
                  {"edge_u", {q.edge_u.x(), q.edge_u.y(), q.edge_u.z()}},
                  {"edge_v", {q.edge_v.x(), q.edge_v.y(), q.edge_v.z()}},
                  {"material", q.material}});
  }
  j["quads"] = qs;
  auto st = write_file_atomic(path, j.dump(1) + "\n");
  if (!st) return st.error().with_context(path.string());
  return Status::Ok();
}

Result<SyntheticScene> SyntheticScene::load(const std::filesystem::path& path) {
  auto json = read_json_file(path);
  if (!json) return json.error();
  Diagnostics diag(path.string());
  JsonObject root(*json, "", diag);
  std::string format;
  int version = 0;
  root.get("format", format, true);
  get_version(root, "version", version, kSceneVersion);
  if (!format.empty() && format != kSceneFormat) root.error("format", "expected \"" + std::string(kSceneFormat) + "\"");
  SyntheticScene scene;
  for (auto& m : root.objects("materials", true)) {
    SyntheticMaterial mat;
    m.get("name", mat.name);
    m.get_enum("pattern", mat.pattern, {"plain", "checker", "stripes", "bricks", "noise"});
    std::array<int, 3> a{mat.color_a[0], mat.color_a[1], mat.color_a[2]};
    std::array<int, 3> b{mat.color_b[0], mat.color_b[1], mat.color_b[2]};
    m.get("color_a", a, false, 0, 255);
    m.get("color_b", b, false, 0, 255);
    for (int c = 0; c < 3; ++c) {
      mat.color_a[c] = static_cast<uint8_t>(a[c]);
      mat.color_b[c] = static_cast<uint8_t>(b[c]);
    }
    m.get("scale_m", mat.scale_m, false, 1e-6);
    m.finish();
    scene.materials.push_back(mat);
  }
  for (auto& q : root.objects("quads", true)) {
    SyntheticQuad quad;
    std::array<double, 3> o{}, u{}, v{};
    q.get("origin", o, true);
    q.get("edge_u", u, true);
    q.get("edge_v", v, true);
    q.get("material", quad.material, true, 0);
    if (quad.material >= static_cast<int>(scene.materials.size())) {
      q.error("material", "index " + std::to_string(quad.material) + " out of range (" +
                              std::to_string(scene.materials.size()) + " materials)");
    }
    quad.origin = Vec3(o[0], o[1], o[2]);
    quad.edge_u = Vec3(u[0], u[1], u[2]);
    quad.edge_v = Vec3(v[0], v[1], v[2]);
    if (quad.edge_u.cross(quad.edge_v).norm() < 1e-12)
      q.error("edge_v", "edges must span a rectangle (parallel or zero)");
    q.finish();
    scene.quads.push_back(quad);
  }
  root.finish();
  if (!diag.ok()) return diag.to_error();
  scene.finalize();
  return scene;
}

}  // namespace fog::reconstruction
