// Head-tracking costs (target: a camera frame well under 8 ms, so a 60 fps camera is never the
// bottleneck):
//   BM_FaceFrame/full_every_N - FaceTracker on a real 640x480 photo (Debian opencv-doc's messi5.jpg,
//                               scaled), a full-frame detection every N frames, ROI search between
//   BM_MarkerFrame            - MarkerTracker (ArUco + solvePnP) on a synthesised 640x480 frame
//   BM_FilterAndPredict       - HeadFilter::update + predict per 60 Hz sample
//   BM_FacesFrame/max_faces   - FaceTracker::process_all on Megamind.avi's frame 20 (two people),
//                               up to 1 or 2 faces (ROI search per face, full detection every 15)
//   BM_ViewersUpdate/viewers  - MultiHeadFilter::update of one frame's samples (by position) +
//                               predict of every viewer, 1 or 2 viewers
#include <benchmark/benchmark.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "fog/tracking/camera.hpp"
#include "fog/tracking/head_filter.hpp"
#include "fog/tracking/multi_head_filter.hpp"
#include "marker_scene.hpp"

namespace fog::tracking {
namespace {

GrayImage view(const cv::Mat& m) { return {m.data, m.cols, m.rows, int(m.step)}; }

// Times `tracker` on the same frame over and over; found_fraction says it kept finding its target.
template <class Tracker>
void run_frames(benchmark::State& state, Tracker& tracker, const cv::Mat& img) {
  int found = 0, frames = 0;
  for (auto _ : state) {
    found += tracker.process(view(img), now()).has_value();
    ++frames;
  }
  state.counters["found_fraction"] = frames ? double(found) / frames : 0;
}

void BM_FaceFrame(benchmark::State& state) {
  const std::filesystem::path photo = "/usr/share/doc/opencv-doc/examples/data/messi5.jpg";
  cv::Mat img = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
  if (img.empty()) return state.SkipWithError("messi5.jpg absent (install Debian's opencv-doc)");
  cv::resize(img, img, cv::Size(640, 480));
  FaceConfig face;
  face.full_detect_interval = static_cast<int>(state.range(0));
  auto tracker = FaceTracker::create(face, guess_intrinsics(640, 480, 60));
  if (!tracker) return state.SkipWithError(tracker.error().message.c_str());
  run_frames(state, **tracker, img);
}
BENCHMARK(BM_FaceFrame)->Arg(1)->Arg(15)->Unit(benchmark::kMillisecond);

void BM_MarkerFrame(benchmark::State& state) {
  test::MarkerScene scene;
  scene.t = Vec3(0.2, -0.1, 2.0);
  const cv::Mat img = test::render_marker_scene(scene);
  MarkerConfig marker;
  marker.size_m = scene.size_m;
  auto tracker = MarkerTracker::create(marker, scene.k);
  if (!tracker) return state.SkipWithError(tracker.error().message.c_str());
  run_frames(state, **tracker, img);
}
BENCHMARK(BM_MarkerFrame)->Unit(benchmark::kMillisecond);

void BM_FilterAndPredict(benchmark::State& state) {
  HeadFilterOptions o;
  o.prediction_s = 0.05;
  HeadFilter filter(o);
  double t = 1000;
  for (auto _ : state) {
    HeadSample s;
    s.stamp = Time(from_seconds(t));
    s.position_m = Vec3(0.3 * std::sin(t), 0.1, 1.5);
    benchmark::DoNotOptimize(filter.update(s));
    benchmark::DoNotOptimize(filter.predict(s.stamp));
    t += 1.0 / 60;
  }
}
BENCHMARK(BM_FilterAndPredict);

void BM_FacesFrame(benchmark::State& state) {
  cv::VideoCapture cap("/usr/share/doc/opencv-doc/examples/data/Megamind.avi");
  cv::Mat frame, img;
  for (int i = 0; i <= 20 && cap.read(frame); ++i) {
  }
  if (frame.empty()) return state.SkipWithError("Megamind.avi absent (install Debian's opencv-doc)");
  cv::cvtColor(frame, img, cv::COLOR_BGR2GRAY);
  auto tracker = FaceTracker::create(FaceConfig{}, guess_intrinsics(img.cols, img.rows, 60));
  if (!tracker) return state.SkipWithError(tracker.error().message.c_str());
  size_t found = 0, frames = 0;
  for (auto _ : state) {
    found += (*tracker)->process_all(view(img), now(), int(state.range(0))).size();
    ++frames;
  }
  state.counters["faces_per_frame"] = frames ? double(found) / double(frames) : 0;
}
BENCHMARK(BM_FacesFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_ViewersUpdate(benchmark::State& state) {
  MultiHeadOptions o;
  o.max_viewers = int(state.range(0));
  o.filter.prediction_s = 0.05;
  MultiHeadFilter filter(o);
  double t = 1000;
  for (auto _ : state) {
    for (int k = 0; k < o.max_viewers; ++k) {
      HeadSample s;
      s.stamp = Time(from_seconds(t));
      s.position_m = Vec3(0.3 * std::sin(t) + 0.8 * k, 0.1, k ? -1.5 : 1.5);
      benchmark::DoNotOptimize(filter.update(s));
    }
    benchmark::DoNotOptimize(filter.predict(Time(from_seconds(t))));
    t += 1.0 / 60;
  }
}
BENCHMARK(BM_ViewersUpdate)->Arg(1)->Arg(2);

}  // namespace
}  // namespace fog::tracking

BENCHMARK_MAIN();
