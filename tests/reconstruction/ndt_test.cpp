// NDT scan matching on synthetic scans with a known transform: scans ray-cast in a small 2D
// room from two poses, so the two scans sample the walls at different points (as real ones do).
// And the global alignment of many such scans (align_scans) from perturbed poses.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fog/reconstruction/localization.hpp"

namespace fog::reconstruction {
namespace {

struct Segment {
  Vec2 a, b;
};

// An irregular room (8 x 6 m) with a pillar and a cupboard: no symmetry that could alias a match.
std::vector<Segment> room() {
  std::vector<Vec2> outline = {{0, 0}, {8, 0}, {8, 4}, {6.5, 4}, {6.5, 6}, {0, 6}};
  std::vector<Segment> walls;
  for (size_t i = 0; i < outline.size(); ++i) walls.push_back({outline[i], outline[(i + 1) % outline.size()]});
  auto box = [&](Vec2 lo, Vec2 hi) {
    walls.push_back({{lo.x(), lo.y()}, {hi.x(), lo.y()}});
    walls.push_back({{hi.x(), lo.y()}, {hi.x(), hi.y()}});
    walls.push_back({{hi.x(), hi.y()}, {lo.x(), hi.y()}});
    walls.push_back({{lo.x(), hi.y()}, {lo.x(), lo.y()}});
  };
  box({5.0, 1.5}, {5.4, 1.9});                // pillar
  box({0.0, 4.0}, {1.2, 4.6});                // cupboard against the west wall
  walls.push_back({{2.5, 6.0}, {3.0, 5.0}});  // a slanted panel
  return walls;
}

// A 361-beam, 0.5 deg, 180 deg scan from `pose` (LMS200 geometry), points in the scanner frame.
std::vector<Vec2> raycast(const std::vector<Segment>& walls, const Pose2& pose, double noise_m = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Vec2> out;
  for (int i = 0; i < 361; ++i) {
    const double a = -M_PI / 2 + i * M_PI / 360;
    const Vec2 o(pose.x, pose.y);
    const Vec2 d(std::cos(pose.theta + a), std::sin(pose.theta + a));
    double best = 30.0;
    for (const auto& w : walls) {
      const Vec2 e = w.b - w.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const Vec2 r = w.a - o;
      const double t = (r.x() * (-e.y()) - r.y() * (-e.x())) / den;
      const double u = (d.x() * r.y() - d.y() * r.x()) / den;
      if (t > 1e-6 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    if (best >= 30.0) continue;
    const double range = best + noise_m * n(rng);
    out.emplace_back(range * std::cos(a), range * std::sin(a));
  }
  return out;
}

double translation_error(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double angle_error(const Pose2& a, const Pose2& b) { return std::abs(wrap_angle(a.theta - b.theta)); }

const Pose2 kReferencePose{2.0, 2.5, 0.3};

TEST(NdtTest, RecoversSmallTransformWithinMillimetres) {
  const auto walls = room();
  const std::vector<Vec2> reference = raycast(walls, kReferencePose);
  // The scan's true pose in the reference scanner's frame.
  const Pose2 truth{0.12, -0.07, 0.04};
  const std::vector<Vec2> scan = raycast(walls, kReferencePose.compose(truth), 0.0, 2);
  NdtOptions fine;
  fine.cell_sizes_m = {0.5};
  NdtMatch m = ndt_match(reference, scan, Pose2{}, fine);
  std::printf("small offset, one 0.5 m level: error %.2f mm, %.3f mrad, %d iterations, score/point %.3f\n",
              1e3 * translation_error(m.pose, truth), 1e3 * angle_error(m.pose, truth), m.iterations,
              m.score_per_point);
  EXPECT_TRUE(m.converged);
  EXPECT_LT(translation_error(m.pose, truth), 0.005);
  EXPECT_LT(angle_error(m.pose, truth), 0.002);
  EXPECT_GT(m.overlap, 0.95);
}

TEST(NdtTest, IdenticalScansMatchExactly) {
  const auto walls = room();
  const std::vector<Vec2> reference = raycast(walls, kReferencePose);
  // The same points moved by a known transform: the optimum is the transform itself.
  const Pose2 truth{-0.2, 0.15, -0.08};
  std::vector<Vec2> scan;
  const Pose2 inv = truth.inverse();
  for (const auto& p : reference) scan.push_back(inv.apply(p));
  NdtMatch m = ndt_match(reference, scan, Pose2{});
  std::printf("identical points: error %.4f mm, %.4f mrad\n", 1e3 * translation_error(m.pose, truth),
              1e3 * angle_error(m.pose, truth));
  EXPECT_LT(translation_error(m.pose, truth), 0.001);
  EXPECT_LT(angle_error(m.pose, truth), 0.001);
}

TEST(NdtTest, NoisyScansStayWithinMillimetres) {
  const auto walls = room();
  const std::vector<Vec2> reference = raycast(walls, kReferencePose, 0.01, 3);
  const Pose2 truth{0.25, 0.1, -0.06};
  const std::vector<Vec2> scan = raycast(walls, kReferencePose.compose(truth), 0.01, 4);
  NdtMatch m = ndt_match(reference, scan, Pose2{});
  std::printf("1 cm range noise: error %.2f mm, %.3f mrad\n", 1e3 * translation_error(m.pose, truth),
              1e3 * angle_error(m.pose, truth));
  EXPECT_LT(translation_error(m.pose, truth), 0.01);
  EXPECT_LT(angle_error(m.pose, truth), 0.004);
}

// Coarse to fine widens the basin: an offset of 2.5 fine cells converges through the 2 m and 1 m
// grids, where the 0.5 m grid alone is stuck in a local maximum.
TEST(NdtTest, CoarseToFineWidensTheBasin) {
  const auto walls = room();
  const std::vector<Vec2> reference = raycast(walls, kReferencePose);
  const Pose2 truth{-1.0, 0.8, -0.3};
  const std::vector<Vec2> scan = raycast(walls, kReferencePose.compose(truth), 0.0, 5);
  NdtOptions fine_only;
  fine_only.cell_sizes_m = {0.5};
  NdtMatch fine = ndt_match(reference, scan, Pose2{}, fine_only);
  NdtMatch pyramid = ndt_match(reference, scan, Pose2{});
  std::printf("wide offset (1.28 m, 17 deg): 0.5 m only %.3f m / %.2f deg; 2-1-0.5 m %.2f mm / %.3f mrad\n",
              translation_error(fine.pose, truth), angle_error(fine.pose, truth) * 57.3,
              1e3 * translation_error(pyramid.pose, truth), 1e3 * angle_error(pyramid.pose, truth));
  EXPECT_GT(translation_error(fine.pose, truth), 0.05) << "the fine grid alone should not reach this far";
  EXPECT_LT(translation_error(pyramid.pose, truth), 0.005);
  EXPECT_LT(angle_error(pyramid.pose, truth), 0.002);
  // The pyramid object gives the same result as the free function.
  NdtPyramid levels(reference);
  NdtMatch again = levels.match(scan, Pose2{});
  EXPECT_LT(translation_error(again.pose, pyramid.pose), 1e-9);
}

TEST(NdtTest, SearchFindsAnyHeading) {
  const auto walls = room();
  // A local map all around (two scans back to back), as the tracker and loop closures search.
  std::vector<Vec2> reference = raycast(walls, kReferencePose);
  const Pose2 turned{0, 0, M_PI};
  for (const auto& p : raycast(walls, kReferencePose.compose(turned), 0.0, 9)) reference.push_back(turned.apply(p));
  const Pose2 truth{0.6, 0.4, 1.9};  // turned by 109 deg
  const std::vector<Vec2> scan = raycast(walls, kReferencePose.compose(truth), 0.0, 6);
  NdtPyramid levels(reference);
  NdtMatch local = levels.match(scan, Pose2{});
  NdtMatch found = levels.search(scan, Pose2{}, SearchWindow{});
  std::printf("search over all headings: Newton alone %.2f m off; search %.2f mm / %.3f mrad\n",
              translation_error(local.pose, truth), 1e3 * translation_error(found.pose, truth),
              1e3 * angle_error(found.pose, truth));
  EXPECT_LT(translation_error(found.pose, truth), 0.01);
  EXPECT_LT(angle_error(found.pose, truth), 0.005);
}

// The correlative search is exhaustive: its result is the window's maximum on the pose lattice
// (translation steps of a cell, angle steps of 0.5 deg), found by branch and bound.
TEST(CorrelativeTest, SearchFindsTheWindowMaximum) {
  const auto walls = room();
  const std::vector<Vec2> reference = raycast(walls, kReferencePose, 0.005, 3);
  const Pose2 truth{1.1, -0.6, 1.2};  // 1.25 m and 69 deg away: far outside NDT's basin
  const std::vector<Vec2> scan = raycast(walls, kReferencePose.compose(truth), 0.005, 4);
  CorrelativeOptions o;  // no prior
  const CorrelativeGrid grid(reference, o);
  const CorrelativeWindow window{2.0, M_PI / 2};
  const auto start = std::chrono::steady_clock::now();
  const CorrelativeMatch found = grid.search(scan, Pose2{}, window);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("correlative search +-2 m, +-90 deg: %.1f mm / %.2f deg off, score %.3f, %zu poses scored, %.1f ms\n",
              1e3 * translation_error(found.pose, truth), angle_error(found.pose, truth) * 180 / M_PI, found.score,
              found.evaluated, ms);
  EXPECT_LT(translation_error(found.pose, truth), 0.08);
  EXPECT_LT(angle_error(found.pose, truth), 0.02);
  EXPECT_NEAR(grid.score(scan, found.pose), found.score, 1e-9);
  // No lattice pose of a sparser exhaustive sweep scores higher.
  double best = 0;
  for (int a = -180; a <= 180; a += 6) {
    for (int ix = -40; ix <= 40; ix += 2) {
      for (int iy = -40; iy <= 40; iy += 2) {
        best = std::max(best, grid.score(scan, Pose2{ix * o.resolution_m, iy * o.resolution_m, a * o.angle_step_rad}));
      }
    }
  }
  EXPECT_LE(best, found.score + 1e-9);
}

// A field assembled from per-scan patches (the tracker's sliding local map) is the field of all
// their points drawn at once on the patches' lattice, and its branch and bound stays exact.
TEST(CorrelativeTest, PatchesAssembleTheFieldOfAllTheirPoints) {
  const auto walls = room();
  const std::vector<Vec2> first = raycast(walls, kReferencePose, 0.005, 3);
  const Pose2 second_pose = kReferencePose.compose(Pose2{0.4, 0.1, 0.3});
  std::vector<Vec2> second;
  for (const auto& p : raycast(walls, second_pose, 0.005, 5)) second.push_back(p);
  std::vector<Vec2> both = first;
  both.insert(both.end(), second.begin(), second.end());
  const std::vector<std::pair<Vec2, Vec2>> seg_a{{first[0], first[1]}}, seg_b{{second[2], second[3]}};
  std::vector<std::pair<Vec2, Vec2>> seg_both = seg_a;
  seg_both.insert(seg_both.end(), seg_b.begin(), seg_b.end());
  const CorrelativeOptions o;
  const CorrelativePatch a(first, o, seg_a), b(second, o, seg_b), all(both, o, seg_both);
  EXPECT_GT(a.cells(), 0u);
  using Patches = std::vector<const CorrelativePatch*>;
  const CorrelativeGrid assembled(Patches{&a, &b}, o), drawn(Patches{&all}, o);
  CorrelativeGrid reused(Patches{&b}, o);
  reused.assign(Patches{&a, &b}, o);  // in place, over a smaller grid's memory
  const std::vector<Vec2> scan = raycast(walls, kReferencePose.compose(Pose2{0.3, -0.2, 0.5}), 0.005, 7);
  for (int k = 0; k < 20; ++k) {
    const Pose2 at{0.05 * k - 0.5, 0.03 * k - 0.3, 0.1 * k - 1.0};
    EXPECT_EQ(assembled.score(scan, at), drawn.score(scan, at)) << k;
    EXPECT_EQ(reused.score(scan, at), drawn.score(scan, at)) << k;
  }
  const CorrelativeWindow window{1.0, 0.8};
  const CorrelativeMatch found = assembled.search(scan, Pose2{}, window);
  double best = 0;
  for (int a_step = -90; a_step <= 90; a_step += 3) {
    for (int ix = -20; ix <= 20; ix += 1) {
      for (int iy = -20; iy <= 20; iy += 1) {
        best = std::max(
            best, assembled.score(scan, Pose2{ix * o.resolution_m, iy * o.resolution_m, a_step * o.angle_step_rad}));
      }
    }
  }
  EXPECT_LE(best, found.score + 1e-9);
  EXPECT_NEAR(assembled.score(scan, found.pose), found.score, 1e-9);
}

// The motion prior settles near-ties toward the predicted pose, and the lateral term penalises
// sideways motion relative to `from`.
TEST(CorrelativeTest, PriorPrefersThePrediction) {
  // A long featureless corridor (walls y = +-1): every shift along x scores the same.
  std::vector<Vec2> reference, scan;
  for (double x = -10; x <= 10; x += 0.05) {
    reference.emplace_back(x, 1.0);
    reference.emplace_back(x, -1.0);
  }
  for (double x = -5; x <= 5; x += 0.1) {
    scan.emplace_back(x, 1.0);
    scan.emplace_back(x, -1.0);
  }
  CorrelativeOptions o;
  o.prior_weight = 0.05;
  const CorrelativeGrid grid(reference, o);
  const Pose2 predicted{0.75, 0.0, 0.0};
  const CorrelativeMatch m = grid.search(scan, predicted, CorrelativeWindow{1.0, 0.2});
  EXPECT_LT(translation_error(m.pose, predicted), 0.051);
  EXPECT_LT(angle_error(m.pose, predicted), 0.01);
  // The same with a pose to move from that is turned by 90 deg: forward is now +y, so the
  // prediction's x offset is sideways and the lateral term pulls toward x = 0.
  o.lateral_sigma_m = 0.3;
  const CorrelativeGrid lateral(reference, o);
  const Pose2 from{0, 0, M_PI / 2};
  const CorrelativeMatch l = lateral.search(scan, predicted, CorrelativeWindow{1.0, 0.2}, &from);
  EXPECT_LT(std::abs(l.pose.x), 0.6);
  EXPECT_LT(std::abs(l.pose.y), 0.051);
}

TEST(NdtTest, AnalyticDerivativesMatchFiniteDifferences) {
  const auto walls = room();
  const std::vector<Vec2> reference = raycast(walls, kReferencePose);
  const std::vector<Vec2> scan = raycast(walls, kReferencePose.compose({0.1, 0.05, 0.03}), 0.0, 7);
  NdtGrid grid(reference, 1.0);
  const Pose2 at{0.03, 0.02, 0.01};
  Eigen::Vector3d g;
  Eigen::Matrix3d h;
  grid.score(scan, at, &g, &h);
  const double eps = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Pose2 plus = at, minus = at;
    (k == 0 ? plus.x : k == 1 ? plus.y : plus.theta) += eps;
    (k == 0 ? minus.x : k == 1 ? minus.y : minus.theta) -= eps;
    const double numeric = (grid.score(scan, plus) - grid.score(scan, minus)) / (2 * eps);
    EXPECT_NEAR(g[k], numeric, 1e-4 * std::max(1.0, std::abs(numeric))) << "gradient " << k;
    Eigen::Vector3d gp, gm;
    grid.score(scan, plus, &gp);
    grid.score(scan, minus, &gm);
    const Eigen::Vector3d column = (gp - gm) / (2 * eps);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(h(r, k), column[r], 1e-3 * std::max(1.0, std::abs(column[r]))) << "hessian " << r << "," << k;
    }
  }
}

TEST(NdtTest, EmptyInputsAreHarmless) {
  const std::vector<Vec2> none;
  const std::vector<Vec2> some = raycast(room(), kReferencePose);
  NdtMatch a = ndt_match(none, some, Pose2{0.1, 0.2, 0.3});
  EXPECT_DOUBLE_EQ(a.pose.x, 0.1);
  EXPECT_EQ(a.overlap, 0.0);
  NdtMatch b = ndt_match(some, none, Pose2{0.1, 0.2, 0.3});
  EXPECT_DOUBLE_EQ(b.pose.theta, 0.3);
  NdtPyramid empty(none);
  NdtMatch c = empty.search(some, Pose2{}, SearchWindow{});
  EXPECT_EQ(c.overlap, 0.0);
}

// A walk of 14 poses round the room, and a scan from each (5 mm noise, seeds from `seed`).
struct RoomWalk {
  std::vector<Pose2> truth;
  std::vector<std::vector<Vec2>> scans;
};
RoomWalk room_walk(unsigned seed) {
  const auto walls = room();
  RoomWalk w;
  for (int i = 0; i < 14; ++i) {
    const double t = i / 14.0 * 2 * M_PI;
    w.truth.push_back({3.2 + 1.6 * std::cos(t), 2.8 + 1.4 * std::sin(t), wrap_angle(t + M_PI / 2)});
  }
  for (size_t i = 0; i < w.truth.size(); ++i)
    w.scans.push_back(raycast(walls, w.truth[i], 0.005, seed + static_cast<unsigned>(i)));
  return w;
}

// A walk through the room, every scan's pose perturbed by centimetres (the first one held): the
// global alignment of all overlapping pairs brings them back to millimetres, on a chain of odometry
// edges that alone would keep the perturbation.
TEST(ScanAlignmentTest, PerturbedScansOfARoomAlignToMillimetres) {
  auto [truth, scans] = room_walk(10);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Pose2> start = truth;
  for (size_t i = 1; i < start.size(); ++i) {
    start[i].x += 0.04 * n(rng);
    start[i].y += 0.04 * n(rng);
    start[i].theta = wrap_angle(start[i].theta + 0.015 * n(rng));
  }
  // The chain as the perturbed poses say, weakly: without the registrations it changes nothing.
  std::vector<PoseEdge> chain;
  Eigen::Matrix3d weak = Eigen::Vector3d(100.0, 100.0, 1000.0).asDiagonal();
  for (size_t i = 1; i < start.size(); ++i)
    chain.push_back(
        {static_cast<int>(i) - 1, static_cast<int>(i), start[i - 1].inverse().compose(start[i]), weak, false});
  std::vector<const std::vector<Vec2>*> pointers;
  for (const auto& s : scans) pointers.push_back(&s);
  ScanAlignmentOptions options;
  options.min_index_gap = 1;
  options.max_correspondence_m = {0.3, 0.15, 0.1};
  ScanAlignmentStats stats;
  const std::vector<Pose2> aligned = align_scans(pointers, start, chain, options, &stats);
  ASSERT_EQ(aligned.size(), truth.size());
  double before = 0, after = 0, worst_rad = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    before += translation_error(start[i], truth[i]) / static_cast<double>(truth.size());
    after += translation_error(aligned[i], truth[i]) / static_cast<double>(truth.size());
    worst_rad = std::max(worst_rad, angle_error(aligned[i], truth[i]));
  }
  std::printf("align_scans: %zu registrations, %zu edges; mean error %.4f -> %.4f m, worst %.4f rad\n", stats.pairs,
              stats.edges, before, after, worst_rad);
  EXPECT_GT(stats.edges, truth.size());
  EXPECT_GT(before, 0.03);
  EXPECT_LT(after, 0.005);
  EXPECT_LT(worst_rad, 0.003);
  // Off: the poses as given.
  options.rounds = 0;
  const std::vector<Pose2> unchanged = align_scans(pointers, start, chain, options);
  EXPECT_EQ(unchanged[5].x, start[5].x);
}

// The consistency of a trajectory with its scans: the true poses of the walk agree with the scans'
// registration to millimetres; the same poses with one step moved by 5 cm show it on the pairs
// that contain it.
TEST(ScanAlignmentTest, PoseConsistencySeesAPoseThatDisagreesWithTheScans) {
  auto [truth, scans] = room_walk(30);
  std::vector<const std::vector<Vec2>*> pointers;
  for (const auto& s : scans) pointers.push_back(&s);
  ScanAlignmentOptions options;
  options.max_correspondence_m = {0.2, 0.1};
  const PoseConsistency exact = pose_consistency(pointers, truth, 1.0, options);
  std::vector<Pose2> moved = truth;
  moved[6].x += 0.05;
  const PoseConsistency off = pose_consistency(pointers, moved, 1.0, options);
  std::printf("pose_consistency: consecutive %.4f m (%zu of %zu), moved pose %.4f m; round trip %.4f m\n",
              exact.consecutive.trans_mean_m, exact.consecutive.registered, exact.consecutive.pairs,
              off.consecutive.trans_mean_m, exact.round_trip.trans_mean_m);
  EXPECT_EQ(exact.consecutive.pairs, truth.size() - 1);
  EXPECT_EQ(exact.consecutive.registered, exact.consecutive.pairs);
  EXPECT_GT(exact.by_distance.registered, 0u);
  EXPECT_LT(exact.consecutive.trans_mean_m, 0.003);
  EXPECT_LT(exact.by_distance.trans_mean_m, 0.003);
  EXPECT_LT(exact.round_trip.trans_mean_m, 0.003);
  // Two of the 13 consecutive pairs hold the moved pose, each about 5 cm off.
  EXPECT_GT(off.consecutive.trans_mean_m, 0.05 * 2 / 13 * 0.7);
  EXPECT_GT(off.consecutive.trans_mean_m, 3 * exact.consecutive.trans_mean_m);
  // One registration from a perturbed start comes back to the truth.
  const Pose2 rel = truth[3].inverse().compose(truth[4]);
  const ScanRegistration r =
      register_scans(scans[4], scans[3], Pose2{rel.x + 0.04, rel.y - 0.03, rel.theta + 0.01}, options);
  EXPECT_TRUE(r.ok);
  EXPECT_LT(translation_error(r.relative, rel), 0.005);
}

}  // namespace
}  // namespace fog::reconstruction
