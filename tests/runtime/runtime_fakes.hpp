// Test doubles for the runtime: a head source and a scan source whose samples carry simulated
// stamps, a frame sink that keeps the images, and a small site written into a temp folder.
#pragma once

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/time.hpp"
#include "fog/touch/scan.hpp"
#include "fog/tracking/head_source.hpp"
#include "fog/viewer/presenter.hpp"

namespace fog::runtime::test {

// Simulated time 0 of a test (far from the real clock, so nothing real mixes in).
inline Time t0() { return Time(from_seconds(1000.0)); }
inline Time at(double s) { return t0() + from_seconds(s); }

// Delivers eye samples at 60 Hz of simulated time from `from_s` to `to_s` at `eye_m` (S) as soon
// as it starts, every span's in time order (spans that overlap are several heads at once, told
// apart by `target`); connected() can be switched to show a device going down and back.
class FakeHeadSource final : public tracking::HeadSource {
 public:
  struct Span {
    double from_s, to_s;
    Vec3 eye_m;                        // at from_s
    Vec3 velocity_mps = Vec3::Zero();  // the eye moves linearly from there
    int target = -1;                   // the source's name for this head (a marker id, a sensor)
  };
  explicit FakeHeadSource(std::vector<Span> spans, std::shared_ptr<std::atomic<bool>> connected = nullptr);
  ~FakeHeadSource() override;
  Status start(tracking::SampleCallback on_sample) override;
  void stop() override;
  tracking::SourceStats stats() const override;
  std::string describe() const override { return "fake head"; }
  tracking::SampleFrame frame() const override { return tracking::SampleFrame::kScreen; }

 private:
  std::vector<Span> spans_;
  std::shared_ptr<std::atomic<bool>> connected_;
  std::thread thread_;
  std::atomic<uint64_t> delivered_{0};
};

// A finger on the film (S) from t_from to t_to, moving linearly from `from` to `to`.
struct FingerStroke {
  double t_from, t_to;
  Vec2 from, to;
};
// Scans of the synthetic test room (tests/touch/touch_synthetic.hpp) at 37.5 Hz of simulated time
// from 0 to `duration_s`, all delivered at start (use TouchRuntimeOptions::lossless).
class ScriptedScanSource final : public touch::ScanSource {
 public:
  ScriptedScanSource(std::vector<FingerStroke> strokes, double duration_s);
  ~ScriptedScanSource() override;
  Status start(Callback on_scan) override;
  void stop() override;
  touch::ScanStats stats() const override;
  std::string describe() const override { return "scripted scans"; }
  uint64_t total() const { return total_; }

 private:
  std::vector<FingerStroke> strokes_;
  double duration_s_;
  uint64_t total_ = 0;
  std::thread thread_;
  std::atomic<uint64_t> delivered_{0};
};

// Keeps every frame's output images.
class KeepFrames final : public viewer::FrameSink {
 public:
  bool wants_outputs(const viewer::PresentFrame&) const override { return keep; }
  bool wants_preview(const viewer::PresentFrame&) const override { return false; }
  Status consume(const viewer::FrameImages& images) override {
    if (images.outputs) last = *images.outputs;
    ++frames;
    if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));  // a slow writer
    return {};
  }
  bool keep = false;
  int delay_ms = 0;
  std::vector<viewer::Image> last;
  uint64_t frames = 0;
};

// Pixels of `image` close to the runtime's caption text colour (250, 240, 200).
inline size_t caption_pixels(const viewer::Image& image) {
  size_t n = 0;
  for (size_t i = 0; i + 3 < image.rgba.size(); i += 4) {
    const auto* p = &image.rgba[i];
    n += std::abs(p[0] - 250) < 12 && std::abs(p[1] - 240) < 12 && std::abs(p[2] - 200) < 12;
  }
  return n;
}

// Writes installation.json (2.0 x 1.5 m film, one 160x120 output per side, two scenes, the
// synthetic room's scanner placement), first.json/second.json (a 0.4 m cube cloud at the film's
// centre) and cube.ply into `dir`; returns the installation's path.
std::filesystem::path write_test_site(const std::filesystem::path& dir);

}  // namespace fog::runtime::test
