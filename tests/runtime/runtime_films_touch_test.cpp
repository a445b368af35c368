// Issue #18's per-film touch: a two-film site (the second film turned 90 degrees about y, facing
// the first film's model from the side) with a scripted scan source per film through the real
// touch pipeline, frames at simulated times and the null presenter.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "fog/runtime/check.hpp"
#include "fog/touch/touch_calibration.hpp"
#include "fog/test/support.hpp"
#include "runtime_harness.hpp"

namespace fog::runtime {
namespace {

using test::at;

// Film "front" is the test site's film (S_0 = R); film "side" stands 1.5 m to its right, its
// front facing -x (towards the cube at R's origin), with the same size so that the synthetic
// room's scanner placement fits both.
constexpr const char* kTwoFilms = R"({
  "version": 1,
  "name": "two films",
  "films": [
    {"name": "front", "width_m": 2.0, "height_m": 1.5},
    {"name": "side", "width_m": 2.0, "height_m": 1.5, "position_m": [1.5, 0, 0], "rotation_deg": [0, -90, 0],
     "touch": "touch_side"}
  ],
  "viewer": {"default_eye_front": [0.0, 0.0, 2.0], "default_eye_back": [0.0, 0.0, -2.0]},
  "outputs": [
    {"name": "front-front", "film": "front", "view": "front", "size_px": [160, 120]},
    {"name": "side-front", "film": "side", "view": "front", "size_px": [160, 120]}
  ],
  "scene": "first.json",
  "touch": {
    "scanner": {"port": "/dev/null-scanner"},
    "placement": {"position_m": [0.0, 0.80], "rotation_deg": -90}
  },
  "touch_side": {
    "scanner": {"port": "/dev/null-side-scanner"},
    "placement": {"position_m": [0.0, 0.80], "rotation_deg": -90},
    "record_file": "side_scans.log"
  },
  "runtime": {"idle_reset_s": 0}
})";

// `text` with its first `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The two-film site with its strokes per film (film index -> strokes), or the single-film test
// site with `front` alone; a Recorder and DirectManipulation as in runtime_harness.hpp.
struct FilmsHarness {
  fog::test::TempDir dir;
  Site site;
  std::unique_ptr<Devices> devices;
  std::unique_ptr<viewer::Presenter> presenter;
  std::unique_ptr<Runtime> runtime;
  test::Recorder* recorder = nullptr;

  FilmsHarness(bool two_films, std::vector<test::FingerStroke> front, std::vector<test::FingerStroke> side = {}) {
    clear_stop_request();
    auto file = test::write_test_site(dir.path());
    if (two_films) {
      file = dir.path() / "two_films.json";
      fog::test::write_text(file, kTwoFilms);
    }
    auto s = load_site(file);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    site = std::move(*s);
    auto setup = make_site_devices(site);
    EXPECT_TRUE(setup.ok());
    std::vector<uint64_t> totals;
    auto scripted = [&](std::vector<test::FingerStroke> strokes) {
      auto source = std::make_unique<test::ScriptedScanSource>(std::move(strokes), 12.0);
      totals.push_back(source->total());
      return source;
    };
    setup->scan_source = scripted(std::move(front));
    for (auto& f : setup->film_scanners) f.scan_source = scripted(std::move(side));
    setup->touch_options.lossless = true;
    setup->frame_clock = true;
    auto d = Devices::create(std::move(*setup));
    EXPECT_TRUE(d.ok());
    devices = std::move(*d);
    auto p = viewer::create_null_presenter();
    EXPECT_TRUE(p.ok());
    presenter = std::move(*p);
    RuntimeOptions options;
    options.watch_scene = false;
    runtime = std::make_unique<Runtime>(site, *devices, *presenter, options);
    auto rec = std::make_unique<test::Recorder>();
    recorder = rec.get();
    runtime->add_exhibit(std::move(rec));
    viewer::InteractionOptions io;
    io.idle_reset_s = 0;
    runtime->add_exhibit(std::make_unique<DirectManipulation>(io));
    Status first = runtime->load_first_scene();
    EXPECT_TRUE(first.ok()) << (first.ok() ? "" : first.error().message);
    devices->start();
    // Every scripted scan of every scanner through its pipeline before frames start.
    for (int i = 0; i < 500; ++i) {
      bool all = true;
      for (size_t f = 0; f < totals.size(); ++f) {
        auto* rt = devices->touch_runtime_of_film(f);
        all = all && rt && rt->stats().scans >= totals[f];
      }
      if (all) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~FilmsHarness() { devices->stop(); }

  void frames(double from_s, double to_s) {
    for (double t = from_s; t <= to_s + 1e-9; t += 0.04) {
      auto r = runtime->frame(at(t));
      ASSERT_TRUE(r.ok()) << r.error().message;
      ASSERT_TRUE(*r);
    }
  }
  // The model's turn since the scene file's pose (in R).
  Eigen::AngleAxisd turn() const {
    return Eigen::AngleAxisd(recorder->scene_pose.linear().inverse() * recorder->pose.linear());
  }
  const ExhibitTouch* first_down(size_t film) const {
    for (const auto& t : recorder->touches)
      if (t.film == film && t.phase == viewer::TouchPhase::kDown) return &t;
    return nullptr;
  }
};

TEST(SiteFilms, EveryFilmsTouchSectionIsReadWithItsFilmsSizeAndPaths) {
  fog::test::TempDir dir;
  test::write_test_site(dir.path());
  fog::test::write_text(dir.path() / "two_films.json", kTwoFilms);
  auto site = load_site(dir.path() / "two_films.json");
  ASSERT_TRUE(site.ok()) << site.error().message;
  ASSERT_EQ(site->film_touch.size(), 2u);
  EXPECT_EQ(site->film_touch[0].film, 0u);
  EXPECT_EQ(site->film_touch[0].section, "touch");
  EXPECT_EQ(site->film_touch[1].film, 1u);
  EXPECT_EQ(site->film_touch[1].section, "touch_side");
  EXPECT_EQ(site->film_touch[1].config.scanner.port, "/dev/null-side-scanner");
  EXPECT_EQ(site->film_touch[1].config.record_file, dir.path() / "side_scans.log") << "resolved like touch's";
  EXPECT_DOUBLE_EQ(site->film_touch[1].config.pipeline.film_size_m[0], 2.0);
  // Single-film code keeps the `touch` section's scanner.
  ASSERT_TRUE(site->touch.has_value());
  EXPECT_EQ(site->touch_film, 0u);
  EXPECT_EQ(site->touch->scanner.port, "/dev/null-scanner");
  auto setup = make_site_devices(*site);
  ASSERT_TRUE(setup.ok());
  EXPECT_EQ(setup->touch_name, "touch front");
  ASSERT_EQ(setup->film_scanners.size(), 1u);
  EXPECT_EQ(setup->film_scanners[0].film, 1u);
  EXPECT_EQ(setup->film_scanners[0].name, "touch side");

  // A film's own section is validated in the same pass: errors name the file and its JSON path.
  fog::test::write_text(dir.path() / "bad.json", replaced(kTwoFilms, "\"record_file\"", "\"record_fiel\""));
  auto typo = load_site(dir.path() / "bad.json");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message.find("bad.json: touch_side.record_fiel"), std::string::npos) << typo.error().message;

  // A `touch` section that no film uses (the first film names another) would be nobody's scanner.
  const std::string front_film = R"({"name": "front", "width_m": 2.0, "height_m": 1.5})";
  std::string orphan =
      replaced(kTwoFilms, front_film, front_film.substr(0, front_film.size() - 1) + R"(, "touch": "touch_side"})");
  orphan = replaced(orphan, ",\n     \"touch\": \"touch_side\"}", "}");
  fog::test::write_text(dir.path() / "orphan.json", orphan);
  auto nobody = load_site(dir.path() / "orphan.json");
  ASSERT_FALSE(nobody.ok());
  EXPECT_NE(nobody.error().message.find("orphan.json: touch: no film uses this section"), std::string::npos)
      << nobody.error().message;
}

TEST(RuntimeFilms, ATouchOnEachFilmPicksThroughThatFilmsGeometry) {
  // The same finger at the same time on both films: both scanners call it id 1.
  FilmsHarness h(true, {{3.0, 4.5, {0.0, 0.0}, {0.0, 0.0}}}, {{3.0, 4.5, {0.0, 0.0}, {0.0, 0.0}}});
  h.frames(0, 5.0);
  const ExhibitTouch* front = h.first_down(0);
  const ExhibitTouch* side = h.first_down(1);
  ASSERT_NE(front, nullptr);
  ASSERT_NE(side, nullptr);
  EXPECT_NE(front->id, side->id) << "ids stay unique over the films' scanners";
  EXPECT_EQ(front->id, exhibit_touch_id(1, 0, 2));
  EXPECT_EQ(side->id, exhibit_touch_id(1, 1, 2));
  EXPECT_EQ(exhibit_touch_id(7, 0, 1), 7u) << "one film: the scanner's own id";
  // Film 0: S = R, the ray from (0, 0, 2) through the film's centre enters the cube's +z face.
  ASSERT_TRUE(front->model.has_value());
  EXPECT_NEAR(front->hit_m.x(), 0.0, 0.02);
  EXPECT_NEAR(front->hit_m.z(), 0.2, 0.02);
  // The side film: its front eye (0, 0, 2) in S_1 is (-0.5, 0, 0) in R, and the ray from it
  // through the film's centre (1.5, 0, 0) enters the cube's -x face.
  ASSERT_TRUE(side->model.has_value());
  EXPECT_EQ(*side->model, 0u);
  EXPECT_EQ(side->side, Side::kFront);
  EXPECT_NEAR(side->eye_m.z(), 2.0, 1e-9) << "the eye stays in the film's S_i";
  EXPECT_NEAR(side->hit_m.x(), -0.2, 0.02);
  EXPECT_NEAR(side->hit_m.z(), 0.0, 0.02);
  EXPECT_NEAR(side->hit_model.x(), -0.2, 0.02);
  // Every event of a film carries it from down to up, and each contact has its own up.
  size_t ups = 0;
  for (const auto& t : h.recorder->touches) {
    EXPECT_EQ(t.id, t.film == 0 ? front->id : side->id);
    ups += t.phase == viewer::TouchPhase::kUp;
  }
  EXPECT_EQ(ups, 2u);
  EXPECT_EQ(h.runtime->stats().picks, 2u);
  EXPECT_EQ(h.runtime->stats().touches, 2u);
  // Each scanner by its film's name in the HUD.
  const auto status = h.devices->status(at(5.0), false);
  ASSERT_EQ(status.size(), 3u);
  EXPECT_EQ(status[1].name, "touch front");
  EXPECT_EQ(status[2].name, "touch side");
  EXPECT_TRUE(status[2].ok) << status[2].status;
}

TEST(RuntimeFilms, ADragOnTheTurnedFilmTurnsTheModelAboutThatFilmsAxes) {
  // The same diagonal drag (a yaw and a pitch) on the single film and on the side film: seen in
  // each film's own frame the model turns the same, so in R the side film's turn is the single
  // film's carried through the side film's rotation (pitch about R's z there instead of x).
  const test::FingerStroke drag{3.0, 4.5, {-0.05, -0.05}, {0.15, 0.15}};
  FilmsHarness single(false, {drag});
  single.frames(0, 5.0);
  FilmsHarness two(true, {}, {drag});
  two.frames(0, 5.0);
  ASSERT_NE(two.first_down(1), nullptr);
  ASSERT_EQ(two.first_down(0), nullptr);
  ASSERT_TRUE(two.first_down(1)->model.has_value());
  const Eigen::AngleAxisd a_single = single.turn(), a_side = two.turn();
  ASSERT_GT(a_single.angle(), 0.2) << "the drag turned the model";
  EXPECT_NEAR(a_side.angle(), a_single.angle(), 0.02);
  const Eigen::Matrix3d Rf = two.site.installation.T_R_from_S(1).linear();
  EXPECT_LT((a_side.axis() - Rf * a_single.axis()).norm(), 0.05)
      << "side axis " << a_side.axis().transpose() << ", single axis " << a_single.axis().transpose();
  // Not the single film's axis in R: the pitch part is about the side film's x (R's z).
  EXPECT_GT((a_side.axis() - a_single.axis()).norm(), 0.3);
}

TEST(CheckFilms, EveryFilmsScannerIsCheckedUnderItsSection) {
  // Neither scanner port exists here: each is reported under its own section.
  fog::test::TempDir dir;
  test::write_test_site(dir.path());
  fog::test::write_text(dir.path() / "two_films.json", kTwoFilms);
  CheckOptions options;
  options.display = false;
  const auto r = check_site(dir.path() / "two_films.json", options);
  bool front = false, side = false;
  for (const auto& p : r.problems) {
    front = front || p.field == "touch.scanner.port";
    side = side || p.field == "touch_side.scanner.port";
  }
  std::string all;
  for (const auto& p : r.problems) all += format_problem(p) + "\n";
  EXPECT_TRUE(front) << all;
  EXPECT_TRUE(side) << all;
  EXPECT_EQ(r.scenes_checked, 1u) << all;
}

TEST(CheckFilms, EveryFilmsTouchCalibrationIsCheckedAgainstItsOwnFilm) {
  // The side film is 1.6 m wide; its scanner's calibration was made for a 2 m film (the front
  // film's size): `check` and `run` warn about that file, and the front scanner's fits.
  fog::test::TempDir dir;
  test::write_test_site(dir.path());
  auto write_calibration = [&](const std::string& name, double width_m) {
    touch::TouchCalibration cal;
    cal.film_size_m = {width_m, 1.5};
    cal.points = 9;
    ASSERT_TRUE(touch::save_touch_calibration(cal, dir.path() / name).ok());
  };
  write_calibration("front_touch.json", 2.0);
  write_calibration("side_touch.json", 2.0);
  std::string text = replaced(kTwoFilms, R"({"name": "side", "width_m": 2.0)", R"({"name": "side", "width_m": 1.6)");
  text = replaced(text, R"("scanner": {"port": "/dev/null-scanner"},)",
                  R"("scanner": {"port": "/dev/null-scanner"}, "calibration_file": "front_touch.json",)");
  text = replaced(text, R"("scanner": {"port": "/dev/null-side-scanner"},)",
                  R"("scanner": {"port": "/dev/null-side-scanner"}, "calibration_file": "side_touch.json",)");
  fog::test::write_text(dir.path() / "two_films.json", text);
  auto site = load_site(dir.path() / "two_films.json");
  ASSERT_TRUE(site.ok()) << site.error().message;
  const auto warnings = calibration_warnings(*site);
  std::string all;
  for (const auto& w : warnings) all += w + "\n";
  ASSERT_EQ(warnings.size(), 1u) << all;
  EXPECT_NE(warnings[0].find("side_touch.json"), std::string::npos) << all;
  EXPECT_NE(warnings[0].find("made for a 2.000 x 1.500 m film but the installation's is 1.600 x 1.500 m"),
            std::string::npos)
      << all;
  CheckOptions options;
  options.display = false;
  const auto r = check_site(dir.path() / "two_films.json", options);
  bool side_warned = false;
  for (const auto& p : r.problems) {
    side_warned =
        side_warned || (p.severity == Severity::kWarning && p.file.find("side_touch.json") != std::string::npos);
  }
  all.clear();
  for (const auto& p : r.problems) all += format_problem(p) + "\n";
  EXPECT_TRUE(side_warned) << all;
}

}  // namespace
}  // namespace fog::runtime
