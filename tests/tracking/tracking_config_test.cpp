#include "fog/tracking/tracking_config.hpp"

#include <gtest/gtest.h>

#include "fog/test/support.hpp"
#include "fog/tracking/tracker_calibration.hpp"

namespace fog::tracking {
namespace {

struct Parsed {
  TrackingConfig config;
  std::vector<std::string> errors;
};

Parsed parse(const std::string& text) {
  Parsed p;
  auto json = parse_json(text, "inst.json");
  EXPECT_TRUE(json) << json.error().message;
  Diagnostics diag("inst.json");
  JsonObject section((*json)["tracking"], "tracking", diag);
  parse_tracking_section(section, p.config);
  p.errors = diag.messages();
  return p;
}

bool has_error(const Parsed& p, const std::string& needle) {
  for (auto& e : p.errors)
    if (e.find(needle) != std::string::npos) return true;
  return false;
}

TEST(TrackingConfig, ParsesEveryField) {
  auto p = parse(R"({"tracking": {
    "source": "camera-marker",
    "camera": {"device": 2, "intrinsics_file": "cam.yml", "width_px": 1280, "height_px": 720, "fps": 30},
    "face": {"face_width_m": 0.16, "full_detect_interval": 5},
    "marker": {"dictionary": "DICT_APRILTAG_36h11", "id": 7, "size_m": 0.1, "marker_to_eye_m": [0, -0.09, -0.08]},
    "opentrack": {"host": "0.0.0.0", "port": 5555},
    "vrpn": {"host": "10.0.0.5", "port": 3884, "tracker": "Head", "sensor": 1, "expected_rate_hz": 120,
             "idle_timeout_s": 5},
    "filter": {"min_cutoff_hz": 0.5, "beta": 3, "d_cutoff_hz": 2, "max_jump_m": 0.4, "prediction_s": 0.04},
    "timeout_s": 0.8,
    "tracker_to_screen": {"position_m": [0, 1.5, 0], "rotation_deg": [0, 0, 180]}
  }})");
  EXPECT_TRUE(p.errors.empty()) << p.errors.front();
  const auto& c = p.config;
  EXPECT_EQ(c.source, "camera-marker");
  EXPECT_EQ(c.camera.device, 2);
  EXPECT_EQ(c.camera.width_px, 1280);
  EXPECT_DOUBLE_EQ(c.face.face_width_m, 0.16);
  EXPECT_EQ(c.marker.dictionary, "DICT_APRILTAG_36h11");
  EXPECT_EQ(c.marker.id, 7);
  EXPECT_DOUBLE_EQ(c.marker.marker_to_eye_m[1], -0.09);
  EXPECT_EQ(c.opentrack.port, 5555);
  EXPECT_EQ(c.vrpn.tracker, "Head");
  EXPECT_DOUBLE_EQ(c.vrpn.expected_rate_hz, 120);
  EXPECT_DOUBLE_EQ(c.vrpn.idle_timeout_s, 5);
  EXPECT_DOUBLE_EQ(c.filter.one_euro.beta, 3);
  EXPECT_DOUBLE_EQ(c.filter.prediction_s, 0.04);
  EXPECT_DOUBLE_EQ(c.filter.timeout_s, 0.8);
  ASSERT_TRUE(c.tracker_to_screen);
  EXPECT_NEAR((*c.tracker_to_screen * Vec3(1, 0, 0) - Vec3(-1, 1.5, 0)).norm(), 0, 1e-12);
}

TEST(TrackingConfig, ErrorsNameTheJsonPath) {
  auto p = parse(R"({"tracking": {"source": "kinect", "filter": {"beta": -1, "predicton_s": 0.1},
                                  "marker": {"dictionary": "DICT_4X4_51"}, "vrpn": {"port": 70000}}})");
  EXPECT_TRUE(has_error(p, "tracking.source")) << testing::PrintToString(p.errors);
  EXPECT_TRUE(has_error(p, "tracking.filter.beta"));
  EXPECT_TRUE(has_error(p, "predicton_s"));  // unknown key, with a did-you-mean
  EXPECT_TRUE(has_error(p, "prediction_s"));
  EXPECT_TRUE(has_error(p, "tracking.marker.dictionary"));
  EXPECT_TRUE(has_error(p, "tracking.vrpn.port"));
}

TEST(TrackingConfig, PathSourceNeedsAFile) {
  auto p = parse(R"({"tracking": {"source": "path"}})");
  EXPECT_TRUE(has_error(p, "tracking.path"));
  p = parse(R"({"tracking": {"source": "replay", "replay": {}}})");
  EXPECT_TRUE(has_error(p, "tracking.replay.file"));
}

TEST(TrackingConfig, TrackerToScreenPrefersTheCalibrationFile) {
  test::TempDir dir;
  TrackingConfig c;
  auto identity = resolve_tracker_to_screen(c, dir.path());
  ASSERT_TRUE(identity);
  EXPECT_EQ(*identity, Mat4::Identity());
  c.tracker_to_screen = make_transform(Vec3(0, 1, 0), Vec3(0, 0, 0));
  EXPECT_NEAR((*resolve_tracker_to_screen(c, dir.path()))(1, 3), 1.0, 1e-12);
  TrackerCalibration cal;
  cal.tracker_to_screen = make_transform(Vec3(0, 2, 0), Vec3(0, 0, 0)).matrix();
  ASSERT_TRUE(save_tracker_calibration(dir / "tracker.json", cal));
  c.calibration_file = "tracker.json";  // relative: against the installation's folder
  auto m = resolve_tracker_to_screen(c, dir.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_NEAR((*m)(1, 3), 2.0, 1e-12);
  c.calibration_file = "missing.json";
  auto missing = resolve_tracker_to_screen(c, dir.path());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("missing.json"), std::string::npos);
}

TEST(TrackingConfig, MakeHeadSourceReportsMissingFiles) {
  test::TempDir dir;
  TrackingConfig c;
  EXPECT_FALSE(make_head_source(c, dir.path()));  // "none"
  c.source = "path";
  c.path_file = "walk.json";
  auto r = make_head_source(c, dir.path());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("walk.json"), std::string::npos);
  test::write_text(
      dir / "walk.json",
      R"({"version": 1, "interpolation": "linear", "keys": [{"t": 0, "eye_m": [0, 0, 2]}, {"t": 1, "eye_m": [0, 0, 1]}]})");
  r = make_head_source(c, dir.path());
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ((*r)->frame(), SampleFrame::kScreen);
  c.source = "camera-marker";
  c.camera.video_file = "nope.avi";
  r = make_head_source(c, dir.path());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("nope.avi"), std::string::npos);
  c.source = "camera-face";
  c.camera.video_file.clear();
  c.face.cascade = (dir / "no_cascade.xml").string();
  r = make_head_source(c, dir.path());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no_cascade.xml"), std::string::npos);
  c.source = "opentrack";
  r = make_head_source(c, dir.path());
  ASSERT_TRUE(r);
  EXPECT_NE((*r)->describe().find("4242"), std::string::npos);
}

TEST(TrackingConfig, ViewersListAndItsErrors) {
  auto p = parse(R"({"tracking": {
    "source": "vrpn", "vrpn": {"tracker": "Heads"},
    "viewers": [{"name": "red cap", "target": 4, "ipd_m": 0.061}, {"name": "blue cap", "target": 2}],
    "confirm_samples": 3, "forget_after_s": 4, "owner_policy": "centre", "owner_dwell_s": 2
  }})");
  EXPECT_TRUE(p.errors.empty()) << p.errors.front();
  const auto& c = p.config;
  EXPECT_EQ(c.max_viewers, 2);  // from the list
  ASSERT_EQ(c.viewers.size(), 2u);
  EXPECT_EQ(c.viewers[0].name, "red cap");
  EXPECT_EQ(c.viewers[1].target, 2);
  EXPECT_DOUBLE_EQ(c.viewers[0].ipd_m, 0.061);
  EXPECT_EQ(c.owner_policy, "centre");
  EXPECT_DOUBLE_EQ(c.owner_dwell_s, 2);
  EXPECT_EQ(viewer_name(c, 0), "red cap");
  EXPECT_EQ(viewer_name(c, 5), "viewer 5");
  auto o = resolve_multi_head_options(c, ".");
  ASSERT_TRUE(o);
  EXPECT_EQ(o->fixed_targets, (std::vector<int>{4, 2}));
  EXPECT_EQ(o->confirm_samples, 3);
  EXPECT_DOUBLE_EQ(o->forget_after_s, 4);

  // Calibration with viewer 1's target: a single-viewer VRPN section for sensor 2.
  auto cal = config_for_one_viewer(c, 1);
  ASSERT_TRUE(cal) << cal.error().message;
  EXPECT_EQ(cal->vrpn.sensor, 2);
  EXPECT_EQ(cal->max_viewers, 1);
  EXPECT_TRUE(cal->viewers.empty());
  auto none = config_for_one_viewer(c, 2);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no viewer 2"), std::string::npos);

  // A single-viewer section is unchanged: one viewer, no fixed identities.
  auto one = parse(R"({"tracking": {"source": "opentrack"}})");
  EXPECT_TRUE(one.errors.empty());
  EXPECT_EQ(one.config.max_viewers, 1);
  EXPECT_TRUE(resolve_multi_head_options(one.config, ".")->fixed_targets.empty());

  auto bad = parse(R"({"tracking": {"source": "vrpn", "max_viewers": 1,
    "owner_policy": "loudest", "viewers": [{"target": 1}, {"target": 1}, {"port": 5}, {"colour": "red"}]}})");
  EXPECT_TRUE(has_error(bad, "tracking.max_viewers")) << bad.errors.front();
  EXPECT_TRUE(has_error(bad, "is also viewers[0]'s"));
  EXPECT_TRUE(has_error(bad, "give every viewer a \"target\""));
  EXPECT_TRUE(has_error(bad, "colour"));
  EXPECT_TRUE(has_error(bad, "tracking.owner_policy"));

  // Two eye paths: two simulated viewers, path.file not needed.
  test::TempDir dir;
  auto paths = parse(R"({"tracking": {"source": "path",
    "viewers": [{"path_file": "a.json"}, {"path_file": "b.json"}]}})");
  EXPECT_TRUE(paths.errors.empty()) << paths.errors.front();
  auto missing = make_head_source(paths.config, dir.path());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("a.json"), std::string::npos) << missing.error().message;
}

}  // namespace
}  // namespace fog::tracking
