#include "fog/calibration/homography.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <fmt/format.h>

namespace fog::calibration {
namespace {

// Hartley normalisation: centroid to the origin, mean distance sqrt(2).
Mat3 normalising_transform(const std::vector<Vec2>& pts, const std::vector<size_t>& idx) {
  Vec2 c = Vec2::Zero();
  for (size_t i : idx) c += pts[i];
  c /= static_cast<double>(idx.size());
  double mean_dist = 0;
  for (size_t i : idx) mean_dist += (pts[i] - c).norm();
  mean_dist /= static_cast<double>(idx.size());
  const double s = mean_dist > 0 ? std::sqrt(2.0) / mean_dist : 1.0;
  Mat3 t;
  t << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return t;
}

Vec2 xform(const Mat3& h, const Vec2& p) {
  const Vec3 q = h * Vec3(p.x(), p.y(), 1.0);
  return q.head<2>() / q.z();
}

// DLT on a subset; returns false when the system is rank-deficient (degenerate configuration).
bool dlt(const std::vector<Vec2>& src, const std::vector<Vec2>& dst, const std::vector<size_t>& idx, Mat3& out) {
  const Mat3 ts = normalising_transform(src, idx);
  const Mat3 td = normalising_transform(dst, idx);
  Eigen::MatrixXd a(2 * std::max<size_t>(idx.size(), 5), 9);
  a.setZero();  // a 4-point set gets a zero row so the SVD returns a full 9x9 V
  for (size_t k = 0; k < idx.size(); ++k) {
    const Vec2 s = xform(ts, src[idx[k]]);
    const Vec2 d = xform(td, dst[idx[k]]);
    const double x = s.x(), y = s.y(), u = d.x(), v = d.y();
    a.row(2 * k) << -x, -y, -1, 0, 0, 0, u * x, u * y, u;
    a.row(2 * k + 1) << 0, 0, 0, -x, -y, -1, v * x, v * y, v;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  // A unique solution needs a one-dimensional null space: the second-smallest singular value must
  // stand clear of zero.
  if (sv(7) < 1e-9 * sv(0)) return false;
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Mat3 hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Mat3 full = td.inverse() * hn * ts;
  if (std::abs(full(2, 2)) < 1e-12) return false;
  full /= full(2, 2);
  if (!full.allFinite()) return false;
  out = full;
  return true;
}

bool three_collinear(const Vec2& a, const Vec2& b, const Vec2& c, double tol_m2) {
  const Vec2 u = b - a, v = c - a;
  return std::abs(u.x() * v.y() - u.y() * v.x()) < tol_m2;
}

bool minimal_set_ok(const std::vector<Vec2>& pts, const std::vector<size_t>& s, double tol_m2) {
  for (size_t i = 0; i < 4; ++i)
    for (size_t j = i + 1; j < 4; ++j)
      for (size_t k = j + 1; k < 4; ++k)
        if (three_collinear(pts[s[i]], pts[s[j]], pts[s[k]], tol_m2)) return false;
  return true;
}

// Levenberg-Marquardt on the 8 free entries of H (h22 = 1), minimising the summed squared transfer
// error in dst. Analytic Jacobian; the problem is tiny (<= a few dozen points).
Mat3 refine(const std::vector<Vec2>& src, const std::vector<Vec2>& dst, const std::vector<size_t>& idx, Mat3 h,
            int max_iterations) {
  using Vec8 = Eigen::Matrix<double, 8, 1>;
  using Mat8 = Eigen::Matrix<double, 8, 8>;
  auto cost = [&](const Mat3& m) {
    double c = 0;
    for (size_t i : idx) c += (xform(m, src[i]) - dst[i]).squaredNorm();
    return c;
  };
  double lambda = 1e-3;
  double current = cost(h);
  for (int it = 0; it < max_iterations; ++it) {
    Mat8 jtj = Mat8::Zero();
    Vec8 jtr = Vec8::Zero();
    for (size_t i : idx) {
      const double x = src[i].x(), y = src[i].y();
      const double nu = h(0, 0) * x + h(0, 1) * y + h(0, 2);
      const double nv = h(1, 0) * x + h(1, 1) * y + h(1, 2);
      const double w = h(2, 0) * x + h(2, 1) * y + h(2, 2);
      const double u = nu / w, v = nv / w;
      Eigen::Matrix<double, 2, 8> j;
      j << x / w, y / w, 1 / w, 0, 0, 0, -u * x / w, -u * y / w,  //
          0, 0, 0, x / w, y / w, 1 / w, -v * x / w, -v * y / w;
      const Vec2 r(u - dst[i].x(), v - dst[i].y());
      jtj += j.transpose() * j;
      jtr += j.transpose() * r;
    }
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Mat8 a = jtj;
      a.diagonal() *= (1.0 + lambda);
      const Vec8 step = a.ldlt().solve(-jtr);
      if (!step.allFinite()) break;
      Mat3 cand = h;
      cand(0, 0) += step(0);
      cand(0, 1) += step(1);
      cand(0, 2) += step(2);
      cand(1, 0) += step(3);
      cand(1, 1) += step(4);
      cand(1, 2) += step(5);
      cand(2, 0) += step(6);
      cand(2, 1) += step(7);
      const double c = cost(cand);
      if (c < current) {
        const double gain = current - c;
        h = cand;
        current = c;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (gain < 1e-16 + 1e-12 * current) return h;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return h;
}

}  // namespace

Vec2 apply_homography(const Mat3& h, const Vec2& p) {
  const Vec3 q = h * Vec3(p.x(), p.y(), 1.0);
  if (std::abs(q.z()) < 1e-15) {
    return Vec2(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN());
  }
  return q.head<2>() / q.z();
}

Status check_homography_points(const std::vector<Vec2>& points, const HomographyOptions& options,
                               const std::string& what) {
  if (points.size() < 4) {
    return Error(fmt::format("{}: a homography needs at least 4 points, got {}", what, points.size()));
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) return Error(fmt::format("{}: point {} is not finite", what, i));
    for (size_t j = i + 1; j < points.size(); ++j) {
      if ((points[i] - points[j]).norm() < options.min_point_separation_m) {
        return Error(fmt::format("{}: points {} and {} coincide (closer than {:.0f} mm)", what, i, j,
                                 options.min_point_separation_m * 1e3));
      }
    }
  }
  Vec2 c = Vec2::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : points) cov += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const double small = std::sqrt(std::max(es.eigenvalues()(0), 0.0));
  const double large = std::sqrt(std::max(es.eigenvalues()(1), 0.0));
  if (large <= 0 || small < options.min_spread_ratio * large) {
    return Error(
        fmt::format("{}: the {} points are (nearly) collinear (spread ratio {:.3f} < {:.3f}); "
                    "spread them over the whole film",
                    what, points.size(), large > 0 ? small / large : 0.0, options.min_spread_ratio));
  }
  return Status::Ok();
}

Result<Mat3> homography_dlt(const std::vector<Vec2>& src, const std::vector<Vec2>& dst) {
  if (src.size() != dst.size()) {
    return Error(fmt::format("homography: {} source points but {} destination points", src.size(), dst.size()));
  }
  HomographyOptions opt;
  if (auto s = check_homography_points(src, opt, "scan-plane points"); !s) return s.error();
  if (auto s = check_homography_points(dst, opt, "film points"); !s) return s.error();
  std::vector<size_t> idx(src.size());
  std::iota(idx.begin(), idx.end(), size_t{0});
  Mat3 h;
  if (!dlt(src, dst, idx, h)) return Error("homography: degenerate point configuration");
  return h;
}

Result<HomographyFit> fit_homography(const std::vector<Vec2>& src, const std::vector<Vec2>& dst,
                                     const HomographyOptions& options) {
  if (src.size() != dst.size()) {
    return Error(fmt::format("homography: {} source points but {} destination points", src.size(), dst.size()));
  }
  if (auto s = check_homography_points(src, options, "scan-plane points"); !s) return s.error();
  if (auto s = check_homography_points(dst, options, "film points"); !s) return s.error();
  const size_t n = src.size();
  // Collinearity tolerance of a minimal set: a triangle area under 0.5 % of the squared extent.
  auto collinear_tolerance = [n](const std::vector<Vec2>& pts) {
    double extent = 0;
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j) extent = std::max(extent, (pts[i] - pts[j]).norm());
    return 0.5e-2 * extent * extent;
  };
  const double tol_src_m2 = collinear_tolerance(src);
  const double tol_dst_m2 = collinear_tolerance(dst);
  const double thr2 = options.inlier_threshold_m * options.inlier_threshold_m;

  // MSAC score: inliers cost their squared error, outliers the threshold; lower is better.
  std::vector<size_t> best_inliers;
  double best_score = std::numeric_limits<double>::infinity();
  auto evaluate = [&](const std::vector<size_t>& set) {
    if (!minimal_set_ok(src, set, tol_src_m2) || !minimal_set_ok(dst, set, tol_dst_m2)) return;
    Mat3 h;
    if (!dlt(src, dst, set, h)) return;
    double score = 0;
    std::vector<size_t> inl;
    for (size_t i = 0; i < n; ++i) {
      const double e2 = (xform(h, src[i]) - dst[i]).squaredNorm();
      if (std::isfinite(e2) && e2 < thr2) {
        score += e2;
        inl.push_back(i);
      } else {
        score += thr2;
      }
    }
    if (inl.size() > best_inliers.size() || (inl.size() == best_inliers.size() && score < best_score)) {
      best_inliers = std::move(inl);
      best_score = score;
    }
  };

  // Number of 4-subsets; enumerate them all when affordable (9 targets: 126 sets).
  const double combos = static_cast<double>(n) * (n - 1) * (n - 2) * (n - 3) / 24.0;
  if (combos <= options.max_enumerated_sets) {
    std::vector<size_t> set(4);
    for (set[0] = 0; set[0] < n; ++set[0])
      for (set[1] = set[0] + 1; set[1] < n; ++set[1])
        for (set[2] = set[1] + 1; set[2] < n; ++set[2])
          for (set[3] = set[2] + 1; set[3] < n; ++set[3]) evaluate(set);
  } else {
    std::mt19937 rng(options.seed);
    std::uniform_int_distribution<size_t> pick(0, n - 1);
    for (int it = 0; it < options.max_random_samples; ++it) {
      std::vector<size_t> set;
      while (set.size() < 4) {
        const size_t k = pick(rng);
        if (std::find(set.begin(), set.end(), k) == set.end()) set.push_back(k);
      }
      evaluate(set);
    }
  }
  if (best_inliers.size() < 4) {
    return Error(
        fmt::format("homography: no 4 targets agree within {:.0f} mm; the touches do not fit one "
                    "plane mapping (wrong targets touched, or the scanner moved during calibration)",
                    options.inlier_threshold_m * 1e3));
  }

  // Refit on the inliers, refine, and re-grow the inlier set once with the refined model.
  Mat3 h;
  std::vector<size_t> inliers = best_inliers;
  for (int round = 0; round < 2; ++round) {
    if (!dlt(src, dst, inliers, h)) return Error("homography: the inlier targets are degenerate");
    h = refine(src, dst, inliers, h, options.max_refine_iterations);
    std::vector<size_t> grown;
    for (size_t i = 0; i < n; ++i)
      if ((xform(h, src[i]) - dst[i]).squaredNorm() < thr2) grown.push_back(i);
    if (grown == inliers || grown.size() < 4) break;
    inliers = grown;
  }
  std::vector<Vec2> inlier_src;
  for (size_t i : inliers) inlier_src.push_back(src[i]);
  if (auto s = check_homography_points(inlier_src, options, "inlier targets"); !s) return s.error();

  HomographyFit fit;
  fit.h = h / h(2, 2);
  fit.inlier.assign(n, false);
  for (size_t i : inliers) fit.inlier[i] = true;
  double sum2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const double e = (xform(fit.h, src[i]) - dst[i]).norm();
    fit.residual_m.push_back(e);
    if (fit.inlier[i]) {
      sum2 += e * e;
      fit.max_inlier_m = std::max(fit.max_inlier_m, e);
    } else {
      fit.rejected.push_back(i);
    }
  }
  fit.rms_m = std::sqrt(sum2 / static_cast<double>(inliers.size()));
  return fit;
}

}  // namespace fog::calibration
