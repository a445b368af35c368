// Real clutter: laser scans recorded in real buildings (the Radish CARMEN logs of ../shared/data/lms:
// walls, doors, furniture, people) as the static background of the installation. With nobody
// touching, the pipeline must report no touch at all; with a finger added in front of that
// clutter, on the film, it must find every finger where it is.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fog/core/carmen.hpp"
#include "fog/test/support.hpp"
#include "fog/touch/pipeline.hpp"
#include "touch_synthetic.hpp"

namespace fog::touch {
namespace {

constexpr double kScanPeriodS = 1.0 / 37.5;
constexpr double kLearnS = 2.5;
constexpr double kQuietS = 4.0;   // clutter only, after learning: no event allowed
constexpr double kFingerS = 1.5;  // then a finger held on the film
constexpr double kFingerRadiusM = 0.009;
constexpr double kNoiseM = 0.005;  // the LMS200's statistical noise on repeated scans
constexpr double kMaxRangeM = 8.0;
constexpr int kScansPerLog = 12;

// A recorded scan as the LMS200 would deliver it: beam 0 at the scanner's right, no-return and
// out-of-range readings flagged; `noise` draws the per-scan statistical noise.
Scan to_scan(const CarmenScan& rec, double t_s, std::mt19937& rng, const std::vector<double>* finger_m) {
  Scan s;
  s.stamp = Time(from_seconds(100.0 + t_s));
  s.start_angle_rad = 0;
  s.angle_step_rad = rec.angle_step_rad;
  std::normal_distribution<double> noise(0.0, kNoiseM);
  for (size_t i = 0; i < rec.range_m.size(); ++i) {
    double r = rec.range_m[i];
    if (finger_m && (*finger_m)[i] < r) r = (*finger_m)[i];
    if (!(r > 0.02) || r > kMaxRangeM) {
      s.range_m.push_back(static_cast<float>(kMaxRangeM + 0.19));
      s.flags.push_back(kBeamNoReturn);
    } else {
      s.range_m.push_back(static_cast<float>(r + noise(rng)));
      s.flags.push_back(kBeamOk);
    }
  }
  return s;
}

struct Finger {
  Vec2 centre_scanner_m;
  Vec2 centre_screen_m;
  std::vector<double> range_m;  // per beam: the finger's surface, +inf where the beam misses it
};

// A finger in front of the recorded clutter, on the film: along the first beam (scanning from
// the middle outwards) whose recorded range leaves room for it, at least 15 cm before the clutter
// and 10 cm inside the film's edges.
std::optional<Finger> place_finger(const CarmenScan& rec, const ScanToScreen& map, std::array<double, 2> film) {
  const size_t n = rec.range_m.size();
  for (size_t k = 0; k < n; ++k) {
    // Beams n/2, n/2 + 1, n/2 - 1, n/2 + 2, ...
    const long offset = (k % 2) ? static_cast<long>((k + 1) / 2) : -static_cast<long>(k / 2);
    const long b_signed = static_cast<long>(n / 2) + offset;
    if (b_signed < 0 || b_signed >= static_cast<long>(n)) continue;
    const size_t beam = static_cast<size_t>(b_signed);
    const double a = rec.angle_step_rad * static_cast<double>(beam);
    const Vec2 dir(std::cos(a), std::sin(a));
    const double bg = rec.range_m[beam] > 0.02 ? rec.range_m[beam] : kMaxRangeM;
    for (double r = 0.3; r < std::min(bg - 0.15, 2.5); r += 0.05) {
      const Vec2 c = dir * (r + kFingerRadiusM);
      const Vec2 s = map.to_screen(c);
      if (std::fabs(s.x()) > film[0] / 2 - 0.1 || std::fabs(s.y()) > film[1] / 2 - 0.1) continue;
      Finger f{c, s, std::vector<double>(n, std::numeric_limits<double>::infinity())};
      for (size_t b = 0; b < n; ++b) {
        const double ab = rec.angle_step_rad * static_cast<double>(b);
        f.range_m[b] = test::ray_circle({0, 0}, {std::cos(ab), std::sin(ab)}, c, kFingerRadiusM);
      }
      return f;
    }
  }
  return std::nullopt;
}

TEST(TouchRealClutter, RecordedBuildingsGiveNoTouchAndEveryFingerIsFound) {
  FOG_REQUIRE_SHARED_DATA("lms/intel-corrected.log.gz");
  const PipelineOptions options;
  const ScanToScreen map = ScanToScreen::from_placement(test::test_placement());
  std::mt19937 rng(3);
  int scenes = 0, fingers_found = 0, false_events = 0;
  double worst_error_m = 0;
  for (const char* log : {"intel-corrected.log.gz", "aces-corrected.log.gz", "csail-corrected.log.gz"}) {
    auto scans = read_carmen_log(fog::test::shared_data_dir() / "lms" / log);
    ASSERT_TRUE(scans) << scans.error().message;
    for (int k = 0; k < kScansPerLog; ++k) {
      const CarmenScan& rec = (*scans)[scans->size() * static_cast<size_t>(k) / kScansPerLog];
      const auto finger = place_finger(rec, map, options.film_size_m);
      TouchPipeline pipeline(options, map);
      int events_quiet = 0;
      bool found = false;
      double error_m = 0;
      for (double t = 0; t < kLearnS + kQuietS + kFingerS; t += kScanPeriodS) {
        const bool with_finger = finger && t >= kLearnS + kQuietS;
        const Scan scan = to_scan(rec, t, rng, with_finger ? &finger->range_m : nullptr);
        const TouchFrame& f = pipeline.process(scan);
        if (!with_finger) {
          events_quiet += static_cast<int>(f.events.size());
        } else if (!f.touches.empty()) {
          found = true;
          error_m = (f.touches.front().position_m - finger->centre_screen_m).norm();
        }
      }
      ++scenes;
      false_events += events_quiet;
      EXPECT_EQ(events_quiet, 0) << log << " scan " << k << ": events with nobody touching";
      if (finger) {
        EXPECT_TRUE(found) << log << " scan " << k << ": finger at (" << finger->centre_screen_m.x() << ", "
                           << finger->centre_screen_m.y() << ") not found";
        if (found) {
          ++fingers_found;
          worst_error_m = std::max(worst_error_m, error_m);
          EXPECT_LT(error_m, 0.02) << log << " scan " << k;
        }
      }
    }
  }
  std::printf("real clutter: %d recorded scenes, %d events without a finger, %d fingers found, worst error %.1f mm\n",
              scenes, false_events, fingers_found, worst_error_m * 1e3);
  EXPECT_GT(fingers_found, scenes / 2) << "too few scenes left room for a finger";
}

}  // namespace
}  // namespace fog::touch
