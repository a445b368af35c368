// Global multi-scan alignment (after Lu and Milios 1997, "globally consistent range scan
// alignment"): every pair of overlapping scans is registered point-to-line from the current
// estimate, each registration becomes a pose-graph edge whose information is its ICP Hessian, and
// the graph over all scans is optimised; re-associated and re-optimised a few rounds.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "fog/reconstruction/localization.hpp"
#include "fog/reconstruction/pose_graph.hpp"

namespace fog::reconstruction {
namespace {

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// One scan as the target of point-to-line registrations: its returns with a well-defined wall
// normal (from their neighbours in scan order), hashed into cells of the largest correspondence
// distance in the scan's own frame; and an evenly thinned set of them as the source side.
struct AlignScan {
  std::vector<Vec2> points;                    // with a normal
  std::vector<Vec2> normals;                   // unit
  std::vector<std::pair<int64_t, int>> cells;  // (cell key, point index), sorted
  std::vector<Vec2> source;                    // thinned points
  std::vector<Vec2> source_normals;            // and their normals
  double cell_m = 1;

  static int64_t key(int64_t cx, int64_t cy) { return (cx << 32) ^ (cy & 0xffffffff); }

  AlignScan(const std::vector<Vec2>& pts, const ScanAlignmentOptions& o, double cell) : cell_m(cell) {
    const int n = static_cast<int>(pts.size());
    for (int j = 0; j < n; ++j) {
      if (pts[static_cast<size_t>(j)].norm() > o.max_range_m) continue;
      Vec2 mean = Vec2::Zero();
      int count = 0;
      const int lo = std::max(0, j - o.normal_neighbours), hi = std::min(n - 1, j + o.normal_neighbours);
      std::vector<Vec2> near;
      for (int k = lo; k <= hi; ++k) {
        if ((pts[static_cast<size_t>(k)] - pts[static_cast<size_t>(j)]).norm() > o.normal_radius_m) continue;
        near.push_back(pts[static_cast<size_t>(k)]);
        mean += pts[static_cast<size_t>(k)];
        ++count;
      }
      if (count < 3) continue;
      mean /= count;
      Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
      for (const auto& p : near) c += (p - mean) * (p - mean).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c);
      const double small = es.eigenvalues()(0), large = es.eigenvalues()(1);
      if (!(large > 0) || small > o.max_planarity * large) continue;
      points.push_back(pts[static_cast<size_t>(j)]);
      normals.push_back(es.eigenvectors().col(0).normalized());
    }
    cells.reserve(points.size());
    for (size_t j = 0; j < points.size(); ++j) {
      const auto cx = static_cast<int64_t>(std::floor(points[j].x() / cell_m));
      const auto cy = static_cast<int64_t>(std::floor(points[j].y() / cell_m));
      cells.emplace_back(key(cx, cy), static_cast<int>(j));
    }
    std::sort(cells.begin(), cells.end());
    const double stride =
        std::max(1.0, static_cast<double>(points.size()) / static_cast<double>(std::max<size_t>(1, o.max_points)));
    for (double j = 0; j < static_cast<double>(points.size()); j += stride) {
      source.push_back(points[static_cast<size_t>(j)]);
      source_normals.push_back(normals[static_cast<size_t>(j)]);
    }
  }

  // The nearest point within max_m of q (this scan's frame), or -1.
  int nearest(const Vec2& q, double max_m) const {
    const auto cx = static_cast<int64_t>(std::floor(q.x() / cell_m));
    const auto cy = static_cast<int64_t>(std::floor(q.y() / cell_m));
    int best = -1;
    double best_d2 = max_m * max_m;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const int64_t k = key(cx + dx, cy + dy);
        auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(k, std::numeric_limits<int>::min()));
        for (; it != cells.end() && it->first == k; ++it) {
          const double d2 = (points[static_cast<size_t>(it->second)] - q).squaredNorm();
          if (d2 < best_d2) {
            best_d2 = d2;
            best = it->second;
          }
        }
      }
    }
    return best;
  }
};

struct PairFit {
  Pose2 relative;  // source scan in the target's frame
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  size_t inliers = 0;
  bool ok = false;
};

bool accepted(const PairFit& fit, const AlignScan& src, const Pose2& initial, const ScanAlignmentOptions& o) {
  return fit.inliers >= o.min_inliers &&
         static_cast<double>(fit.inliers) >= o.min_inlier_fraction * static_cast<double>(src.source.size()) &&
         std::hypot(fit.relative.x - initial.x, fit.relative.y - initial.y) <= o.max_shift_m &&
         std::abs(wrap_angle(fit.relative.theta - initial.theta)) <= o.max_shift_rad;
}

// Point-to-line ICP of `src`'s thinned points against `dst`, from `initial` (src in dst's frame),
// Gauss-Newton with a Cauchy kernel; re-associated every iteration.
PairFit register_pair(const AlignScan& src, const AlignScan& dst, const Pose2& initial, double max_m,
                      const ScanAlignmentOptions& o) {
  PairFit fit;
  fit.relative = initial;
  const double s2 = o.kernel_m * o.kernel_m;
  for (int it = 0; it < o.icp_iterations; ++it) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    size_t count = 0;
    const double c = std::cos(fit.relative.theta), s = std::sin(fit.relative.theta);
    for (size_t k = 0; k < src.source.size(); ++k) {
      const Vec2& p = src.source[k];
      const Vec2 q = fit.relative.apply(p);
      const int j = dst.nearest(q, max_m);
      if (j < 0) continue;
      const Vec2& n = dst.normals[static_cast<size_t>(j)];
      // A corner or the other side of a door frame: the walls must agree in direction.
      const Vec2& m = src.source_normals[k];
      if (std::abs(n.x() * (c * m.x() - s * m.y()) + n.y() * (s * m.x() + c * m.y())) < o.min_normal_cos) continue;
      const double r = n.dot(q - dst.points[static_cast<size_t>(j)]);
      const Vec2 dq(-s * p.x() - c * p.y(), c * p.x() - s * p.y());  // d q / d theta
      const Eigen::Vector3d jac(n.x(), n.y(), n.dot(dq));
      const double w = 1.0 / (1.0 + r * r / s2);
      h += w * jac * jac.transpose();
      g += w * jac * r;
      ++count;
    }
    fit.inliers = count;
    fit.hessian = h;
    if (count < 3) return fit;
    // Levenberg damping keeps the unobserved direction (along a corridor) where it is.
    Eigen::Matrix3d damped = h;
    damped.diagonal() += 1e-3 * h.diagonal() + Eigen::Vector3d::Constant(1e-9);
    const Eigen::Vector3d d = -damped.ldlt().solve(g);
    if (!d.allFinite()) return fit;
    fit.relative.x += d.x();
    fit.relative.y += d.y();
    fit.relative.theta = wrap_angle(fit.relative.theta + d.z());
    if (std::hypot(d.x(), d.y()) < 1e-5 && std::abs(d.z()) < 1e-5) break;
  }
  fit.ok = accepted(fit, src, initial, o);
  return fit;
}

// Registration in stages: one ICP run per correspondence distance, each from the last result.
PairFit register_staged(const AlignScan& src, const AlignScan& dst, const Pose2& initial,
                        const ScanAlignmentOptions& o) {
  PairFit fit;
  fit.relative = initial;
  const std::vector<double> stages = o.max_correspondence_m.empty() ? std::vector<double>{0.2} : o.max_correspondence_m;
  for (double max_m : stages) {
    fit = register_pair(src, dst, fit.relative, max_m, o);
    if (fit.inliers < 3) break;
  }
  fit.ok = accepted(fit, src, initial, o);
  return fit;
}

double widest_correspondence(const ScanAlignmentOptions& o) {
  double widest = 0;
  for (double d : o.max_correspondence_m) widest = std::max(widest, d);
  return std::max(widest, 0.05);
}

// Running sums of the differences of a pair set.
struct PairSums {
  double t = 0, t2 = 0, r = 0, r2 = 0, bx = 0, by = 0, bt = 0;
  void add(const Pose2& e) {
    const double tn = std::hypot(e.x, e.y), rn = std::abs(wrap_angle(e.theta));
    t += tn;
    t2 += tn * tn;
    r += rn;
    r2 += rn * rn;
    bx += e.x;
    by += e.y;
    bt += wrap_angle(e.theta);
  }
  void finish(PoseConsistency::Pairs& p) const {
    if (p.registered == 0) return;
    const double m = static_cast<double>(p.registered);
    p.trans_mean_m = t / m;
    p.rot_mean_rad = r / m;
    p.trans_std_m = std::sqrt(std::max(0.0, t2 / m - p.trans_mean_m * p.trans_mean_m));
    p.rot_std_rad = std::sqrt(std::max(0.0, r2 / m - p.rot_mean_rad * p.rot_mean_rad));
    p.bias = Pose2{bx / m, by / m, bt / m};
  }
};

}  // namespace

std::vector<Pose2> align_scans(const std::vector<const std::vector<Vec2>*>& scans, std::vector<Pose2> poses,
                               const std::vector<PoseEdge>& chain, const ScanAlignmentOptions& o,
                               ScanAlignmentStats* stats) {
  const double t0 = thread_cpu_s();
  ScanAlignmentStats st;
  const size_t n = std::min(scans.size(), poses.size());
  if (n < 2 || o.rounds <= 0) {
    if (stats) *stats = st;
    return poses;
  }
  std::vector<AlignScan> prepared;
  prepared.reserve(n);
  for (size_t i = 0; i < n; ++i) prepared.emplace_back(*scans[i], o, widest_correspondence(o));

  const Eigen::Matrix3d regulariser =
      Eigen::Vector3d(o.prior_information_m, o.prior_information_m, o.prior_information_rad).asDiagonal();
  for (int round = 0; round < o.rounds; ++round) {
    const double max_m =
        o.max_correspondence_m.empty()
            ? 0.2
            : o.max_correspondence_m[std::min(o.max_correspondence_m.size() - 1, static_cast<size_t>(round))];
    PoseGraph graph;
    graph.nodes.assign(poses.begin(), poses.begin() + static_cast<std::ptrdiff_t>(n));
    for (const PoseEdge& e : chain) {
      if (e.from >= 0 && e.to >= 0 && static_cast<size_t>(e.from) < n && static_cast<size_t>(e.to) < n)
        graph.edges.push_back(e);
    }
    // Pairs: every scan with its nearest others (by position at the current estimate).
    std::vector<std::pair<int, int>> pairs;
    for (size_t a = 0; a < n; ++a) {
      std::vector<std::pair<double, int>> near;
      for (size_t b = 0; b < n; ++b) {
        if (b == a || static_cast<int>(std::max(a, b) - std::min(a, b)) < o.min_index_gap) continue;
        const double d = std::hypot(poses[a].x - poses[b].x, poses[a].y - poses[b].y);
        if (d <= o.pair_radius_m) near.push_back({d, static_cast<int>(b)});
      }
      std::sort(near.begin(), near.end());
      if (near.size() > o.max_pairs_per_scan) near.resize(o.max_pairs_per_scan);
      for (const auto& [d, b] : near)
        pairs.emplace_back(std::min(static_cast<int>(a), b), std::max(static_cast<int>(a), b));
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    st.pairs += pairs.size();
    for (const auto& [a, b] : pairs) {
      // a's points into b's frame: the edge b -> a.
      const Pose2 initial = poses[static_cast<size_t>(b)].inverse().compose(poses[static_cast<size_t>(a)]);
      const PairFit fit =
          register_pair(prepared[static_cast<size_t>(a)], prepared[static_cast<size_t>(b)], initial, max_m, o);
      if (!fit.ok) continue;
      // The Hessian is over additive (x, y, theta) of the relative pose; the graph's error is the
      // translation in the measurement's frame: Omega = B' H B with B = diag(R(theta), 1).
      Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
      rot(0, 0) = rot(1, 1) = std::cos(fit.relative.theta);
      rot(0, 1) = -std::sin(fit.relative.theta);
      rot(1, 0) = std::sin(fit.relative.theta);
      Eigen::Matrix3d info = rot.transpose() * fit.hessian * rot / (o.point_sigma_m * o.point_sigma_m);
      info *= o.information_scale;
      info += regulariser;
      graph.edges.push_back({b, a, fit.relative, info, true});
      ++st.edges;
    }
    st.iterations += graph.optimize(o.graph_iterations, o.huber_k);
    if (const size_t removed = graph.remove_outliers(o.outlier_sigma); removed > 0) {
      st.removed += removed;
      st.iterations += graph.optimize(o.graph_iterations, o.huber_k);
    }
    std::copy(graph.nodes.begin(), graph.nodes.end(), poses.begin());
    ++st.rounds;
  }
  st.cpu_s = thread_cpu_s() - t0;
  if (stats) *stats = st;
  return poses;
}

ScanRegistration register_scans(const std::vector<Vec2>& source, const std::vector<Vec2>& target, const Pose2& initial,
                                const ScanAlignmentOptions& o) {
  const AlignScan src(source, o, widest_correspondence(o)), dst(target, o, widest_correspondence(o));
  const PairFit fit = register_staged(src, dst, initial, o);
  return {fit.relative, fit.inliers, fit.ok};
}

PoseConsistency pose_consistency(const std::vector<const std::vector<Vec2>*>& scans, const std::vector<Pose2>& poses,
                                 double distance_m, const ScanAlignmentOptions& o, int revisit_min_gap,
                                 double revisit_radius_m) {
  PoseConsistency out;
  const size_t n = std::min(scans.size(), poses.size());
  if (n < 2) return out;
  std::vector<AlignScan> prepared;
  prepared.reserve(n);
  for (size_t i = 0; i < n; ++i) prepared.emplace_back(*scans[i], o, widest_correspondence(o));
  std::vector<double> travelled(n, 0.0);
  for (size_t i = 1; i < n; ++i)
    travelled[i] = travelled[i - 1] + std::hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y);
  // Scan j against scan i from the trajectory's relative pose; the difference, or none.
  auto difference = [&](size_t i, size_t j, PoseConsistency::Pairs& p, PairSums& sums) {
    ++p.pairs;
    const Pose2 rel = poses[i].inverse().compose(poses[j]);
    const PairFit fit = register_staged(prepared[j], prepared[i], rel, o);
    if (!fit.ok) return;
    ++p.registered;
    sums.add(rel.inverse().compose(fit.relative));
  };
  PairSums consecutive, by_distance, round_trip;
  for (size_t i = 0; i + 1 < n; ++i) {
    difference(i, i + 1, out.consecutive, consecutive);
    const Pose2 rel = poses[i].inverse().compose(poses[i + 1]);
    ++out.round_trip.pairs;
    const PairFit forward = register_staged(prepared[i + 1], prepared[i], rel, o);
    const PairFit backward = register_staged(prepared[i], prepared[i + 1], rel.inverse(), o);
    if (forward.ok && backward.ok) {
      ++out.round_trip.registered;
      round_trip.add(forward.relative.compose(backward.relative));
    }
  }
  size_t j = 0;
  for (size_t i = 0; i < n; ++i) {
    j = std::max(j, i + 1);
    while (j < n && travelled[j] - travelled[i] < distance_m) ++j;
    if (j >= n) break;
    difference(i, j, out.by_distance, by_distance);
  }
  PairSums revisits;
  for (size_t i = 0; i < n; ++i) {
    size_t best = n;
    double best_d = revisit_radius_m;
    for (size_t k = i + static_cast<size_t>(std::max(1, revisit_min_gap)); k < n; ++k) {
      const double d = std::hypot(poses[k].x - poses[i].x, poses[k].y - poses[i].y);
      if (d <= best_d) {
        best_d = d;
        best = k;
      }
    }
    if (best < n) difference(i, best, out.revisits, revisits);
  }
  revisits.finish(out.revisits);
  consecutive.finish(out.consecutive);
  by_distance.finish(out.by_distance);
  round_trip.finish(out.round_trip);
  return out;
}

}  // namespace fog::reconstruction
