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
};

void check_log(const LogCase& c) {
  const std::string rel = std::string("lms/") + c.file;
  auto log = read_carmen_log(fog::test::shared_data_dir() / rel);
  ASSERT_TRUE(log) << log.error().message;
  const bool full = FOG_FULL_LOGS != 0;
  if (!full && log->size() > c.prefix) log->resize(c.prefix);
  LocalizationOptions options;
  auto result = localize_scans(planar_scans(*log, options), options);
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
  const Bounds& b = full ? c.full_bounds : c.prefix_bounds;
  EXPECT_LT(e.ate_rms_m, b.ate_m);
  EXPECT_LT(e.rpe_1m_rms_m, b.rpe_1m_m);
  EXPECT_LT(e.rpe_1m_rms_rad, b.rpe_1m_rad);
  EXPECT_LT(e.rpe_5m_rms_m, b.rpe_5m_m);
  EXPECT_LT(e.rpe_5m_rms_rad, b.rpe_5m_rad);
  EXPECT_LT(d.trans_mean_m, b.relative_1m_m);
}

// Bounds: {ATE m, RPE 1 m (m, rad), RPE 5 m (m, rad), Kuemmerle-style relative 1 m (mean m)}, measured (RelWithDebInfo,
// correlative tracker in its own frame, submap closures with confirmed large corrections) with margin; see
// docs/reconstruction.md. The figures are printed.
// Measured whole logs: intel 0.074 m, 0.077 m / 0.78 deg, 0.089 m / 0.93 deg;
//   aces 0.084 m, 0.059 m / 0.46 deg, 0.073 m / 0.54 deg; csail 0.149 m, 0.070 m / 1.69 deg, 0.121 m / 1.45 deg.
// Measured prefix (150 scans): intel 0.210 m, 0.184 m / 0.62 deg, 0.233 m / 0.67 deg;
//   aces 0.194 m, 0.048 m / 0.50 deg, 0.058 m / 0.73 deg; csail 0.352 m, 0.055 m / 1.25 deg, 0.125 m / 1.55 deg
//   (the intel and csail prefixes end before the whole log's later closures repair them: without submap closures
//   0.090 m and 0.136 m).
// Kuemmerle-style, pose pairs 1 m apart (mean +- std): whole logs intel 0.048 +- 0.061 m, aces 0.047 +- 0.036 m,
//   csail 0.038 +- 0.058 m; prefixes intel 0.087 +- 0.162 m, aces 0.040 +- 0.027 m, csail 0.038 +- 0.041 m
//   (published, Kuemmerle et al. 2009 graph SLAM: 0.031 / 0.044 / 0.004 m; Cartographer: 0.023 / 0.038 / 0.032 m, on
//   their own relation sets).
// (Before the tracker's own frame, whole logs: 0.116 / 0.116 / 0.386 m. Before the free-space check and the 1.2 rad
// heading prior: intel 1.86 m, csail 11.9 m, aces 0.144 m.)
const LogCase kIntel{
    "intel-corrected.log.gz", 150, {0.3, 0.25, 0.02, 0.3, 0.02, 0.12}, {0.12, 0.12, 0.03, 0.15, 0.03, 0.065}};
const LogCase kAces{
    "aces-corrected.log.gz", 150, {0.4, 0.15, 0.02, 0.2, 0.03, 0.06}, {0.13, 0.1, 0.015, 0.15, 0.02, 0.065}};
const LogCase kCsail{
    "csail-corrected.log.gz", 150, {0.45, 0.15, 0.04, 0.3, 0.05, 0.06}, {0.25, 0.15, 0.06, 0.3, 0.06, 0.06}};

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
// The submap closures (on by default) with the deferred background optimisation (off by default): they
// run, close loops, and two runs give the same poses (the worker's result is taken up at a point fixed
// by the data, not by timing).
TEST(FOG_LOGS_SUITE, SubmapClosuresWithBackgroundOptimisationAreReproducible) {
  FOG_REQUIRE_SHARED_DATA("lms/intel-corrected.log.gz");
  auto log = read_carmen_log(fog::test::shared_data_dir() / "lms/intel-corrected.log.gz");
  ASSERT_TRUE(log) << log.error().message;
  if (log->size() > 120) log->resize(120);
  LocalizationOptions options;
  options.submap_candidates = 3;
  options.optimize_join_keyframes = 10;
  const auto scans = planar_scans(*log, options);
  auto first = localize_scans(scans, options);
  auto second = localize_scans(scans, options);
  ASSERT_TRUE(first && second);
  ASSERT_EQ(first->poses.size(), second->poses.size());
  for (size_t i = 0; i < first->poses.size(); ++i) {
    EXPECT_EQ(first->poses[i].pose.x, second->poses[i].pose.x) << i;
    EXPECT_EQ(first->poses[i].pose.y, second->poses[i].pose.y) << i;
    EXPECT_EQ(first->poses[i].pose.theta, second->poses[i].pose.theta) << i;
  }
  std::vector<Pose2> estimate, reference;
  for (size_t i = 0; i < log->size(); ++i) {
    estimate.push_back(first->poses[i].pose);
    reference.push_back((*log)[i].pose);
  }
  const TrajectoryErrors e = compare_trajectories(estimate, reference);
  std::printf("intel, first %zu scans, submap closures + background optimisation: %zu loop closures, ATE RMS %.3f m\n",
              log->size(), first->loop_closures, e.ate_rms_m);
  EXPECT_GT(first->loop_closures, 0u);
  EXPECT_LT(e.ate_rms_m, 0.3);
}
#endif

}  // namespace
}  // namespace fog::reconstruction
