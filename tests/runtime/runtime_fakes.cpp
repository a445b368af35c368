#include "runtime_fakes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "fog/scenes/loaders.hpp"
#include "fog/test/support.hpp"
#include "touch_synthetic.hpp"

namespace fog::runtime::test {

FakeHeadSource::FakeHeadSource(std::vector<Span> spans, std::shared_ptr<std::atomic<bool>> connected)
    : spans_(std::move(spans)), connected_(connected ? connected : std::make_shared<std::atomic<bool>>(true)) {}

FakeHeadSource::~FakeHeadSource() { stop(); }

Status FakeHeadSource::start(tracking::SampleCallback cb) {
  std::vector<tracking::HeadSample> samples;
  for (const auto& s : spans_) {
    for (double t = s.from_s; t <= s.to_s; t += 1.0 / 60.0) {
      tracking::HeadSample h;
      h.stamp = at(t);
      h.position_m = s.eye_m + s.velocity_mps * (t - s.from_s);
      h.side = side_of_z(h.position_m.z());
      h.target = s.target;
      samples.push_back(h);
    }
  }
  std::stable_sort(samples.begin(), samples.end(), [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  thread_ = std::thread([this, cb, samples = std::move(samples)] {
    for (const auto& h : samples) {
      cb(h);
      ++delivered_;
    }
  });
  return {};
}

void FakeHeadSource::stop() {
  if (thread_.joinable()) thread_.join();
}

tracking::SourceStats FakeHeadSource::stats() const {
  tracking::SourceStats s;
  s.received = delivered_;
  s.connected = *connected_;
  s.rate_hz = 60;
  return s;
}

ScriptedScanSource::ScriptedScanSource(std::vector<FingerStroke> strokes, double duration_s)
    : strokes_(std::move(strokes)), duration_s_(duration_s) {
  total_ = static_cast<uint64_t>(std::floor(duration_s_ * 37.5)) + 1;
}

ScriptedScanSource::~ScriptedScanSource() { stop(); }

Status ScriptedScanSource::start(Callback cb) {
  thread_ = std::thread([this, cb] {
    touch::test::SynthScanner scanner(touch::test::test_placement());
    for (uint64_t i = 0; i < total_; ++i) {
      const double t = double(i) / 37.5;
      auto world = touch::test::test_room();
      for (const auto& f : strokes_) {
        if (t < f.t_from || t > f.t_to) continue;
        const double u = f.t_to > f.t_from ? (t - f.t_from) / (f.t_to - f.t_from) : 0.0;
        world.circles.push_back({f.from + (f.to - f.from) * u, 0.012});
      }
      touch::Scan scan = scanner.scan(world, t);
      scan.stamp = at(t);
      scan.sequence = i;
      cb(scan);
      ++delivered_;
    }
  });
  return {};
}

void ScriptedScanSource::stop() {
  if (thread_.joinable()) thread_.join();
}

touch::ScanStats ScriptedScanSource::stats() const {
  touch::ScanStats s;
  s.scans = s.telegrams = delivered_;
  s.connected = true;
  s.scan_rate_hz = 37.5;
  s.state = "streaming";
  return s;
}

std::filesystem::path write_test_site(const std::filesystem::path& dir) {
  scenes::Model cube;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      const float a = -0.2f + 0.02f * float(i), b = -0.2f + 0.02f * float(j);
      for (const auto& p : {std::array<float, 3>{a, b, -0.2f},
                            {a, b, 0.2f},
                            {a, -0.2f, b},
                            {a, 0.2f, b},
                            {-0.2f, a, b},
                            {0.2f, a, b}}) {
        cube.positions.insert(cube.positions.end(), p.begin(), p.end());
        cube.colors.insert(cube.colors.end(), {200, 120, 60, 255});
      }
    }
  }
  cube.recompute_bounds();
  (void)scenes::write_ply(dir / "cube.ply", cube);
  for (const char* name : {"first", "second"}) {
    fog::test::write_text(dir / (std::string(name) + ".json"),
                          std::string(R"({"version": 1, "name": ")") + name +
                              R"(", "models": [{"path": "cube.ply", "name": "cube", "point_size_px": 3}]})");
  }
  fog::test::write_text(dir / "installation.json", R"({
  "version": 1,
  "name": "runtime test",
  "screen": {"width_m": 2.0, "height_m": 1.5},
  "viewer": {"default_eye_front": [0.0, 0.0, 2.0], "default_eye_back": [0.0, 0.0, -2.0]},
  "outputs": [
    {"name": "front", "view": "front", "size_px": [160, 120], "mirror_x": true},
    {"name": "back", "view": "back", "size_px": [160, 120], "mirror_x": true}
  ],
  "scene": "first.json",
  "scenes": ["second.json"],
  "touch": {
    "scanner": {"port": "/dev/null-scanner"},
    "placement": {"position_m": [0.0, 0.80], "rotation_deg": -90}
  },
  "runtime": {"idle_reset_s": 0}
})");
  return dir / "installation.json";
}

}  // namespace fog::runtime::test
