// Head-tracking costs (target: a camera frame well under 8 ms, so a 60 fps camera is never the
// bottleneck):
//   BM_FaceFrame/full_every_N - FaceTracker on a real 640x480 photo (Debian opencv-doc's messi5.jpg,
//                               scaled), a full-frame detection every N frames, ROI search between
//   BM_MarkerFrame            - MarkerTracker (ArUco + solvePnP) on a synthesised 640x480 frame
//   BM_FilterAndPredict       - HeadFilter::update + predict per 60 Hz sample
#include <benchmark/benchmark.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fog/tracking/camera.hpp"
#include "fog/tracking/head_filter.hpp"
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

}  // namespace
}  // namespace fog::tracking

BENCHMARK_MAIN();
