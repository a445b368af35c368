// The CARMEN log reader: FLASER lines, beam geometry, malformed lines skipped with their line
// number while the rest is read, and the real Radish logs of ../shared/data/lms.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fog/core/carmen.hpp"
#include "fog/core/units.hpp"
#include "fog/test/support.hpp"

namespace fog {
namespace {

std::string flaser(int n, double range, double x, double y, double theta, double stamp) {
  std::string s = "FLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) s += " " + std::to_string(range);
  s += " " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(theta);
  s += " 9 8 7 " + std::to_string(stamp) + " host 123.5\n";
  return s;
}

TEST(CarmenTest, ReadsFlaserLinesAndSkipsOtherMessages) {
  std::string text = "# comment\nPARAM robot_use_laser on nohost 0\nODOM 0 0 0 0 0 0 0.1 host 0.1\n";
  text += flaser(180, 2.5, 1.0, 2.0, 0.5, 10.0);
  text += "NEFF 0 0 0\n";
  text += flaser(361, 3.0, 1.5, 2.5, -0.5, 11.0);
  auto log = parse_carmen_log(text, "mem.log");
  ASSERT_TRUE(log) << log.error().message;
  ASSERT_EQ(log->size(), 2u);
  const CarmenScan& a = (*log)[0];
  EXPECT_EQ(a.range_m.size(), 180u);
  EXPECT_NEAR(a.start_angle_rad, -M_PI / 2, 1e-12);
  EXPECT_NEAR(a.angle_step_rad, M_PI / 180, 1e-12);  // 1 deg: reading i at -90 + i deg
  EXPECT_DOUBLE_EQ(a.pose.x, 1.0);
  EXPECT_DOUBLE_EQ(a.pose.theta, 0.5);
  EXPECT_DOUBLE_EQ(a.odometry.x, 9.0);
  EXPECT_DOUBLE_EQ(a.stamp_s, 10.0);
  const CarmenScan& b = (*log)[1];
  EXPECT_EQ(b.range_m.size(), 361u);
  EXPECT_NEAR(b.angle_step_rad, M_PI / 360, 1e-12);  // 0.5 deg: the last reading at +90 deg
  EXPECT_NEAR(b.start_angle_rad + 360 * b.angle_step_rad, M_PI / 2, 1e-12);
}

TEST(CarmenTest, MalformedLinesAreSkippedWithTheirLineNumber) {
  std::string text = flaser(4, 1.0, 0, 0, 0, 1.0);                // line 1
  text += "FLASER 4 1.0 2.0 abc 1.0 0 0 0 0 0 0 2.0 host 2.0\n";  // line 2: bad range
  text += "FLASER 4 1.0 2.0\n";                                   // line 3: truncated
  text += "FLASER many 1 2 3\n";                                  // line 4: bad count
  text += "FLASER 4 1 1 1 1 0 0 zz 0 0 0 3.0\n";                  // line 5: bad theta
  text += flaser(4, 2.0, 1, 1, 0, 6.0);                           // line 6
  std::vector<std::string> skipped;
  auto log = parse_carmen_log(text, "bad.log", &skipped);
  ASSERT_TRUE(log) << log.error().message;
  ASSERT_EQ(log->size(), 2u);
  EXPECT_DOUBLE_EQ((*log)[1].stamp_s, 6.0);
  ASSERT_EQ(skipped.size(), 4u);
  EXPECT_NE(skipped[0].find("bad.log:2: FLASER: range 3"), std::string::npos) << skipped[0];
  EXPECT_NE(skipped[1].find("bad.log:3: FLASER: expected 4 ranges"), std::string::npos) << skipped[1];
  EXPECT_NE(skipped[2].find("bad.log:4: FLASER: expected the number of readings"), std::string::npos) << skipped[2];
  EXPECT_NE(skipped[3].find("bad.log:5: FLASER: field theta"), std::string::npos) << skipped[3];
  // Without a list the lines are skipped the same way.
  auto quiet = parse_carmen_log(text, "bad.log");
  ASSERT_TRUE(quiet);
  EXPECT_EQ(quiet->size(), 2u);
}

TEST(CarmenTest, NoValidLineIsAnErrorNamingTheFile) {
  auto none = parse_carmen_log("PARAM a b\nODOM 0 0 0\n", "odom.log");
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("odom.log: no FLASER lines"), std::string::npos);
  auto bad = parse_carmen_log("ODOM 1\r\nFLASER 2 1 1\r\n", "bad.log");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bad.log:2: FLASER: expected 2 ranges"), std::string::npos) << bad.error().message;
  auto missing = read_carmen_log("/nonexistent/file.log");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/file.log"), std::string::npos);
}

TEST(CarmenTest, ReadsAFileWithCrLf) {
  fog::test::TempDir dir;
  std::string text = flaser(2, 1.0, 0, 0, 0, 1.0);
  text.insert(text.size() - 1, "\r");
  fog::test::write_text(dir / "plain.log", text);
  auto log = read_carmen_log(dir / "plain.log");
  ASSERT_TRUE(log) << log.error().message;
  EXPECT_EQ(log->size(), 1u);
}

struct RealLog {
  const char* file;
  size_t scans;
  size_t readings;
};

TEST(CarmenTest, ReadsTheRadishLogs) {
  for (RealLog log : {RealLog{"lms/intel-corrected.log.gz", 910, 180}, RealLog{"lms/aces-corrected.log.gz", 440, 180},
                      RealLog{"lms/csail-corrected.log.gz", 406, 361}}) {
    FOG_REQUIRE_SHARED_DATA(log.file);
    std::vector<std::string> skipped;
    auto scans = read_carmen_log(fog::test::shared_data_dir() / log.file, &skipped);
    ASSERT_TRUE(scans) << scans.error().message;
    EXPECT_EQ(scans->size(), log.scans) << log.file;
    EXPECT_TRUE(skipped.empty()) << skipped.front();
    for (const auto& s : *scans) ASSERT_EQ(s.range_m.size(), log.readings) << log.file;
  }
}

TEST(CarmenTest, RangeAtAngleUsesTheScansOwnGeometry) {
  // 4 readings over 180 deg: -90, -45, 0, 45 deg (the LMS200 emulator replays them this way).
  auto log = parse_carmen_log("FLASER 4 1.5 2.0 81.9 0.5 0 0 0 0 0 0 1.0 host 1.0\n", "t.log");
  ASSERT_TRUE(log) << log.error().message;
  const auto& scan = (*log)[0];
  EXPECT_FLOAT_EQ(carmen_range_at(scan, deg_to_rad(-90)), 1.5f);
  EXPECT_FLOAT_EQ(carmen_range_at(scan, deg_to_rad(-44)), 2.0f);
  EXPECT_FLOAT_EQ(carmen_range_at(scan, deg_to_rad(45)), 0.5f);
  EXPECT_TRUE(std::isinf(carmen_range_at(scan, deg_to_rad(100))));
}

}  // namespace
}  // namespace fog
