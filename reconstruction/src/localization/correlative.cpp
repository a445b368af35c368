// Correlative scan matching after Olson ("Real-time correlative scan matching", ICRA 2009): a
// likelihood field of the reference, an exhaustive search of a pose window made fast by branch and
// bound over max-pooled copies of the field at several block sizes (each pooled cell holds the
// largest field value of the block of translations it stands for, so a block's pooled score bounds
// every pose inside it), opened coarse to fine.
#include <algorithm>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <memory>

#include "fog/reconstruction/localization.hpp"

namespace fog::reconstruction {

struct CorrelativeGrid::Impl {
  CorrelativeOptions o;
  double origin_x = 0, origin_y = 0;  // corner of cell (0, 0)
  double inv_res = 1;
  int nx = 0, ny = 0;
  std::vector<float> field;  // nx x ny
  // Multi-resolution bounds: level l (1..depth) holds, for every block of 2^l x 2^l cells with low
  // corner c, the largest field value of the block, stored at c + 2^l - 1 in a
  // (nx + 2^l - 1) x (ny + 2^l - 1) grid (blocks reaching past the field's edges included).
  int depth = 0;
  std::vector<std::vector<float>> levels;  // levels[l - 1] = level l, lnx x lny (reused by assign)
  std::vector<int> lnx, lny;

  void set_options(const CorrelativeOptions& options) {
    o = options;
    inv_res = 1.0 / options.resolution_m;
    depth = 0;
    while ((1 << depth) < std::max(1, options.coarse_cells) && depth < 10) ++depth;
    levels.resize(static_cast<size_t>(depth));
    lnx.assign(static_cast<size_t>(depth), 0);
    lny.assign(static_cast<size_t>(depth), 0);
  }
  void build_levels();

  float at(int x, int y) const {
    if (static_cast<unsigned>(x) >= static_cast<unsigned>(nx) || static_cast<unsigned>(y) >= static_cast<unsigned>(ny))
      return 0.f;
    return field[static_cast<size_t>(y) * static_cast<size_t>(nx) + static_cast<size_t>(x)];
  }
  float level_at(int l, int x, int y) const {  // x, y: fine cell of the block's low corner
    if (l == 0) return at(x, y);
    const int k1 = (1 << l) - 1;
    x += k1;
    y += k1;
    const int w = lnx[static_cast<size_t>(l - 1)], h = lny[static_cast<size_t>(l - 1)];
    if (static_cast<unsigned>(x) >= static_cast<unsigned>(w) || static_cast<unsigned>(y) >= static_cast<unsigned>(h))
      return 0.f;
    return levels[static_cast<size_t>(l - 1)][static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)];
  }
  std::vector<Vec2> thin(const std::vector<Vec2>& scan) const {
    std::vector<Vec2> near;
    near.reserve(scan.size());
    const double r2 = o.max_range_m * o.max_range_m;
    for (const auto& p : scan) {
      if (p.squaredNorm() <= r2) near.push_back(p);
    }
    if (o.max_points == 0 || near.size() <= o.max_points) return near;
    std::vector<Vec2> out;
    out.reserve(o.max_points);
    const double stride = static_cast<double>(near.size()) / static_cast<double>(o.max_points);
    for (size_t i = 0; i < o.max_points; ++i) out.push_back(near[static_cast<size_t>(static_cast<double>(i) * stride)]);
    return out;
  }
};

namespace {

// Draws the likelihood field of `reference` (points and wall segments) into `field` (nx x ny cells
// of `res`, cell (0, 0)'s low corner at origin), each cell the largest kernel value reaching it.
void rasterize(float* field, int nx, int ny, double origin_x, double origin_y, const std::vector<Vec2>& reference,
               const std::vector<std::pair<Vec2, Vec2>>& segments, const CorrelativeOptions& options) {
  const double res = options.resolution_m, inv_res = 1.0 / res;
  const double reach = 3.0 * options.sigma_m;  // the kernel is cut off here
  const int rc = static_cast<int>(std::ceil(reach * inv_res));
  const double inv_2s2 = 1.0 / (2.0 * options.sigma_m * options.sigma_m);
  std::vector<double> ex(static_cast<size_t>(2 * rc + 1));
  for (const auto& p : reference) {
    const double fx = (p.x() - origin_x) * inv_res, fy = (p.y() - origin_y) * inv_res;
    const int cx = static_cast<int>(std::floor(fx)), cy = static_cast<int>(std::floor(fy));
    // The Gaussian is separable: one exp per column and one per row of the kernel's window.
    const int x0 = std::max(0, cx - rc), x1 = std::min(nx - 1, cx + rc);
    for (int x = x0; x <= x1; ++x) {
      const double dx = (x + 0.5 - fx) * res;
      ex[static_cast<size_t>(x - x0)] = std::exp(-dx * dx * inv_2s2);
    }
    for (int y = std::max(0, cy - rc); y <= std::min(ny - 1, cy + rc); ++y) {
      const double dy = (y + 0.5 - fy) * res;
      const double ey = std::exp(-dy * dy * inv_2s2);
      for (int x = x0; x <= x1; ++x) {
        const float v = static_cast<float>(ex[static_cast<size_t>(x - x0)] * ey);
        float& f = field[static_cast<size_t>(y) * static_cast<size_t>(nx) + static_cast<size_t>(x)];
        f = std::max(f, v);
      }
    }
  }
  for (const auto& [a, b] : segments) {
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double fx0 = (std::min(a.x(), b.x()) - origin_x) * inv_res,
                 fx1 = (std::max(a.x(), b.x()) - origin_x) * inv_res;
    const double fy0 = (std::min(a.y(), b.y()) - origin_y) * inv_res,
                 fy1 = (std::max(a.y(), b.y()) - origin_y) * inv_res;
    const int x0 = std::max(0, static_cast<int>(std::floor(fx0)) - rc),
              x1 = std::min(nx - 1, static_cast<int>(std::floor(fx1)) + rc);
    const int y0 = std::max(0, static_cast<int>(std::floor(fy0)) - rc),
              y1 = std::min(ny - 1, static_cast<int>(std::floor(fy1)) + rc);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Vec2 c(origin_x + (x + 0.5) * res, origin_y + (y + 0.5) * res);
        const double t = len2 > 0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        const double d2 = (c - (a + t * ab)).squaredNorm();
        if (d2 > reach * reach) continue;
        const float v = static_cast<float>(std::exp(-d2 * inv_2s2));
        float& f = field[static_cast<size_t>(y) * static_cast<size_t>(nx) + static_cast<size_t>(x)];
        f = std::max(f, v);
      }
    }
  }
}

int kernel_cells(const CorrelativeOptions& o) { return static_cast<int>(std::ceil(3.0 * o.sigma_m / o.resolution_m)); }

}  // namespace

struct CorrelativePatch::Impl {
  double resolution_m = 0;
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // lattice cells covered, inclusive (cell k: [k res, (k + 1) res))
  struct Run {
    int y, x;             // lattice cell of the run's first value
    uint32_t at, length;  // its values: values[at, at + length)
  };
  std::vector<Run> runs;
  std::vector<float> values;
};

CorrelativePatch::CorrelativePatch(const std::vector<Vec2>& reference, const CorrelativeOptions& options,
                                   const std::vector<std::pair<Vec2, Vec2>>& segments)
    : impl_(std::make_unique<Impl>()) {
  Impl& p = *impl_;
  p.resolution_m = options.resolution_m;
  if (reference.empty()) return;
  const double inv_res = 1.0 / options.resolution_m;
  Eigen::AlignedBox2d box;
  for (const auto& q : reference) box.extend(q);
  for (const auto& [a, b] : segments) box.extend(a), box.extend(b);
  const int rc = kernel_cells(options);
  p.x0 = static_cast<int>(std::floor(box.min().x() * inv_res)) - rc - 1;
  p.y0 = static_cast<int>(std::floor(box.min().y() * inv_res)) - rc - 1;
  p.x1 = static_cast<int>(std::floor(box.max().x() * inv_res)) + rc + 1;
  p.y1 = static_cast<int>(std::floor(box.max().y() * inv_res)) + rc + 1;
  const int nx = p.x1 - p.x0 + 1, ny = p.y1 - p.y0 + 1;
  // Drawn densely once (a reused buffer), kept as runs of non-zero cells per row.
  thread_local std::vector<float> dense;
  dense.assign(static_cast<size_t>(nx) * static_cast<size_t>(ny), 0.f);
  rasterize(dense.data(), nx, ny, p.x0 * options.resolution_m, p.y0 * options.resolution_m, reference, segments,
            options);
  for (int y = 0; y < ny; ++y) {
    const float* row = dense.data() + static_cast<size_t>(y) * static_cast<size_t>(nx);
    for (int x = 0; x < nx;) {
      if (row[x] == 0.f) {
        ++x;
        continue;
      }
      const int start = x;
      while (x < nx && row[x] != 0.f) ++x;
      p.runs.push_back(
          {p.y0 + y, p.x0 + start, static_cast<uint32_t>(p.values.size()), static_cast<uint32_t>(x - start)});
      p.values.insert(p.values.end(), row + start, row + x);
    }
  }
}

CorrelativePatch::~CorrelativePatch() = default;
CorrelativePatch::CorrelativePatch(CorrelativePatch&&) noexcept = default;
CorrelativePatch& CorrelativePatch::operator=(CorrelativePatch&&) noexcept = default;
size_t CorrelativePatch::cells() const { return impl_->values.size(); }

// Each level from the one below: a 2^l block is four 2^(l-1) blocks. Inside, the four lookups
// are direct; at the padded edges they go through level_at (0 outside).
void CorrelativeGrid::Impl::build_levels() {
  for (int l = 1; l <= depth; ++l) {
    const int k1 = (1 << l) - 1, half = 1 << (l - 1);
    const int w = nx + k1, h = ny + k1;
    const float* src = l == 1 ? field.data() : levels[static_cast<size_t>(l - 2)].data();
    const int os = half - 1, ws = nx + os;  // the level below: offset and width
    std::vector<float>& level = levels[static_cast<size_t>(l - 1)];
    level.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
    lnx[static_cast<size_t>(l - 1)] = w;
    lny[static_cast<size_t>(l - 1)] = h;
    auto edge = [&](int cx, int cy) {
      return std::max(std::max(level_at(l - 1, cx, cy), level_at(l - 1, cx + half, cy)),
                      std::max(level_at(l - 1, cx, cy + half), level_at(l - 1, cx + half, cy + half)));
    };
    for (int y = 0; y < h; ++y) {
      const int cy = y - k1;
      float* out = level.data() + static_cast<size_t>(y) * static_cast<size_t>(w);
      if (cy < -os || cy > ny - 1 - half) {
        for (int x = 0; x < w; ++x) out[x] = edge(x - k1, cy);
        continue;
      }
      const float* r0 = src + static_cast<size_t>(cy + os) * static_cast<size_t>(ws);
      const float* r1 = src + static_cast<size_t>(cy + half + os) * static_cast<size_t>(ws);
      // Columns whose four lookups are all inside: cx in [-os, nx - 1 - half].
      const int inner0 = std::min(w, std::max(0, k1 - os)), inner1 = std::max(inner0, std::min(w, nx - half + k1));
      for (int x = 0; x < inner0; ++x) out[x] = edge(x - k1, cy);
      for (int x = inner0; x < inner1; ++x) {
        const size_t i = static_cast<size_t>(x - k1 + os);
        out[x] = std::max(std::max(r0[i], r0[i + static_cast<size_t>(half)]),
                          std::max(r1[i], r1[i + static_cast<size_t>(half)]));
      }
      for (int x = inner1; x < w; ++x) out[x] = edge(x - k1, cy);
    }
  }
}

CorrelativeGrid::CorrelativeGrid(const std::vector<Vec2>& reference, const CorrelativeOptions& options,
                                 const std::vector<std::pair<Vec2, Vec2>>& segments)
    : impl_(std::make_unique<Impl>()) {
  Impl& g = *impl_;
  g.set_options(options);
  if (reference.empty()) return;
  Eigen::AlignedBox2d box;
  for (const auto& p : reference) box.extend(p);
  const double res = options.resolution_m;
  const int rc = kernel_cells(options);
  g.origin_x = box.min().x() - (rc + 1) * res;
  g.origin_y = box.min().y() - (rc + 1) * res;
  g.nx = static_cast<int>(std::ceil((box.max().x() - g.origin_x) * g.inv_res)) + rc + 2;
  g.ny = static_cast<int>(std::ceil((box.max().y() - g.origin_y) * g.inv_res)) + rc + 2;
  g.field.assign(static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny), 0.f);
  rasterize(g.field.data(), g.nx, g.ny, g.origin_x, g.origin_y, reference, segments, options);
  g.build_levels();
}

CorrelativeGrid::CorrelativeGrid(const std::vector<const CorrelativePatch*>& patches, const CorrelativeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  assign(patches, options);
}

void CorrelativeGrid::assign(const std::vector<const CorrelativePatch*>& patches, const CorrelativeOptions& options) {
  Impl& g = *impl_;
  g.set_options(options);
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = std::numeric_limits<int>::min(), y1 = x1;
  for (const CorrelativePatch* p : patches) {
    if (p->impl_->values.empty()) continue;
    x0 = std::min(x0, p->impl_->x0);
    y0 = std::min(y0, p->impl_->y0);
    x1 = std::max(x1, p->impl_->x1);
    y1 = std::max(y1, p->impl_->y1);
  }
  if (x1 < x0) {
    g.nx = g.ny = 0;
    g.field.clear();
    return;
  }
  g.origin_x = x0 * options.resolution_m;
  g.origin_y = y0 * options.resolution_m;
  g.nx = x1 - x0 + 1;
  g.ny = y1 - y0 + 1;
  g.field.assign(static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny), 0.f);
  for (const CorrelativePatch* p : patches) {
    const auto& pi = *p->impl_;
    for (const auto& r : pi.runs) {
      float* out =
          g.field.data() + static_cast<size_t>(r.y - y0) * static_cast<size_t>(g.nx) + static_cast<size_t>(r.x - x0);
      const float* in = pi.values.data() + r.at;
      for (uint32_t k = 0; k < r.length; ++k) out[k] = std::max(out[k], in[k]);
    }
  }
  g.build_levels();
}

CorrelativeGrid::~CorrelativeGrid() = default;
CorrelativeGrid::CorrelativeGrid(CorrelativeGrid&&) noexcept = default;
CorrelativeGrid& CorrelativeGrid::operator=(CorrelativeGrid&&) noexcept = default;

double CorrelativeGrid::score(const std::vector<Vec2>& scan, const Pose2& pose) const {
  const Impl& g = *impl_;
  const std::vector<Vec2> pts = g.thin(scan);
  if (pts.empty() || g.field.empty()) return 0;
  double sum = 0;
  for (const auto& p : pts) {
    const Vec2 q = pose.apply(p);
    sum += g.at(static_cast<int>(std::floor((q.x() - g.origin_x) * g.inv_res)),
                static_cast<int>(std::floor((q.y() - g.origin_y) * g.inv_res)));
  }
  return sum / static_cast<double>(pts.size());
}

CorrelativeMatch CorrelativeGrid::search(const std::vector<Vec2>& scan, const Pose2& center, const CorrelativeWindow& w,
                                         const Pose2* from) const {
  std::vector<CorrelativeMatch> peaks = search_peaks(scan, center, w, from, 1, 0.0, 0.0, 0.0);
  if (peaks.empty()) {
    CorrelativeMatch out;
    out.pose = center;
    return out;
  }
  return peaks.front();
}

std::vector<CorrelativeMatch> CorrelativeGrid::search_peaks(const std::vector<Vec2>& scan, const Pose2& center,
                                                            const CorrelativeWindow& w, const Pose2* from, size_t count,
                                                            double separation_m, double separation_rad,
                                                            double max_drop) const {
  const Impl& g = *impl_;
  std::vector<CorrelativeMatch> result;
  const std::vector<Vec2> pts = g.thin(scan);
  if (pts.empty() || g.field.empty()) return result;
  count = std::max<size_t>(1, count);
  const double res = g.o.resolution_m;
  const int half = std::max(0, static_cast<int>(std::round(w.half_width_m * g.inv_res)));
  const double astep = g.o.angle_step_rad;
  int nr = astep > 0 ? static_cast<int>(std::round(w.half_angle_rad / astep)) : 0;
  // A full circle of headings must not visit +-pi twice.
  const int nr_high = (astep > 0 && (2 * nr + 1) * astep > 2 * M_PI + 1e-9) ? nr - 1 : nr;
  const size_t n = pts.size();
  const double inv_n = 1.0 / static_cast<double>(n);
  const double wt = g.o.prior_weight / (2.0 * g.o.prior_sigma_m * g.o.prior_sigma_m);
  const double wr = g.o.prior_weight / (2.0 * g.o.prior_sigma_rad * g.o.prior_sigma_rad);

  // Lateral displacement at offset (ox, oy) cells and heading index a: l0[a] + lx[a] ox + ly[a] oy,
  // measured across the chord of an arc from `from` (the mean of its heading and the pose's): a
  // wheeled robot that turns while it drives moves along that chord, not along its first heading.
  const bool lateral = from && g.o.lateral_sigma_m > 0;
  const double wl = lateral ? g.o.prior_weight / (2.0 * g.o.lateral_sigma_m * g.o.lateral_sigma_m) : 0.0;
  const int headings = nr + nr_high + 1;
  std::vector<double> l0(static_cast<size_t>(headings), 0.0), lx(l0.size(), 0.0), ly(l0.size(), 0.0);
  if (lateral) {
    for (int a = 0; a < headings; ++a) {
      const double turn = wrap_angle(center.theta + (a - nr) * astep - from->theta);
      const double chord = from->theta + (g.o.lateral_along_chord ? 0.5 * turn : 0.0);
      const double sf = std::sin(chord), cf = std::cos(chord);
      l0[static_cast<size_t>(a)] = -sf * (center.x - from->x) + cf * (center.y - from->y);
      lx[static_cast<size_t>(a)] = -sf * res;
      ly[static_cast<size_t>(a)] = cf * res;
    }
  }
  // Smallest |lateral| over a block of offsets (linear in the offsets: the box's corners bound it).
  auto lateral_bound = [&](int a, int x0, int x1, int y0, int y1) {
    if (!lateral) return 0.0;
    const size_t k = static_cast<size_t>(a);
    const double c[4] = {l0[k] + lx[k] * x0 + ly[k] * y0, l0[k] + lx[k] * x1 + ly[k] * y0,
                         l0[k] + lx[k] * x0 + ly[k] * y1, l0[k] + lx[k] * x1 + ly[k] * y1};
    const double lo = *std::min_element(c, c + 4), hi = *std::max_element(c, c + 4);
    const double m = lo > 0 ? lo : (hi < 0 ? -hi : 0.0);
    return wl * m * m;
  };
  // Fine cell of every scan point at every heading, translation offset zero.
  const int angles = nr + nr_high + 1;
  std::vector<int> cx(static_cast<size_t>(angles) * n), cy(cx.size());
  for (int a = 0; a < angles; ++a) {
    const double th = center.theta + (a - nr) * astep;
    const double c = std::cos(th), s = std::sin(th);
    for (size_t i = 0; i < n; ++i) {
      const double x = c * pts[i].x() - s * pts[i].y() + center.x, y = s * pts[i].x() + c * pts[i].y() + center.y;
      cx[static_cast<size_t>(a) * n + i] = static_cast<int>(std::floor((x - g.origin_x) * g.inv_res));
      cy[static_cast<size_t>(a) * n + i] = static_cast<int>(std::floor((y - g.origin_y) * g.inv_res));
    }
  }
  // Offsets closest to zero within a block [lo, hi] (in cells), for the prior's bound.
  auto nearest = [](int lo, int hi) { return lo > 0 ? lo : (hi < 0 ? hi : 0); };
  struct Block {
    double bound;
    int a, ox, oy;  // heading index, low corner of the translation block
  };
  const int top = 1 << g.depth;
  auto block_bound = [&](int l, int a, int ox, int oy) {
    const int size = 1 << l;
    const int hx = std::min(ox + size - 1, half), hy = std::min(oy + size - 1, half);
    const int* bx = &cx[static_cast<size_t>(a) * n];
    const int* by = &cy[static_cast<size_t>(a) * n];
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += g.level_at(l, bx[i] + ox, by[i] + oy);
    const double ex = nearest(ox, hx) * res, ey = nearest(oy, hy) * res;
    const double dth = (a - nr) * astep;
    return sum * inv_n - wt * (ex * ex + ey * ey) - wr * dth * dth - lateral_bound(a, ox, hx, oy, hy);
  };
  std::vector<Block> blocks;
  std::vector<int> lows;
  for (int o = -half; o <= half; o += top) lows.push_back(o);
  blocks.reserve(static_cast<size_t>(angles) * lows.size() * lows.size());
  for (int a = 0; a < angles; ++a) {
    for (int ox : lows) {
      for (int oy : lows) blocks.push_back({block_bound(g.depth, a, ox, oy), a, ox, oy});
    }
  }
  size_t evaluated = blocks.size();
  std::sort(blocks.begin(), blocks.end(), [](const Block& l, const Block& r) { return l.bound > r.bound; });
  struct Peak {
    double objective, score;
    int a, x, y;
  };
  std::vector<Peak> peaks;  // best objective first, at most `count`
  const double sep_cells = separation_m * g.inv_res;
  // Heading indices wrap where the window covers the whole circle.
  auto close = [&](int a0, int x0, int y0, int a1, int x1, int y1) {
    return std::abs(wrap_angle((a0 - a1) * astep)) <= separation_rad && std::hypot(x0 - x1, y0 - y1) <= sep_cells;
  };
  // The objective a pose must beat to matter: the count-th peak's, and no lower than the best's
  // minus max_drop once there are two or more peaks to keep. Only rises, so the sorted blocks can stop
  // at the first bound below it.
  auto threshold = [&] {
    if (peaks.empty()) return -std::numeric_limits<double>::infinity();
    double t = peaks.size() >= count ? peaks.back().objective : -std::numeric_limits<double>::infinity();
    if (count > 1) t = std::max(t, peaks.front().objective - max_drop);
    return t;
  };
  double bar = threshold();
  auto offer = [&](const Peak& c) {
    // A pose close to a better peak is part of it; it replaces close peaks that are worse.
    bool dominated = false;
    for (const auto& p : peaks) {
      if (close(p.a, p.x, p.y, c.a, c.x, c.y) && p.objective >= c.objective) {
        dominated = true;
        break;
      }
    }
    if (dominated && count > 1) return;
    std::erase_if(peaks, [&](const Peak& p) { return count == 1 || close(p.a, p.x, p.y, c.a, c.x, c.y); });
    peaks.insert(std::upper_bound(peaks.begin(), peaks.end(), c,
                                  [](const Peak& l, const Peak& r) { return l.objective > r.objective; }),
                 c);
    if (peaks.size() > count) peaks.resize(count);
    bar = threshold();
  };
  // Depth first, best child first: a block whose bound cannot beat the bar is dropped whole.
  auto branch = [&](auto&& self, int l, const Block& b) -> void {
    if (b.bound <= bar) return;
    if (l == 0) {
      const int* bx = &cx[static_cast<size_t>(b.a) * n];
      const int* by = &cy[static_cast<size_t>(b.a) * n];
      double sum = 0;
      for (size_t i = 0; i < n; ++i) sum += g.at(bx[i] + b.ox, by[i] + b.oy);
      const double s = sum * inv_n;
      offer({b.bound, s, b.a, b.ox, b.oy});
      return;
    }
    const int h = 1 << (l - 1);
    Block children[4];
    int m = 0;
    for (int dx = 0; dx <= h; dx += h) {
      for (int dy = 0; dy <= h; dy += h) {
        const int ox = b.ox + dx, oy = b.oy + dy;
        if (ox > half || oy > half) continue;
        children[m++] = {block_bound(l - 1, b.a, ox, oy), b.a, ox, oy};
        ++evaluated;
      }
    }
    for (int c = 1; c < m; ++c) {  // best first (insertion sort of at most four)
      for (int d = c; d > 0 && children[d].bound > children[d - 1].bound; --d) std::swap(children[d], children[d - 1]);
    }
    for (int c = 0; c < m; ++c) self(self, l - 1, children[c]);
  };
  for (const auto& b : blocks) {
    if (b.bound <= bar) break;  // no pose of this or any later block can beat the bar
    branch(branch, g.depth, b);
  }
  for (const auto& p : peaks) {
    CorrelativeMatch m;
    m.pose = {center.x + p.x * res, center.y + p.y * res, wrap_angle(center.theta + (p.a - nr) * astep)};
    m.score = p.score;
    m.objective = p.objective;
    m.evaluated = evaluated;
    result.push_back(m);
  }
  return result;
}

}  // namespace fog::reconstruction
