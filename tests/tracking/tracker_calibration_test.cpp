#include "fog/tracking/tracker_calibration.hpp"

#include <gtest/gtest.h>

#include "fog/test/support.hpp"

namespace fog::tracking {
namespace {

TrackerCalibration sample_calibration() {
  TrackerCalibration c;
  Isometry3 t = make_transform(Vec3(0.1, 1.9, -0.25), Vec3(12, -170, 3));
  c.tracker_to_screen = t.matrix();
  c.residual_rms_m = 0.0041;
  c.residual_max_m = 0.0093;
  c.sample_count = 40;
  c.made_for_installation = "lab.json";
  c.made_for_source = "opentrack";
  c.made_for_tracker = "webcam + aruco";
  return c;
}

TEST(TrackerCalibration, SaveLoadRoundTripIsExact) {
  test::TempDir dir;
  auto c = sample_calibration();
  ASSERT_TRUE(save_tracker_calibration(dir / "t.json", c));
  auto back = load_tracker_calibration(dir / "t.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->tracker_to_screen, c.tracker_to_screen);  // doubles round-trip bit-exactly
  EXPECT_EQ(back->sample_count, 40);
  EXPECT_EQ(back->made_for_source, "opentrack");
  EXPECT_FALSE(back->created_utc.empty());
  EXPECT_NEAR(back->apply(Vec3(0, 0, 0)).y(), 1.9, 1e-12);
}

TEST(TrackerCalibration, SimilarityKeepsScale) {
  test::TempDir dir;
  auto c = sample_calibration();
  c.kind = TrackerCalibration::Kind::kSimilarity;
  c.tracker_to_screen.topLeftCorner<3, 3>() *= 0.01;  // a tracker reporting centimetres
  ASSERT_TRUE(save_tracker_calibration(dir / "s.json", c));
  auto back = load_tracker_calibration(dir / "s.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_NEAR(back->scale(), 0.01, 1e-12);
}

TEST(TrackerCalibration, RejectsNonRigidAndReflections) {
  auto c = sample_calibration();
  c.tracker_to_screen(0, 0) *= 1.1;
  EXPECT_FALSE(validate_tracker_calibration(c));
  c = sample_calibration();
  c.tracker_to_screen.col(0) *= -1;
  auto st = validate_tracker_calibration(c);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("determinant"), std::string::npos);
  c = sample_calibration();
  c.kind = TrackerCalibration::Kind::kRigid;
  c.tracker_to_screen.topLeftCorner<3, 3>() *= 2;
  st = validate_tracker_calibration(c);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("similarity"), std::string::npos);
}

TEST(TrackerCalibration, BadFilesNameTheField) {
  auto text = serialize_tracker_calibration(sample_calibration());
  auto bad_version = text;
  bad_version.replace(bad_version.find("\"version\": 1"), 12, "\"version\": 7");
  auto r = parse_tracker_calibration(bad_version, "cal.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cal.json: version: 7 is not a version this build knows (it reads 1)"),
            std::string::npos)
      << r.error().message;

  r = parse_tracker_calibration(R"({"format": "fogscreen-tracker-calibration", "version": 1, "kind": "rigid",
      "tracker_to_screen": [[1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})",
                                "cal.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("tracker_to_screen"), std::string::npos) << r.error().message;

  r = parse_tracker_calibration(R"({"format": "something-else", "version": 1})", "x.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("format"), std::string::npos);

  r = parse_tracker_calibration("{\"format\": ", "trunc.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("trunc.json:1"), std::string::npos) << r.error().message;

  auto typo = text;
  typo.replace(typo.find("\"notes\""), 7, "\"nots\"");
  r = parse_tracker_calibration(typo, "cal.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("nots"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace fog::tracking
