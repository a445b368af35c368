// Camera tracking on images: the marker pipeline on synthesised frames at known poses, the face
// pipeline's geometry on injected boxes, and face detection on the real images that Debian's
// opencv-doc package ships (skipped when it is not installed).
#include "fog/tracking/camera.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <condition_variable>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "fog/test/support.hpp"
#include "fog/tracking/head_tracker.hpp"
#include "fog/tracking/multi_head_filter.hpp"
#include "marker_scene.hpp"

namespace fog::tracking {
namespace {

std::filesystem::path opencv_samples_dir() {
  if (const char* env = std::getenv("FOG_OPENCV_SAMPLES_DIR")) return env;
  return "/usr/share/doc/opencv-doc/examples/data";
}

#define REQUIRE_OPENCV_SAMPLE(name)                            \
  if (!std::filesystem::exists(opencv_samples_dir() / (name))) \
  GTEST_SKIP() << (opencv_samples_dir() / (name)).string()     \
               << " absent (install Debian's opencv-doc, or set FOG_OPENCV_SAMPLES_DIR)"

GrayImage view(const cv::Mat& m) { return {m.data, m.cols, m.rows, int(m.step)}; }

// A 15 cm marker on a cap, seen by a 640x480 camera with a 40 deg lens (a viewing zone of
// 1-3 m in front of the film).
constexpr double kMarkerTestFovDeg = 40;
constexpr double kMaxLateralErrorM = 0.005;
constexpr double kMaxDepthErrorPerM2 = 0.002;

struct PoseCase {
  double x, y, z, yaw_deg, pitch_deg;
};

class MarkerPose : public testing::TestWithParam<PoseCase> {};

TEST_P(MarkerPose, RecoversTheEyeWithinMillimetres) {
  const PoseCase c = GetParam();
  test::MarkerScene scene;
  scene.k = guess_intrinsics(640, 480, kMarkerTestFovDeg);
  scene.R = test::facing_camera(c.yaw_deg, c.pitch_deg);
  scene.t = Vec3(c.x, c.y, c.z);
  MarkerConfig cfg;
  cfg.size_m = scene.size_m;
  cfg.marker_to_eye_m = {0.0, -0.09, -0.08};  // marker on a cap brim: eyes below and behind it
  auto tracker = MarkerTracker::create(cfg, scene.k);
  ASSERT_TRUE(tracker) << tracker.error().message;
  Vec3 offset(cfg.marker_to_eye_m[0], cfg.marker_to_eye_m[1], cfg.marker_to_eye_m[2]);
  Vec3 truth = scene.R * offset + scene.t;
  double worst_lateral = 0, worst_depth = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    cv::Mat img = render_marker_scene(scene, seed);
    auto s = (*tracker)->process(view(img), Time{});
    ASSERT_TRUE(s) << "marker not found at z = " << c.z;
    Vec3 err = s->position_m - truth;
    worst_lateral = std::max(worst_lateral, err.head<2>().norm());
    worst_depth = std::max(worst_depth, std::fabs(err.z()));
    ASSERT_TRUE(s->orientation);
    EXPECT_LT(s->orientation->angularDistance(Eigen::Quaterniond(scene.R)), 0.1);  // rad
  }
  std::printf("marker z %.1f m yaw %.0f pitch %.0f: eye error lateral %.2f mm, depth %.2f mm\n", c.z, c.yaw_deg,
              c.pitch_deg, worst_lateral * 1e3, worst_depth * 1e3);
  // Lateral error stays at a few mm; depth error grows with distance squared (corner noise over
  // a shrinking marker), so it is bounded relative to z^2.
  EXPECT_LT(worst_lateral, kMaxLateralErrorM) << "z = " << c.z;
  EXPECT_LT(worst_depth, kMaxDepthErrorPerM2 * c.z * c.z) << "z = " << c.z;
}

INSTANTIATE_TEST_SUITE_P(OneToThreeMetres, MarkerPose,
                         testing::Values(PoseCase{0, 0, 1.0, 0, 0}, PoseCase{0.2, -0.1, 1.0, 25, 10},
                                         PoseCase{-0.3, 0.1, 1.5, -20, -15}, PoseCase{0, 0, 2.0, 0, 0},
                                         PoseCase{0.4, 0.2, 2.0, 30, 0}, PoseCase{-0.5, 0, 2.5, 15, 15},
                                         PoseCase{0, 0, 3.0, 0, 0}, PoseCase{0.6, -0.3, 3.0, -25, 10}));

TEST(MarkerTracker, IgnoresOtherIdsAndEmptyFrames) {
  test::MarkerScene scene;
  scene.id = 3;
  cv::Mat img = render_marker_scene(scene);
  MarkerConfig cfg;
  cfg.size_m = scene.size_m;
  cfg.id = 4;
  auto tracker = MarkerTracker::create(cfg, scene.k);
  ASSERT_TRUE(tracker);
  EXPECT_FALSE((*tracker)->process(view(img), Time{}));
  cfg.id = -1;  // any marker
  auto any = MarkerTracker::create(cfg, scene.k);
  EXPECT_TRUE((*any)->process(view(img), Time{}));
  cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  EXPECT_FALSE((*any)->process(view(blank), Time{}));
  cfg.dictionary = "DICT_9X9_1";
  EXPECT_FALSE(MarkerTracker::create(cfg, scene.k));
}

// The names the config accepts (fog::tracking, no OpenCV) are exactly those the camera library
// builds a dictionary for.
TEST(MarkerTracker, EveryConfigDictionaryNameBuildsADictionary) {
  test::MarkerScene scene;
  for (const auto& name : marker_dictionary_names()) {
    MarkerConfig cfg;
    cfg.dictionary = name;
    EXPECT_TRUE(MarkerTracker::create(cfg, scene.k)) << name;
  }
  EXPECT_EQ(marker_dictionary_names().size(), 21u);
}

TEST(MarkerTracker, AprilTagDictionaryWorks) {
  test::MarkerScene scene;
  scene.dictionary = cv::aruco::DICT_APRILTAG_36h11;
  scene.id = 11;
  scene.t = Vec3(0.1, 0, 1.5);
  MarkerConfig cfg;
  cfg.dictionary = "DICT_APRILTAG_36h11";
  cfg.id = 11;
  cfg.size_m = scene.size_m;
  auto tracker = MarkerTracker::create(cfg, scene.k);
  ASSERT_TRUE(tracker);
  auto s = (*tracker)->process(view(render_marker_scene(scene)), Time{});
  ASSERT_TRUE(s);
  EXPECT_LT((s->position_m - scene.t).norm(), 0.01);
}

TEST(FaceGeometry, BoxToEyeInvertsTheProjection) {
  CameraIntrinsics k = guess_intrinsics(640, 480, 60);
  FaceConfig face;
  for (Vec3 eye : {Vec3(0, 0, 1), Vec3(0.3, -0.2, 2), Vec3(-0.5, 0.1, 3)}) {
    // The box a face of face_width_m whose eyes are at `eye` projects to.
    double w = k.fx * face.face_width_m / eye.z();
    double h = w;  // Haar boxes are square
    double u = k.fx * eye.x() / eye.z() + k.cx, v = k.fy * eye.y() / eye.z() + k.cy;
    FaceBox box{u - w / 2, v - face.eye_height_fraction * h, w, h};
    EXPECT_NEAR((face_box_to_eye(box, k, face) - eye).norm(), 0, 1e-9);
  }
  // Depth from the width prior: a box half as wide is twice as far.
  FaceBox near{300, 200, 100, 100}, far{300, 200, 50, 50};
  EXPECT_NEAR(face_box_to_eye(far, k, face).z(), 2 * face_box_to_eye(near, k, face).z(), 1e-12);
}

TEST(CameraIntrinsics, ReadsOpenCvFileStorageAndScales) {
  fog::test::TempDir dir;
  {
    cv::FileStorage fs((dir / "cam.yml").string(), cv::FileStorage::WRITE);
    fs << "image_width" << 1280 << "image_height" << 720;
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(900, 0, 640, 0, 905, 360, 0, 0, 1));
    fs << "distortion_coefficients" << cv::Mat(cv::Matx<double, 1, 5>(0.1, -0.05, 0, 0, 0.01));
  }
  auto k = load_camera_intrinsics(dir / "cam.yml");
  ASSERT_TRUE(k) << k.error().message;
  EXPECT_DOUBLE_EQ(k->fx, 900);
  EXPECT_DOUBLE_EQ(k->fy, 905);
  EXPECT_EQ(k->distortion.size(), 5u);
  EXPECT_EQ(k->width_px, 1280);
  auto half = scale_intrinsics(*k, 640, 360);
  EXPECT_DOUBLE_EQ(half.fx, 450);
  EXPECT_NEAR(half.cx, 319.75, 1e-12);

  fog::test::write_text(dir / "bad.yml", "%YAML:1.0\n---\nimage_width: 640\n");
  auto bad = load_camera_intrinsics(dir / "bad.yml");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("camera_matrix"), std::string::npos);
  fog::test::write_text(dir / "junk.yml", "not yaml at all: [");
  EXPECT_FALSE(load_camera_intrinsics(dir / "junk.yml"));
  EXPECT_FALSE(load_camera_intrinsics(dir / "missing.yml"));
}

TEST(CameraIntrinsics, ReadsOpenCvsOwnCalibrationOutput) {
  REQUIRE_OPENCV_SAMPLE("left_intrinsics.yml");
  auto k = load_camera_intrinsics(opencv_samples_dir() / "left_intrinsics.yml");
  ASSERT_TRUE(k) << k.error().message;
  EXPECT_NEAR(k->fx, 535.9, 0.1);
  EXPECT_EQ(k->width_px, 640);
  EXPECT_EQ(k->distortion.size(), 5u);
}

TEST(FaceTracker, FindsTheFaceInARealPhoto) {
  REQUIRE_OPENCV_SAMPLE("messi5.jpg");
  cv::Mat img = cv::imread((opencv_samples_dir() / "messi5.jpg").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  FaceConfig face;
  face.detect_scale = 1.0;
  face.min_face_px = 30;
  auto tracker = FaceTracker::create(face, guess_intrinsics(img.cols, img.rows, 60));
  ASSERT_TRUE(tracker) << tracker.error().message;
  auto s = (*tracker)->process(view(img), Time{});
  ASSERT_TRUE(s);
  auto box = (*tracker)->last_box();
  ASSERT_TRUE(box);
  // The player's face, about 80 px wide near (286, 104) in the 548x342 photo.
  EXPECT_NEAR(box->x + box->width / 2, 286, 20);
  EXPECT_NEAR(box->width, 81, 20);
  EXPECT_GT(s->position_m.z(), 0.3);
  EXPECT_LT(s->position_m.z(), 3);
}

TEST(FaceTracker, TracksTheFaceThroughARealVideoWithRoiSearch) {
  REQUIRE_OPENCV_SAMPLE("Megamind.avi");
  cv::VideoCapture cap((opencv_samples_dir() / "Megamind.avi").string());
  ASSERT_TRUE(cap.isOpened());
  cv::Mat frame, gray;
  std::unique_ptr<FaceTracker> tracker;
  int frames = 0, found = 0, roi_hits = 0;
  Vec3 previous = Vec3::Zero();
  int big_steps = 0;
  while (cap.read(frame) && frames < 120) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    if (!tracker) {
      auto t = FaceTracker::create(FaceConfig{}, guess_intrinsics(gray.cols, gray.rows, 60));
      ASSERT_TRUE(t);
      tracker = std::move(*t);
    }
    ++frames;
    auto s = tracker->process(view(gray), Time{});
    if (!s) continue;
    if (found > 0 && (s->position_m - previous).norm() > 0.25) ++big_steps;
    previous = s->position_m;
    ++found;
    if (s->confidence < 1) ++roi_hits;
  }
  EXPECT_EQ(frames, 120);
  EXPECT_GT(found, 110);           // the face is in every frame of the clip
  EXPECT_GT(roi_hits, found / 2);  // most frames take the cheap ROI path
  // Consecutive frames (24 fps) agree within 25 cm except at the clip's few shot changes and
  // head turns where the detector re-acquires (measured: 4 of 119 steps); HeadFilter's jump
  // rejection handles those downstream.
  EXPECT_LE(big_steps, 6);
}

// The real CameraSource end to end: a synthesised marker video written to disk, read back
// through cv::VideoCapture on the source's own thread.
TEST(CameraSource, MarkerModeReadsAVideoFile) {
  fog::test::TempDir dir;
  test::MarkerScene scene;
  scene.t = Vec3(0.1, -0.05, 1.5);
  auto video = dir / "marker.avi";
  {
    cv::VideoWriter w(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(640, 480), false);
    if (!w.isOpened()) GTEST_SKIP() << "this OpenCV build cannot write MJPG video";
    for (int i = 0; i < 10; ++i) w.write(render_marker_scene(scene, unsigned(i + 1)));
  }
  {
    cv::FileStorage fs((dir / "cam.yml").string(), cv::FileStorage::WRITE);
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(scene.k.fx, 0, scene.k.cx, 0, scene.k.fy, scene.k.cy, 0, 0, 1));
  }
  TrackingConfig c;
  c.source = "camera-marker";
  c.camera.video_file = "marker.avi";
  c.camera.intrinsics_file = "cam.yml";
  c.marker.size_m = scene.size_m;
  auto source = make_head_source(c, dir.path());
  ASSERT_TRUE(source) << source.error().message;
  std::mutex m;
  std::condition_variable cv;
  std::vector<HeadSample> got;
  ASSERT_TRUE((*source)->start([&](const HeadSample& s) {
    std::lock_guard lock(m);
    got.push_back(s);
    cv.notify_all();
  }));
  {
    std::unique_lock lock(m);
    cv.wait_for(lock, std::chrono::seconds(30), [&] { return got.size() >= 10; });
  }
  (*source)->stop();
  ASSERT_EQ(got.size(), 10u);
  for (auto& s : got) EXPECT_LT((s.position_m - scene.t).norm(), 0.01);  // JPEG-compressed frames
  EXPECT_EQ((*source)->stats().received, 10u);
}

// ---- several viewers ------------------------------------------------------------------------

// Megamind.avi's opening shot (frames 1-97, 24 fps) has two people: the woman in front, about
// 165 px wide left of centre, and a man at a table behind her, about 85 px wide near x = 480.
constexpr int kMegamindTwoShotFrames = 97;
constexpr double kMegamindManMinX = 400;  // box centres right of this are the man's

TEST(FaceTracker, FindsBothPeopleInARealFrame) {
  REQUIRE_OPENCV_SAMPLE("Megamind.avi");
  cv::VideoCapture cap((opencv_samples_dir() / "Megamind.avi").string());
  ASSERT_TRUE(cap.isOpened());
  cv::Mat frame, gray;
  for (int i = 0; i <= 20; ++i) ASSERT_TRUE(cap.read(frame));
  cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  auto tracker = FaceTracker::create(FaceConfig{}, guess_intrinsics(gray.cols, gray.rows, 60));
  ASSERT_TRUE(tracker);
  const auto heads = (*tracker)->process_all(view(gray), Time{}, 4);
  const auto& boxes = (*tracker)->last_boxes();
  ASSERT_EQ(heads.size(), boxes.size());
  ASSERT_GE(boxes.size(), 2u);
  // Largest (nearest) first: the woman, then the man behind her.
  EXPECT_NEAR(boxes[0].x + boxes[0].width / 2, 359, 25);
  EXPECT_NEAR(boxes[0].width, 176, 30);
  EXPECT_NEAR(boxes[1].x + boxes[1].width / 2, 481, 25);
  EXPECT_NEAR(boxes[1].width, 84, 20);
  EXPECT_LT(heads[0].position_m.z(), heads[1].position_m.z());  // she is nearer the camera
  EXPECT_EQ(heads[0].target, -1);
  // The single-viewer call still gives just the largest face.
  auto single = FaceTracker::create(FaceConfig{}, guess_intrinsics(gray.cols, gray.rows, 60));
  ASSERT_TRUE(single);
  const auto one = (*single)->process(view(gray), Time{});
  ASSERT_TRUE(one);
  EXPECT_NEAR(one->position_m.z(), heads[0].position_m.z(), 1e-9);
}

TEST(FaceTracker, KeepsBothIdsThroughARealVideo) {
  REQUIRE_OPENCV_SAMPLE("Megamind.avi");
  cv::VideoCapture cap((opencv_samples_dir() / "Megamind.avi").string());
  ASSERT_TRUE(cap.isOpened());
  const double fps = cap.get(cv::CAP_PROP_FPS) > 0 ? cap.get(cv::CAP_PROP_FPS) : 24;
  cv::Mat frame, gray;
  std::unique_ptr<FaceTracker> tracker;
  MultiHeadOptions o;
  o.max_viewers = 2;
  o.confirm_samples = 5;
  o.depth_weight = 0.25;  // what resolve_multi_head_options gives camera-face
  MultiHeadFilter filter(o);
  std::map<int, bool> id_is_man;
  int frames = 0, both = 0, wrong = 0;
  while (cap.read(frame) && frames <= kMegamindTwoShotFrames) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    if (!tracker) {
      auto t = FaceTracker::create(FaceConfig{}, guess_intrinsics(gray.cols, gray.rows, 60));
      ASSERT_TRUE(t);
      tracker = std::move(*t);
    }
    const Time stamp = time_from_seconds(10 + frames / fps);
    ++frames;
    const auto heads = tracker->process_all(view(gray), stamp, 2);
    const auto& boxes = tracker->last_boxes();
    std::set<int> ids;
    for (size_t i = 0; i < heads.size(); ++i) {
      const auto out = filter.update(heads[i], SampleFrame::kTracker);
      if (!out) continue;
      const bool man = boxes[i].x + boxes[i].width / 2 > kMegamindManMinX;
      auto [it, fresh] = id_is_man.try_emplace(out->viewer_id, man);
      if (it->second != man) ++wrong;
      ids.insert(out->viewer_id);
    }
    if (ids.size() == 2) ++both;
  }
  ASSERT_GT(frames, kMegamindTwoShotFrames);
  EXPECT_EQ(wrong, 0);              // an id never moves to the other person
  EXPECT_EQ(id_is_man.size(), 2u);  // two people, two ids (no id lost and re-issued)
  EXPECT_GT(both, frames * 3 / 4);  // both tracked in most frames (after the 5-frame confirmation)
  std::printf("Megamind opening shot: both viewers tracked in %d of %d frames\n", both, frames);
}

TEST(MarkerTracker, ReportsEveryFollowedMarker) {
  test::MarkerScene a, b;
  a.id = 7;
  a.t = Vec3(-0.35, 0.0, 1.6);
  b.id = 3;
  b.t = Vec3(0.30, 0.05, 2.0);
  const cv::Mat img = test::render_marker_scenes({a, b});
  MarkerConfig cfg;
  cfg.size_m = a.size_m;
  auto tracker = MarkerTracker::create(cfg, a.k);
  ASSERT_TRUE(tracker);
  auto all = (*tracker)->process_all(view(img), Time{}, {});
  ASSERT_EQ(all.size(), 2u);
  for (const auto& s : all) {
    ASSERT_TRUE(s.target == 7 || s.target == 3);
    EXPECT_LT((s.position_m - (s.target == 7 ? a.t : b.t)).norm(), 0.01) << "marker " << s.target;
  }
  const auto only = (*tracker)->process_all(view(img), Time{}, {3});
  ASSERT_EQ(only.size(), 1u);
  EXPECT_EQ(only[0].target, 3);
}

// Two marker-wearing viewers through the real CameraSource (a video file on its own thread),
// identities fixed by the site's viewers list.
TEST(CameraSource, MarkerModeFollowsEveryListedViewer) {
  fog::test::TempDir dir;
  test::MarkerScene a, b, stranger;
  a.id = 7;
  a.t = Vec3(-0.3, 0.0, 1.6);
  b.id = 3;
  b.t = Vec3(0.3, 0.05, 2.0);
  stranger.id = 11;
  stranger.t = Vec3(0.0, -0.3, 2.4);
  auto video = dir / "markers.avi";
  {
    cv::VideoWriter w(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(640, 480), false);
    if (!w.isOpened()) GTEST_SKIP() << "this OpenCV build cannot write MJPG video";
    for (int i = 0; i < 10; ++i) w.write(test::render_marker_scenes({a, b, stranger}, unsigned(i + 1)));
  }
  TrackingConfig c;
  c.source = "camera-marker";
  c.camera.video_file = "markers.avi";
  c.camera.horizontal_fov_deg = 60;  // MarkerScene's camera
  c.marker.size_m = a.size_m;
  c.max_viewers = 2;
  c.viewers = {{.name = "red cap", .target = 3}, {.name = "blue cap", .target = 7}};
  auto source = make_head_source(c, dir.path());
  ASSERT_TRUE(source) << source.error().message;
  auto options = resolve_multi_head_options(c, dir.path());
  ASSERT_TRUE(options);
  EXPECT_EQ(options->fixed_targets, (std::vector<int>{3, 7}));
  std::mutex m;
  std::condition_variable cv;
  std::vector<HeadSample> got;
  HeadTracker tracker(std::move(*source), *options);
  ASSERT_TRUE(tracker.start(
      [&](const HeadSample& s) {
        std::lock_guard lock(m);
        got.push_back(s);
        cv.notify_all();
      },
      HeadTracker::Deliver::kEvery));
  {
    std::unique_lock lock(m);
    cv.wait_for(lock, std::chrono::seconds(30), [&] { return got.size() >= 20; });
  }
  tracker.stop();
  ASSERT_EQ(got.size(), 20u);  // the stranger's marker 11 is not a viewer
  for (const auto& s : got) {
    ASSERT_TRUE(s.viewer_id == 0 || s.viewer_id == 1);
    EXPECT_EQ(s.target, s.viewer_id == 0 ? 3 : 7);
    EXPECT_LT((s.position_m - (s.viewer_id == 0 ? b.t : a.t)).norm(), 0.01);
  }
  EXPECT_EQ(viewer_name(c, 1), "blue cap");
}

}  // namespace
}  // namespace fog::tracking
