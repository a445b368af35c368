#include "fog/reconstruction/pose_graph.hpp"

#include <cmath>
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace fog::reconstruction {
namespace {

constexpr double kAnchorWeight = 1e9;  // holds node 0 where it is (gauge freedom)
constexpr double kConvergedUpdate = 1e-6;

Eigen::Matrix2d rot(double t) {
  Eigen::Matrix2d r;
  r << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
  return r;
}

Eigen::Vector3d edge_error(const PoseEdge& e, const Pose2& xi, const Pose2& xj) {
  const Eigen::Matrix2d ri = rot(xi.theta), rz = rot(e.measurement.theta);
  const Eigen::Vector2d dt(xj.x - xi.x, xj.y - xi.y);
  Eigen::Vector3d err;
  err.head<2>() = rz.transpose() * (ri.transpose() * dt - Eigen::Vector2d(e.measurement.x, e.measurement.y));
  err.z() = wrap_angle(xj.theta - xi.theta - e.measurement.theta);
  return err;
}

}  // namespace

double PoseGraph::chi2() const {
  double sum = 0;
  for (const auto& e : edges) {
    const Eigen::Vector3d err = edge_error(e, nodes[static_cast<size_t>(e.from)], nodes[static_cast<size_t>(e.to)]);
    sum += err.dot(e.information * err);
  }
  return sum;
}

size_t PoseGraph::remove_outliers(double max_sigma) {
  const size_t before = edges.size();
  std::erase_if(edges, [&](const PoseEdge& e) {
    if (!e.robust) return false;
    const Eigen::Vector3d err = edge_error(e, nodes[static_cast<size_t>(e.from)], nodes[static_cast<size_t>(e.to)]);
    return std::sqrt(err.dot(e.information * err)) > max_sigma;
  });
  return before - edges.size();
}

int PoseGraph::optimize(int max_iterations, double huber_k) {
  const int n = static_cast<int>(nodes.size());
  if (n < 2 || edges.empty()) return 0;
  int it = 0;
  for (; it < max_iterations; ++it) {
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(edges.size() * 36 + 3);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * n);
    for (const auto& e : edges) {
      const Pose2& xi = nodes[static_cast<size_t>(e.from)];
      const Pose2& xj = nodes[static_cast<size_t>(e.to)];
      const Eigen::Matrix2d ri = rot(xi.theta), rz = rot(e.measurement.theta);
      const Eigen::Vector2d dt(xj.x - xi.x, xj.y - xi.y);
      // Error of the edge: t2v(Z^-1 Xi^-1 Xj).
      const Eigen::Vector3d err = edge_error(e, xi, xj);
      Eigen::Matrix2d dri;  // d R_i^T / d theta_i
      dri << -std::sin(xi.theta), std::cos(xi.theta), -std::cos(xi.theta), -std::sin(xi.theta);
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero(), bj = Eigen::Matrix3d::Zero();
      a.block<2, 2>(0, 0) = -rz.transpose() * ri.transpose();
      a.block<2, 1>(0, 2) = rz.transpose() * dri * dt;
      a(2, 2) = -1;
      bj.block<2, 2>(0, 0) = rz.transpose() * ri.transpose();
      bj(2, 2) = 1;
      double w = 1.0;
      if (e.robust) {
        double r = std::sqrt(err.dot(e.information * err));
        if (r > huber_k) w = huber_k / r;
      }
      const Eigen::Matrix3d omega = w * e.information;
      const Eigen::Matrix3d hii = a.transpose() * omega * a, hij = a.transpose() * omega * bj,
                            hjj = bj.transpose() * omega * bj;
      b.segment<3>(3 * e.from) += a.transpose() * omega * err;
      b.segment<3>(3 * e.to) += bj.transpose() * omega * err;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          triplets.emplace_back(3 * e.from + r, 3 * e.from + c, hii(r, c));
          triplets.emplace_back(3 * e.from + r, 3 * e.to + c, hij(r, c));
          triplets.emplace_back(3 * e.to + r, 3 * e.from + c, hij(c, r));
          triplets.emplace_back(3 * e.to + r, 3 * e.to + c, hjj(r, c));
        }
      }
    }
    for (int k = 0; k < 3; ++k) triplets.emplace_back(k, k, kAnchorWeight);
    Eigen::SparseMatrix<double> h(3 * n, 3 * n);
    h.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(h);
    if (solver.info() != Eigen::Success) break;
    Eigen::VectorXd dx = solver.solve(-b);
    if (solver.info() != Eigen::Success || !dx.allFinite()) break;
    for (int k = 0; k < n; ++k) {
      auto& p = nodes[static_cast<size_t>(k)];
      p.x += dx[3 * k];
      p.y += dx[3 * k + 1];
      p.theta = wrap_angle(p.theta + dx[3 * k + 2]);
    }
    if (dx.lpNorm<Eigen::Infinity>() < kConvergedUpdate) {
      ++it;
      break;
    }
  }
  return it;
}

}  // namespace fog::reconstruction
