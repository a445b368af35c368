// NDT scan matching after Biber and Strasser (IROS 2003): the reference scan becomes four
// overlapping grids of normal distributions; the score of a pose is the sum of the Gaussians at the
// transformed scan points; Newton's method with the analytic gradient and Hessian maximises it.
#include <algorithm>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "fog/reconstruction/localization.hpp"

namespace fog::reconstruction {
namespace {

constexpr double kMaxStepCells = 0.5;            // a Newton step moves at most half a cell
constexpr double kMaxStepRad = 0.25;             // and turns at most ~15 deg
constexpr int kBacktrackSteps = 6;               // halvings of a step that lowered the score
constexpr double kMinCurvature = 1e-6;           // Hessian eigenvalue floor when forcing definiteness
constexpr size_t kSearchThinning = 3;            // every third point scores a search candidate
constexpr size_t kSearchStarts = 8;              // Newton runs from the best few candidates
constexpr double kSearchSeparationSteps = 1.01;  // not a translation neighbour at the same heading

struct Cell {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d inv_cov = Eigen::Matrix2d::Zero();
  bool valid = false;
};

struct Grid {
  double origin_x = 0, origin_y = 0;  // corner of cell (0, 0)
  int nx = 0, ny = 0;
  std::vector<Cell> cells;
  const Cell* at(double x, double y, double inv_size) const {
    int ix = static_cast<int>(std::floor((x - origin_x) * inv_size));
    int iy = static_cast<int>(std::floor((y - origin_y) * inv_size));
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) return nullptr;
    const Cell& c = cells[static_cast<size_t>(iy) * nx + ix];
    return c.valid ? &c : nullptr;
  }
};

}  // namespace

struct NdtGrid::Impl {
  double size = 1;
  double inv_size = 1;
  Grid grids[4];
};

NdtGrid::NdtGrid(const std::vector<Vec2>& reference, double cell_size_m, const NdtOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->size = cell_size_m;
  impl_->inv_size = 1.0 / cell_size_m;
  if (reference.empty()) return;
  Eigen::AlignedBox2d box;
  for (const auto& p : reference) box.extend(p);
  const double min_x = box.min().x(), min_y = box.min().y(), max_x = box.max().x(), max_y = box.max().y();
  const double shifts[4][2] = {{0, 0}, {0.5, 0}, {0, 0.5}, {0.5, 0.5}};
  struct Acc {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d sq = Eigen::Matrix2d::Zero();
    int n = 0;
  };
  for (int g = 0; g < 4; ++g) {
    Grid& grid = impl_->grids[g];
    grid.origin_x = min_x - cell_size_m * (1.0 - shifts[g][0]);
    grid.origin_y = min_y - cell_size_m * (1.0 - shifts[g][1]);
    grid.nx = static_cast<int>(std::ceil((max_x - grid.origin_x) * impl_->inv_size)) + 1;
    grid.ny = static_cast<int>(std::ceil((max_y - grid.origin_y) * impl_->inv_size)) + 1;
    std::vector<Acc> acc(static_cast<size_t>(grid.nx) * grid.ny);
    for (const auto& p : reference) {
      int ix = static_cast<int>(std::floor((p.x() - grid.origin_x) * impl_->inv_size));
      int iy = static_cast<int>(std::floor((p.y() - grid.origin_y) * impl_->inv_size));
      auto& a = acc[static_cast<size_t>(iy) * grid.nx + ix];
      a.sum += p;
      a.sq += p * p.transpose();
      ++a.n;
    }
    grid.cells.resize(acc.size());
    for (size_t i = 0; i < acc.size(); ++i) {
      const auto& a = acc[i];
      if (a.n < options.min_points_per_cell) continue;
      Eigen::Vector2d mean = a.sum / a.n;
      Eigen::Matrix2d cov = (a.sq - a.n * mean * mean.transpose()) / (a.n - 1);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
      Eigen::Vector2d ev = eig.eigenvalues();
      const double sigma = std::max(options.min_sigma_m, options.min_sigma_cell_ratio * cell_size_m);
      double floor = std::max(ev.maxCoeff() * options.min_eigen_ratio, sigma * sigma);
      ev = ev.cwiseMax(floor);
      Cell& c = grid.cells[i];
      c.mean = mean;
      c.inv_cov = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
      c.valid = true;
    }
  }
}

NdtGrid::~NdtGrid() = default;
NdtGrid::NdtGrid(NdtGrid&&) noexcept = default;
NdtGrid& NdtGrid::operator=(NdtGrid&&) noexcept = default;
double NdtGrid::cell_size_m() const { return impl_->size; }

double NdtGrid::score(const std::vector<Vec2>& scan, const Pose2& pose, Eigen::Vector3d* gradient,
                      Eigen::Matrix3d* hessian, size_t* inside) const {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  double total = 0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  size_t in = 0;
  const bool derivatives = gradient || hessian;
  for (const auto& p : scan) {
    const double x = p.x(), y = p.y();
    const Eigen::Vector2d q(c * x - s * y + pose.x, s * x + c * y + pose.y);
    // d q / d theta and d^2 q / d theta^2; d q / d(x, y) is the identity.
    const Eigen::Vector2d dq(-s * x - c * y, c * x - s * y);
    const Eigen::Vector2d ddq(-c * x + s * y, -s * x - c * y);
    bool any = false;
    for (const auto& grid : impl_->grids) {
      const Cell* cell = grid.at(q.x(), q.y(), impl_->inv_size);
      if (!cell) continue;
      any = true;
      const Eigen::Vector2d d = q - cell->mean;
      const Eigen::Vector2d ad = cell->inv_cov * d;
      const double e = std::exp(-0.5 * d.dot(ad));
      total += e;
      if (!derivatives) continue;
      // score term e = exp(-d'Ad/2): de/dp_j = -e d'A J_j,
      // d2e/dp_j dp_k = e [(d'A J_j)(d'A J_k) - J_k'A J_j - d'A d2q/dp_j dp_k].
      const Eigen::Vector3d dad(ad.x(), ad.y(), ad.dot(dq));  // d'A J for J = [I | dq]
      g -= e * dad;
      Eigen::Matrix3d jaj;
      const Eigen::Vector2d adq = cell->inv_cov * dq;
      jaj << cell->inv_cov(0, 0), cell->inv_cov(0, 1), adq.x(), cell->inv_cov(1, 0), cell->inv_cov(1, 1), adq.y(),
          adq.x(), adq.y(), dq.dot(adq);
      Eigen::Matrix3d term = dad * dad.transpose() - jaj;
      term(2, 2) -= ad.dot(ddq);
      h += e * term;
    }
    if (any) ++in;
  }
  if (gradient) *gradient = g;
  if (hessian) *hessian = h;
  if (inside) *inside = in;
  return total;
}

NdtMatch NdtGrid::match(const std::vector<Vec2>& scan, const Pose2& initial, const NdtOptions& options) const {
  NdtMatch out;
  out.pose = initial;
  if (scan.empty()) return out;
  Pose2 pose = initial;
  Eigen::Vector3d g;
  Eigen::Matrix3d h;
  double current = score(scan, pose, &g, &h);
  for (int it = 0; it < options.max_iterations; ++it) {
    ++out.iterations;
    // Maximising the score = minimising its negative, whose Hessian is -h; force it positive
    // definite by shifting the eigenvalues (Biber and Strasser: "increase lambda until it is").
    Eigen::Matrix3d m = -h;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
    double lowest = eig.eigenvalues().minCoeff();
    double floor = std::max(kMinCurvature, 1e-3 * std::abs(eig.eigenvalues().maxCoeff()));
    if (lowest < floor) m += (floor - lowest) * Eigen::Matrix3d::Identity();
    Eigen::Vector3d step = m.ldlt().solve(g);  // Newton step for -score: -(-h)^-1 (-g)
    double limit_t = kMaxStepCells * impl_->size;
    double t_len = std::hypot(step.x(), step.y());
    if (t_len > limit_t) step *= limit_t / t_len;
    if (std::abs(step.z()) > kMaxStepRad) step *= kMaxStepRad / std::abs(step.z());
    Pose2 candidate;
    double next = current;
    bool improved = false;
    for (int b = 0; b < kBacktrackSteps; ++b) {
      candidate = {pose.x + step.x(), pose.y + step.y(), wrap_angle(pose.theta + step.z())};
      next = score(scan, candidate);
      if (next >= current) {
        improved = true;
        break;
      }
      step *= 0.5;
    }
    if (!improved) {
      out.converged = true;  // no ascent direction left at this resolution
      break;
    }
    pose = candidate;
    current = score(scan, pose, &g, &h);
    if (std::hypot(step.x(), step.y()) < options.converged_step_m && std::abs(step.z()) < options.converged_step_rad) {
      out.converged = true;
      break;
    }
  }
  size_t inside = 0;
  out.pose = pose;
  out.score = score(scan, pose, nullptr, nullptr, &inside);
  out.score_per_point = out.score / (4.0 * static_cast<double>(scan.size()));
  out.overlap = static_cast<double>(inside) / static_cast<double>(scan.size());
  return out;
}

NdtPyramid::NdtPyramid(const std::vector<Vec2>& reference, const NdtOptions& options) : options_(options) {
  for (double s : options.cell_sizes_m) levels_.emplace_back(reference, s, options);
}

NdtMatch NdtPyramid::match(const std::vector<Vec2>& scan, const Pose2& initial, size_t first_level) const {
  NdtMatch m;
  m.pose = initial;
  int its = 0;
  for (size_t l = first_level; l < levels_.size(); ++l) {
    m = levels_[l].match(scan, m.pose, options_);
    its += m.iterations;
  }
  m.iterations = its;
  return m;
}

NdtMatch NdtPyramid::search(const std::vector<Vec2>& scan, const Pose2& center, const SearchWindow& w) const {
  NdtMatch result;
  result.pose = center;
  if (levels_.empty() || scan.empty()) return result;
  std::vector<Vec2> thin;
  for (size_t i = 0; i < scan.size(); i += kSearchThinning) thin.push_back(scan[i]);
  struct Start {
    double score;
    Pose2 pose;
  };
  std::vector<Start> all;
  const NdtGrid& coarse = levels_.front();
  const int nt = w.step_m > 0 ? static_cast<int>(std::round(w.half_width_m / w.step_m)) : 0;
  const int nr = w.step_rad > 0 ? static_cast<int>(std::round(w.half_angle_rad / w.step_rad)) : 0;
  // A full circle of headings must not visit +-pi twice.
  const int nr_high = (w.step_rad > 0 && (2 * nr + 1) * w.step_rad > 2 * M_PI + 1e-9) ? nr - 1 : nr;
  all.reserve(static_cast<size_t>((2 * nt + 1) * (2 * nt + 1) * (nr + nr_high + 1)));
  for (int r = -nr; r <= nr_high; ++r) {
    for (int ix = -nt; ix <= nt; ++ix) {
      for (int iy = -nt; iy <= nt; ++iy) {
        Pose2 p{center.x + ix * w.step_m, center.y + iy * w.step_m, wrap_angle(center.theta + r * w.step_rad)};
        all.push_back({coarse.score(thin, p), p});
      }
    }
  }
  std::sort(all.begin(), all.end(), [](const Start& a, const Start& b) { return a.score > b.score; });
  // The best few candidates, skipping translation neighbours (same heading) of one already taken:
  // they score almost as high and descend into the same basin. Heading neighbours are kept: on
  // the blurry coarse grid the true basin is often a heading step away from the best score.
  std::vector<Start> best;
  const double min_dt = kSearchSeparationSteps * w.step_m, min_dr = 0.5 * w.step_rad;
  for (const auto& c : all) {
    if (best.size() >= kSearchStarts) break;
    bool distinct = true;
    for (const auto& b : best) {
      if (std::hypot(c.pose.x - b.pose.x, c.pose.y - b.pose.y) < min_dt &&
          std::abs(wrap_angle(c.pose.theta - b.pose.theta)) < min_dr) {
        distinct = false;
        break;
      }
    }
    if (distinct) best.push_back(c);
  }
  result.score = -1;
  for (const auto& start : best) {
    NdtMatch m = match(scan, start.pose);
    if (m.score > result.score) result = m;
  }
  return result;
}

NdtMatch ndt_match(const std::vector<Vec2>& reference, const std::vector<Vec2>& scan, const Pose2& initial,
                   const NdtOptions& options) {
  NdtMatch result;
  result.pose = initial;
  int iterations = 0;
  for (double size : options.cell_sizes_m) {
    NdtGrid grid(reference, size, options);
    result = grid.match(scan, result.pose, options);
    iterations += result.iterations;
  }
  result.iterations = iterations;
  return result;
}

}  // namespace fog::reconstruction
