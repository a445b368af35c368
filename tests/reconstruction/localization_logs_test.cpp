// Localization accuracy on the real Radish logs (../shared/data/lms), odometry ignored, scored
// against the SLAM-corrected poses the logs carry: ATE RMS after rigid alignment, RPE over 1 m and
// 5 m. The integration build runs a prefix of each log; the soak build (FOG_FULL_LOGS) the whole
// logs. Bounds are the figures measured when the test was written (docs/reconstruction.md) with
// margin; the figures are printed.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fog/reconstruction/carmen.hpp"
#include "fog/reconstruction/localization.hpp"
#include "fog/test/support.hpp"

#ifndef FOG_FULL_LOGS
#define FOG_FULL_LOGS 0
#endif

// The two builds of this file need different ctest names: gtest_discover_tests sets labels by
// test name, so a shared name would give the prefix tests the soak label too (and the default
// preset, which excludes soak, would skip them).
#if FOG_FULL_LOGS
#define FOG_LOGS_SUITE LocalizationWholeLogsTest
#else
#define FOG_LOGS_SUITE LocalizationLogsTest
#endif

namespace fog::reconstruction {
namespace {

struct Bounds {
  double ate_m, rpe_1m_m, rpe_1m_rad, rpe_5m_m, rpe_5m_rad;
  double relative_1m_m;  // Kuemmerle-style mean translational error of pose pairs 1 m apart
};

struct LogCase {
  const char* file;
  size_t prefix;  // scans of the integration run
  Bounds prefix_bounds;
  Bounds full_bounds;
  // The reference's own consistency with the scans (pose_consistency, pose pairs 1 m apart, mean),
  // as measured: prefix and whole log.
  double reference_1m_prefix_m, reference_1m_full_m;
};

void check_log(const LogCase& c) {
  const std::string rel = std::string("lms/") + c.file;
  auto log = read_carmen_log(fog::test::shared_data_dir() / rel);
  ASSERT_TRUE(log) << log.error().message;
  const bool full = FOG_FULL_LOGS != 0;
  if (!full && log->size() > c.prefix) log->resize(c.prefix);
  LocalizationOptions options;
  const std::vector<PlanarScan> scans = planar_scans(*log, options);
  auto result = localize_scans(scans, options);
  ASSERT_TRUE(result) << result.error().message;
  ASSERT_EQ(result->poses.size(), log->size());
  std::vector<Pose2> estimate, reference;
  std::vector<double> stamps;
  for (size_t i = 0; i < log->size(); ++i) {
    estimate.push_back(result->poses[i].pose);
    reference.push_back((*log)[i].pose);
    stamps.push_back((*log)[i].stamp_s);
  }
  const TrajectoryErrors e = compare_trajectories(estimate, reference, stamps);
  std::printf(
      "%s (%s, %zu scans): %zu key scans, %zu loop closures; ATE RMS %.3f m, RPE 1 m %.3f m / %.2f deg, "
      "RPE 5 m %.3f m / %.2f deg\n",
      c.file, full ? "whole log" : "prefix", log->size(), result->keyframes, result->loop_closures, e.ate_rms_m,
      e.rpe_1m_rms_m, e.rpe_1m_rms_rad * 180 / M_PI, e.rpe_5m_rms_m, e.rpe_5m_rms_rad * 180 / M_PI);
  const auto& d = e.by_distance;
  const auto& t = e.by_time;
  std::printf(
      "%s relative (Kuemmerle): 1 m apart %.3f +- %.3f m, %.2f +- %.2f deg (%zu pairs); 5 s apart %.3f +- %.3f m, "
      "%.2f +- %.2f deg (%zu pairs)\n",
      c.file, d.trans_mean_m, d.trans_std_m, d.rot_mean_rad * 180 / M_PI, d.rot_std_rad * 180 / M_PI, d.pairs,
      t.trans_mean_m, t.trans_std_m, t.rot_mean_rad * 180 / M_PI, t.rot_std_rad * 180 / M_PI, t.pairs);
  // The scans' own registration (point-to-line ICP from each trajectory's relative pose) against
  // the reference and against the estimate: how far each is from what the scans say.
  std::vector<const std::vector<Vec2>*> points;
  for (const PlanarScan& s : scans) points.push_back(&s.points);
  const PoseConsistency of_reference = pose_consistency(points, reference);
  const PoseConsistency of_estimate = pose_consistency(points, estimate);
  for (const auto& [name, pc] : {std::pair{"reference", &of_reference}, std::pair{"estimate", &of_estimate}}) {
    for (const auto& [kind, p] : {std::pair{"consecutive", &pc->consecutive}, std::pair{"1 m apart", &pc->by_distance},
                                  std::pair{"revisits", &pc->revisits}, std::pair{"round trip", &pc->round_trip}}) {
      std::printf(
          "%s %s vs its scans' registration, %s: %.4f +- %.4f m, %.3f +- %.3f deg, bias (%.4f, %.4f) m %.3f deg "
          "(%zu of %zu pairs registered)\n",
          c.file, name, kind, p->trans_mean_m, p->trans_std_m, p->rot_mean_rad * 180 / M_PI,
          p->rot_std_rad * 180 / M_PI, p->bias.x, p->bias.y, p->bias.theta * 180 / M_PI, p->registered, p->pairs);
    }
  }
  const Bounds& b = full ? c.full_bounds : c.prefix_bounds;
  EXPECT_LT(e.ate_rms_m, b.ate_m);
  EXPECT_LT(e.rpe_1m_rms_m, b.rpe_1m_m);
  EXPECT_LT(e.rpe_1m_rms_rad, b.rpe_1m_rad);
  EXPECT_LT(e.rpe_5m_rms_m, b.rpe_5m_m);
  EXPECT_LT(e.rpe_5m_rms_rad, b.rpe_5m_rad);
  EXPECT_LT(d.trans_mean_m, b.relative_1m_m);
  // The reference's disagreement with its scans, 1 m apart, is a property of the data (and of the
  // registration): it stays where it was measured. The estimate agrees with the scans better.
  EXPECT_NEAR(of_reference.by_distance.trans_mean_m, full ? c.reference_1m_full_m : c.reference_1m_prefix_m, 0.003);
  EXPECT_LT(of_estimate.by_distance.trans_mean_m, of_reference.by_distance.trans_mean_m);
}

// Bounds: {ATE m, RPE 1 m (m, rad), RPE 5 m (m, rad), Kuemmerle-style relative 1 m (mean m)}, measured (RelWithDebInfo,
// correlative tracker in its own frame against a local map assembled from per-key-scan patches, lateral prior across
// the arc's chord, submap closures with confirmed large corrections, closures and optimisation in the background job,
// outliers dropped after every optimisation; node closures only where no submap closures are searched, submap
// fields from the key scans' patches, the closure job at every second node; the key scans globally aligned
// (align_scans) and the final pass kept within 0.3 m / 0.1 rad of its prior) with margin; see
// docs/reconstruction.md. The figures are printed.
// Measured whole logs: intel 0.070 m, 0.056 m / 0.78 deg, 0.084 m / 0.91 deg;
//   aces 0.079 m, 0.058 m / 0.41 deg, 0.068 m / 0.48 deg; csail 0.120 m, 0.070 m / 1.71 deg, 0.128 m / 1.49 deg.
// Measured prefix (150 scans): intel 0.073 m, 0.063 m / 0.53 deg, 0.079 m / 0.47 deg;
//   aces 0.144 m, 0.047 m / 0.47 deg, 0.052 m / 0.57 deg; csail 0.147 m, 0.041 m / 1.19 deg, 0.117 m / 1.34 deg.
// Kuemmerle-style, pose pairs 1 m apart (mean +- std): whole logs intel 0.040 +- 0.040 m, aces 0.046 +- 0.035 m,
//   csail 0.037 +- 0.060 m; prefixes intel 0.039 +- 0.050 m, aces 0.039 +- 0.026 m, csail 0.030 +- 0.028 m
//   (published, Kuemmerle et al. 2009 graph SLAM: 0.031 / 0.044 / 0.004 m; Cartographer: 0.023 / 0.038 / 0.032 m, on
//   their own relation sets; against these corrected poses the scans themselves suggest a floor: point-to-line ICP of
//   consecutive scans placed at the corrected poses moves them 2.5 / 3.9 / 2.5 cm on average, see the docs).
// pose_consistency, pose pairs 1 m apart, the reference against its scans' registration: whole logs 0.0395 /
//   0.0511 / 0.0297 m, prefixes 0.0352 / 0.0475 / 0.0289 m (intel / aces / csail); the estimate 0.0217 / 0.0343 /
//   0.0143 m and 0.0113 / 0.0304 / 0.0142 m.
// (Before the global alignment, whole logs 0.070 / 0.081 / 0.133 m, relative 0.041 / 0.046 / 0.037 m; prefixes
// 0.076 / 0.177 / 0.126 m. Before this round's background job, whole logs 0.080 / 0.084 / 0.154 m, prefixes
// 0.073 / 0.177 / 0.396 m. Before the per-key-scan patches and the chord, whole logs: 0.074 / 0.084 / 0.149 m, prefixes
// 0.210 / 0.194 / 0.352 m. Before the tracker's own frame, whole logs: 0.116 / 0.116 / 0.386 m. Before the free-space
// check and the 1.2 rad heading prior: intel 1.86 m, csail 11.9 m, aces 0.144 m.) The figures move by centimetres with
// small changes (a near-tie between corridor peaks goes the other way), hence the margins.
const LogCase kIntel{"intel-corrected.log.gz",
                     150,
                     {0.15, 0.12, 0.02, 0.15, 0.02, 0.07},
                     {0.1, 0.1, 0.03, 0.13, 0.03, 0.055},
                     0.0352,
                     0.0395};
const LogCase kAces{"aces-corrected.log.gz",
                    150,
                    {0.3, 0.1, 0.02, 0.12, 0.03, 0.06},
                    {0.11, 0.1, 0.015, 0.12, 0.02, 0.055},
                    0.0475,
                    0.0511};
const LogCase kCsail{"csail-corrected.log.gz",
                     150,
                     {0.2, 0.1, 0.04, 0.2, 0.05, 0.05},
                     {0.16, 0.12, 0.06, 0.2, 0.06, 0.05},
                     0.0289,
                     0.0297};

TEST(FOG_LOGS_SUITE, Intel) {
  FOG_REQUIRE_SHARED_DATA("lms/intel-corrected.log.gz");
  check_log(kIntel);
}

TEST(FOG_LOGS_SUITE, Aces) {
  FOG_REQUIRE_SHARED_DATA("lms/aces-corrected.log.gz");
  check_log(kAces);
}

TEST(FOG_LOGS_SUITE, Csail) {
  FOG_REQUIRE_SHARED_DATA("lms/csail-corrected.log.gz");
  check_log(kCsail);
}

#if !FOG_FULL_LOGS
// The loop closures and the graph optimisation on the worker thread (background_closures, the
// default) against the same jobs run inline: they close loops, and the poses are the same (the
// worker's result is taken up at a point fixed by the data, the next key scan, not by timing), twice.
TEST(FOG_LOGS_SUITE, BackgroundClosuresMatchInlineClosures) {
  FOG_REQUIRE_SHARED_DATA("lms/intel-corrected.log.gz");
  auto log = read_carmen_log(fog::test::shared_data_dir() / "lms/intel-corrected.log.gz");
  ASSERT_TRUE(log) << log.error().message;
  if (log->size() > 120) log->resize(120);
  LocalizationOptions background;
  background.background_closures = true;
  LocalizationOptions inline_jobs = background;
  inline_jobs.background_closures = false;
  const auto scans = planar_scans(*log, background);
  auto first = localize_scans(scans, background);
  auto second = localize_scans(scans, background);
  auto reference = localize_scans(scans, inline_jobs);
  ASSERT_TRUE(first && second && reference);
  ASSERT_EQ(first->poses.size(), reference->poses.size());
  ASSERT_EQ(second->poses.size(), reference->poses.size());
  EXPECT_EQ(first->loop_closures, reference->loop_closures);
  for (size_t i = 0; i < first->poses.size(); ++i) {
    for (const auto* run : {&*first, &*second}) {
      EXPECT_EQ(run->poses[i].pose.x, reference->poses[i].pose.x) << i;
      EXPECT_EQ(run->poses[i].pose.y, reference->poses[i].pose.y) << i;
      EXPECT_EQ(run->poses[i].pose.theta, reference->poses[i].pose.theta) << i;
    }
  }
  std::vector<Pose2> estimate, truth;
  for (size_t i = 0; i < log->size(); ++i) {
    estimate.push_back(first->poses[i].pose);
    truth.push_back((*log)[i].pose);
  }
  const TrajectoryErrors e = compare_trajectories(estimate, truth);
  std::printf(
      "intel, first %zu scans, background closures: %zu loop closures, ATE RMS %.3f m; worker %.2f s CPU, "
      "tracking thread waited %.2f s\n",
      log->size(), first->loop_closures, e.ate_rms_m, first->timing.closures_s + first->timing.optimization_s,
      first->timing.closure_wait_s);
  EXPECT_GT(first->loop_closures, 0u);
  EXPECT_GT(first->timing.closures_s, 0.0);
  EXPECT_LT(e.ate_rms_m, 0.3);
}
#endif

}  // namespace
}  // namespace fog::reconstruction
