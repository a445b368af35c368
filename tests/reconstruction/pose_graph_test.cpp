// The pose graph on a synthetic loop: noisy odometry edges drift, loop-closure edges pull the
// chain back; the optimised poses must be closer to the truth than the odometry chain.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fog/reconstruction/localization.hpp"
#include "fog/reconstruction/pose_graph.hpp"

namespace fog::reconstruction {
namespace {

Pose2 between(const Pose2& a, const Pose2& b) { return a.inverse().compose(b); }

// A 10 x 6 m rectangle walked twice, a node every 0.5 m, turning at the corners.
std::vector<Pose2> loop_truth() {
  std::vector<Pose2> out;
  const double w = 10, h = 6, step = 0.5;
  for (int lap = 0; lap < 2; ++lap) {
    for (int side = 0; side < 4; ++side) {
      const double len = side % 2 == 0 ? w : h;
      const double heading = side * M_PI / 2;
      const Vec2 start = side == 0 ? Vec2(0, 0) : side == 1 ? Vec2(w, 0) : side == 2 ? Vec2(w, h) : Vec2(0, h);
      for (double s = 0; s < len - 1e-9; s += step) {
        out.push_back({start.x() + s * std::cos(heading), start.y() + s * std::sin(heading), wrap_angle(heading)});
      }
    }
  }
  return out;
}

Eigen::Matrix3d information(double sigma_m, double sigma_rad) {
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info(0, 0) = info(1, 1) = 1 / (sigma_m * sigma_m);
  info(2, 2) = 1 / (sigma_rad * sigma_rad);
  return info;
}

Pose2 noisy(const Pose2& p, std::mt19937& rng, double sigma_m, double sigma_rad) {
  std::normal_distribution<double> n(0.0, 1.0);
  return {p.x + sigma_m * n(rng), p.y + sigma_m * n(rng), wrap_angle(p.theta + sigma_rad * n(rng))};
}

struct Loop {
  std::vector<Pose2> truth;
  PoseGraph graph;
  std::vector<Pose2> chain;  // odometry integrated from node 0
};

Loop make_loop(unsigned seed, bool with_outlier) {
  Loop l;
  l.truth = loop_truth();
  std::mt19937 rng(seed);
  const double odo_m = 0.01, odo_rad = 0.004, loop_m = 0.02, loop_rad = 0.005;
  l.chain.push_back(l.truth[0]);
  for (size_t i = 1; i < l.truth.size(); ++i) {
    const Pose2 z = noisy(between(l.truth[i - 1], l.truth[i]), rng, odo_m, odo_rad);
    l.graph.edges.push_back({static_cast<int>(i - 1), static_cast<int>(i), z, information(odo_m, odo_rad), false});
    l.chain.push_back(l.chain.back().compose(z));
  }
  // The second lap sees the first: a loop edge every 4th node of the second lap.
  const size_t lap = l.truth.size() / 2;
  for (size_t i = lap; i < l.truth.size(); i += 4) {
    const Pose2 z = noisy(between(l.truth[i - lap], l.truth[i]), rng, loop_m, loop_rad);
    l.graph.edges.push_back({static_cast<int>(i - lap), static_cast<int>(i), z, information(loop_m, loop_rad), true});
  }
  if (with_outlier) {  // a false loop closure 3 m and 1 rad off
    const Pose2 z = between(l.truth[5], l.truth[lap + 20]).compose({3.0, 0.0, 1.0});
    l.graph.edges.push_back({5, static_cast<int>(lap + 20), z, information(loop_m, loop_rad), true});
  }
  l.graph.nodes = l.chain;
  return l;
}

double position_rms(const std::vector<Pose2>& est, const std::vector<Pose2>& truth) {
  double sq = 0;
  for (size_t i = 0; i < est.size(); ++i) sq += std::pow(est[i].x - truth[i].x, 2) + std::pow(est[i].y - truth[i].y, 2);
  return std::sqrt(sq / static_cast<double>(est.size()));
}

TEST(PoseGraphTest, LoopClosuresBeatTheOdometryChain) {
  double chain_sum = 0, optimised_sum = 0;
  const unsigned seeds = 8;
  for (unsigned seed = 1; seed <= seeds; ++seed) {
    Loop l = make_loop(seed, false);
    const double chi2_before = l.graph.chi2();
    const int iterations = l.graph.optimize(20);
    const double chain_error = position_rms(l.chain, l.truth);
    const double optimised_error = position_rms(l.graph.nodes, l.truth);
    std::printf(
        "seed %u: %zu nodes, %zu edges; odometry chain %.3f m RMS, optimised %.3f m RMS "
        "(chi2 %.0f -> %.0f, %d iterations)\n",
        seed, l.graph.nodes.size(), l.graph.edges.size(), chain_error, optimised_error, chi2_before, l.graph.chi2(),
        iterations);
    chain_sum += chain_error;
    optimised_sum += optimised_error;
    EXPECT_LT(optimised_error, 0.1);
    EXPECT_LT(l.graph.chi2(), chi2_before);
    // The gauge: node 0 stays where it was.
    EXPECT_NEAR(l.graph.nodes[0].x, l.truth[0].x, 1e-6);
    EXPECT_NEAR(l.graph.nodes[0].theta, l.truth[0].theta, 1e-6);
    // Also in the alignment-free measure used for the logs.
    TrajectoryErrors e = compare_trajectories(l.graph.nodes, l.truth);
    EXPECT_LT(e.ate_rms_m, 0.1);
  }
  std::printf("mean over %u seeds: odometry chain %.3f m, optimised %.3f m\n", seeds, chain_sum / seeds,
              optimised_sum / seeds);
  EXPECT_LT(optimised_sum, 0.4 * chain_sum);
}

TEST(PoseGraphTest, RobustEdgesLimitAFalseLoopClosure) {
  Loop clean = make_loop(4, false);
  clean.graph.optimize(30);
  const double clean_error = position_rms(clean.graph.nodes, clean.truth);
  Loop l = make_loop(4, true);
  l.graph.optimize(30);
  const double huber_error = position_rms(l.graph.nodes, l.truth);
  const size_t removed = l.graph.remove_outliers(10.0);
  l.graph.optimize(30);
  const double error = position_rms(l.graph.nodes, l.truth);
  std::printf(
      "one false loop edge (3 m, 1 rad off): Huber only %.3f m RMS, after removing %zu outlier(s) %.3f m "
      "(without the false edge %.3f m, chain %.3f m)\n",
      huber_error, removed, error, clean_error, position_rms(l.chain, l.truth));
  EXPECT_EQ(removed, 1u);
  EXPECT_LT(error, clean_error + 0.005);
}

TEST(PoseGraphTest, ConsistentGraphIsAFixedPoint) {
  std::vector<Pose2> truth = loop_truth();
  PoseGraph g;
  g.nodes = truth;
  for (size_t i = 1; i < truth.size(); ++i) {
    g.edges.push_back({static_cast<int>(i - 1), static_cast<int>(i), between(truth[i - 1], truth[i]),
                       information(0.02, 0.01), false});
  }
  EXPECT_NEAR(g.chi2(), 0.0, 1e-9);
  EXPECT_LE(g.optimize(5), 1);
  EXPECT_LT(position_rms(g.nodes, truth), 1e-9);
}

TEST(PoseGraphTest, DegenerateGraphsDoNothing) {
  PoseGraph g;
  EXPECT_EQ(g.optimize(), 0);
  g.nodes.push_back({1, 2, 3});
  EXPECT_EQ(g.optimize(), 0);
  EXPECT_DOUBLE_EQ(g.nodes[0].x, 1);
}

TEST(TrajectoryErrorsTest, RigidMotionOfTheEstimateIsFree) {
  std::vector<Pose2> truth = loop_truth();
  std::vector<Pose2> moved;
  const Pose2 t{5.0, -3.0, 0.7};
  for (const auto& p : truth) moved.push_back(t.compose(p));
  TrajectoryErrors e = compare_trajectories(moved, truth);
  EXPECT_LT(e.ate_rms_m, 1e-9);
  EXPECT_LT(e.rpe_1m_rms_m, 1e-9);
  EXPECT_LT(e.rpe_5m_rms_rad, 1e-9);
  const Pose2 a = align_trajectory(moved, truth);
  const Pose2 back = a.compose(t);
  EXPECT_NEAR(back.x, 0, 1e-9);
  EXPECT_NEAR(back.y, 0, 1e-9);
  EXPECT_NEAR(back.theta, 0, 1e-9);
  // A scale error shows up in the relative errors: 1 % longer steps = 1 cm per metre.
  std::vector<Pose2> scaled;
  for (const auto& p : truth) scaled.push_back({1.01 * p.x, 1.01 * p.y, p.theta});
  TrajectoryErrors s = compare_trajectories(scaled, truth);
  EXPECT_NEAR(s.rpe_1m_rms_m, 0.01, 0.002);
  EXPECT_NEAR(s.rpe_5m_rms_m, 0.05, 0.01);
  // Kuemmerle-style pairs 1 m apart: the same 1 cm, as a mean with (almost) no spread.
  EXPECT_NEAR(s.by_distance.trans_mean_m, 0.01, 0.002);
  EXPECT_LT(s.by_distance.trans_std_m, 0.002);
  EXPECT_LT(s.by_distance.rot_mean_rad, 1e-9);
  EXPECT_GT(s.by_distance.pairs, 0u);
}

TEST(TrajectoryErrorsTest, RelativeErrorsOverTimeSkipStampsThatGoBack) {
  std::vector<Pose2> truth = loop_truth();
  std::vector<Pose2> moved;
  const Pose2 t{1.0, 2.0, -0.3};
  for (const auto& p : truth) moved.push_back(t.compose(p));
  // A rotation error of 0.01 rad on every second pose: every pair sees it once (or not at all).
  for (size_t i = 1; i < moved.size(); i += 2) moved[i].theta += 0.01;
  std::vector<double> stamps(truth.size());
  for (size_t i = 0; i < stamps.size(); ++i) stamps[i] = static_cast<double>(i);
  EvaluationOptions eo;
  eo.time_s = 1.0;  // consecutive poses
  TrajectoryErrors e = compare_trajectories(moved, truth, stamps, eo);
  EXPECT_EQ(e.by_time.pairs, truth.size() - 1);
  EXPECT_NEAR(e.by_time.rot_mean_rad, 0.01, 1e-9);
  EXPECT_NEAR(e.by_time.rot_std_rad, 0.0, 1e-6);
  // The stamps go back once in the middle: the pair across the jump is skipped.
  for (size_t i = stamps.size() / 2; i < stamps.size(); ++i) stamps[i] -= 10.0;
  e = compare_trajectories(moved, truth, stamps, eo);
  EXPECT_EQ(e.by_time.pairs, truth.size() - 2);
  // Without stamps there are no time pairs.
  EXPECT_EQ(compare_trajectories(moved, truth).by_time.pairs, 0u);
}

}  // namespace
}  // namespace fog::reconstruction
