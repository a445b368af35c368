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

namespace fog::reconstruction {
namespace {

struct Bounds {
  double ate_m, rpe_1m_m, rpe_1m_rad, rpe_5m_m, rpe_5m_rad;
};

struct LogCase {
  const char* file;
  size_t prefix;   // scans of the integration run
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
  for (size_t i = 0; i < log->size(); ++i) {
    estimate.push_back(result->poses[i].pose);
    reference.push_back((*log)[i].pose);
  }
  const TrajectoryErrors e = compare_trajectories(estimate, reference);
  std::printf("%s (%s, %zu scans): %zu key scans, %zu loop closures; ATE RMS %.3f m, RPE 1 m %.3f m / %.2f deg, "
              "RPE 5 m %.3f m / %.2f deg\n",
              c.file, full ? "whole log" : "prefix", log->size(), result->keyframes, result->loop_closures, e.ate_rms_m,
              e.rpe_1m_rms_m, e.rpe_1m_rms_rad * 180 / M_PI, e.rpe_5m_rms_m, e.rpe_5m_rms_rad * 180 / M_PI);
  const Bounds& b = full ? c.full_bounds : c.prefix_bounds;
  EXPECT_LT(e.ate_rms_m, b.ate_m);
  EXPECT_LT(e.rpe_1m_rms_m, b.rpe_1m_m);
  EXPECT_LT(e.rpe_1m_rms_rad, b.rpe_1m_rad);
  EXPECT_LT(e.rpe_5m_rms_m, b.rpe_5m_m);
  EXPECT_LT(e.rpe_5m_rms_rad, b.rpe_5m_rad);
}

// Bounds: {ATE m, RPE 1 m (m, rad), RPE 5 m (m, rad)}, measured (RelWithDebInfo, this commit) x ~1.3.
// They are poor: the tracker loses these logs (scans ~1 m and up to 80 deg apart, 180 beams), see
// docs/reconstruction.md "Not yet"; the bounds guard against it getting worse, and the figures
// are printed so that an improvement shows.
// Measured prefix (150 scans): intel 15.1 m, 0.93 m / 0.26 rad, 2.73 m / 0.56 rad;
//   aces 16.1 m, 0.89 m / 0.64 rad, 3.39 m / 1.13 rad; csail 11.7 m, 1.09 m / 0.79 rad, 3.59 m / 1.29 rad.
// Measured whole logs: intel 15.4 m, 0.93 m / 0.67 rad, 2.90 m / 1.19 rad;
//   aces 24.8 m, 0.86 m / 0.51 rad, 3.28 m / 0.85 rad; csail 19.0 m, 0.91 m / 0.80 rad, 3.33 m / 1.30 rad.
const LogCase kIntel{"intel-corrected.log.gz", 150, {20, 1.2, 0.4, 3.6, 0.75}, {20, 1.2, 0.9, 3.8, 1.55}};
const LogCase kAces{"aces-corrected.log.gz", 150, {21, 1.2, 0.85, 4.4, 1.5}, {32, 1.2, 0.7, 4.3, 1.1}};
const LogCase kCsail{"csail-corrected.log.gz", 150, {15, 1.4, 1.05, 4.7, 1.7}, {25, 1.2, 1.05, 4.4, 1.7}};

TEST(LocalizationLogsTest, Intel) {
  FOG_REQUIRE_SHARED_DATA("lms/intel-corrected.log.gz");
  check_log(kIntel);
}

TEST(LocalizationLogsTest, Aces) {
  FOG_REQUIRE_SHARED_DATA("lms/aces-corrected.log.gz");
  check_log(kAces);
}

TEST(LocalizationLogsTest, Csail) {
  FOG_REQUIRE_SHARED_DATA("lms/csail-corrected.log.gz");
  check_log(kCsail);
}

}  // namespace
}  // namespace fog::reconstruction
