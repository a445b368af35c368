// Filter behaviour on a synthetic noisy 60 Hz trajectory: jitter reduction at rest, lag in motion
// and how prediction removes it, outlier rejection, jump confirmation, loss detection.
#include "fog/tracking/head_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace fog::tracking {
namespace {

constexpr double kRateHz = 60;
constexpr double kNoiseM = 0.002;  // camera-tracker-like jitter, 2 mm per axis

HeadSample at(double t, Vec3 p) {
  HeadSample s;
  s.stamp = Time(from_seconds(1000 + t));
  s.position_m = p;
  return s;
}

struct Run {
  double rms_raw = 0, rms_filtered = 0, mean_error_along = 0;
};

// Feeds truth(t) + noise for `seconds`; measures error statistics after a 1 s settling time.
template <class Truth>
Run run(HeadFilter& f, Truth truth, double seconds, unsigned seed, bool use_prediction = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, kNoiseM);
  Run r;
  int n = 0;
  for (int i = 0; i < int(seconds * kRateHz); ++i) {
    double t = i / kRateHz;
    Vec3 p = truth(t);
    Vec3 raw = p + Vec3(noise(rng), noise(rng), noise(rng));
    auto out = f.update(at(t, raw));
    if (!out || t < 1.0) continue;
    Vec3 estimate = out->position_m;
    Vec3 target = p;
    if (use_prediction) {
      // What the renderer sees: the prediction for the moment the frame is displayed.
      double latency = f.options().prediction_s;
      estimate = f.predict(out->stamp)->position_m;
      target = truth(t + latency);
    }
    r.rms_raw += (raw - p).squaredNorm();
    r.rms_filtered += (estimate - target).squaredNorm();
    r.mean_error_along += (estimate - target).x();
    ++n;
  }
  r.rms_raw = std::sqrt(r.rms_raw / n);
  r.rms_filtered = std::sqrt(r.rms_filtered / n);
  r.mean_error_along /= n;
  std::printf("  rms raw %.2f mm, filtered %.2f mm, mean error along x %.2f mm\n", r.rms_raw * 1e3,
              r.rms_filtered * 1e3, r.mean_error_along * 1e3);
  return r;
}

TEST(HeadFilter, ReducesJitterAtRestAtLeastFourfold) {
  HeadFilter f;
  auto r = run(
      f, [](double) { return Vec3(0.1, 0.0, 1.5); }, 6, 1);
  EXPECT_LT(r.rms_filtered, r.rms_raw / 4) << "raw " << r.rms_raw << " filtered " << r.rms_filtered;
}

TEST(HeadFilter, LagInMotionIsSmallAndPredictionRemovesMostOfIt) {
  // Walking sideways at 1 m/s, the case where a plain low-pass filter lags visibly.
  auto walk = [](double t) { return Vec3(-2 + 1.0 * t, 0, 1.5); };
  HeadFilter plain;
  auto r0 = run(plain, walk, 4, 2);
  // Lag as distance behind the truth: below 2 cm at 1 m/s (beta adapts the cutoff to speed).
  EXPECT_LT(-r0.mean_error_along, 0.02) << "lag " << -r0.mean_error_along;
  HeadFilterOptions o;
  o.prediction_s = 0.050;  // 50 ms render + projector latency
  HeadFilter predicted(o);
  auto r1 = run(predicted, walk, 4, 2, true);
  // Without prediction, the displayed eye would be 5 cm behind; with it, far less.
  EXPECT_LT(std::fabs(r1.mean_error_along), 0.25 * (0.05 + -r0.mean_error_along))
      << "bias with prediction " << r1.mean_error_along;
}

TEST(HeadFilter, SlowSwayIsSmoothedWithoutLosingTheMotion) {
  auto sway = [](double t) { return Vec3(0.2 * std::sin(2 * kPi * 0.25 * t), 0, 1.2); };
  HeadFilter f;
  auto r = run(f, sway, 8, 3);
  // A causal filter lags a little at 0.3 m/s peak speed; the sway must survive (no flattening):
  // the error stays under a centimetre, well below the 20 cm amplitude.
  EXPECT_LT(r.rms_filtered, 0.01) << "raw " << r.rms_raw << " filtered " << r.rms_filtered;
}

TEST(HeadFilter, RejectsSingleOutliersAndAcceptsConfirmedJumps) {
  HeadFilter f;
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(f.update(at(i / kRateHz, Vec3(0, 0, 2))));
  // One wild sample (a false face detection): dropped, filter unchanged.
  EXPECT_FALSE(f.update(at(30 / kRateHz, Vec3(1.5, 0.3, 0.8))));
  EXPECT_TRUE(f.update(at(31 / kRateHz, Vec3(0, 0, 2))));
  EXPECT_EQ(f.stats().rejected_jumps, 1u);
  // A different viewer steps in: after jump_confirm_samples agreeing samples the filter re-seeds.
  std::optional<HeadSample> out;
  for (int i = 32; i < 40 && !out; ++i) out = f.update(at(i / kRateHz, Vec3(-1, 0.1, 1)));
  ASSERT_TRUE(out);
  EXPECT_NEAR((out->position_m - Vec3(-1, 0.1, 1)).norm(), 0, 1e-9);
  EXPECT_EQ(f.stats().reseeds, 1u);
}

TEST(HeadFilter, DetectsLossAfterTimeoutAndRestartsCleanly) {
  HeadFilterOptions o;
  o.timeout_s = 0.5;
  HeadFilter f(o);
  ASSERT_TRUE(f.update(at(0, Vec3(0, 0, 1))));
  ASSERT_TRUE(f.update(at(0.1, Vec3(0, 0, 1))));
  EXPECT_TRUE(f.tracking(Time(from_seconds(1000.5))));
  EXPECT_FALSE(f.tracking(Time(from_seconds(1000.7))));
  EXPECT_FALSE(f.predict(Time(from_seconds(1000.7))));
  // After the loss a far-away sample is a new start, not an outlier.
  auto out = f.update(at(3.0, Vec3(0, 0, -1.5)));
  ASSERT_TRUE(out);
  EXPECT_EQ(out->side, Side::kBack);
}

TEST(HeadFilter, AppliesTrackerToScreenTransformAndComputesSide) {
  HeadFilterOptions o;
  // Camera above the film looking at the front viewer: 180 deg about z, 1.2 m up.
  o.tracker_to_screen = make_transform(Vec3(0, 1.2, 0), Vec3(0, 0, 180)).matrix();
  HeadFilter f(o);
  HeadSample s = at(0, Vec3(0.3, 0.5, 2.0));
  s.orientation = Eigen::Quaterniond::Identity();
  auto out = f.update(s);
  ASSERT_TRUE(out);
  EXPECT_NEAR((out->position_m - Vec3(-0.3, 0.7, 2.0)).norm(), 0, 1e-12);
  EXPECT_EQ(out->side, Side::kFront);
  ASSERT_TRUE(out->orientation);
  EXPECT_NEAR(out->orientation->angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Vec3::UnitZ()))), 0, 1e-9);
  // Screen-frame samples pass untransformed.
  auto screen = f.update(at(0.02, Vec3(-0.3, 0.7, 2.0)), SampleFrame::kScreen);
  ASSERT_TRUE(screen);
}

TEST(HeadFilter, PredictionIsCappedAndIgnoresStaleStamps) {
  HeadFilterOptions o;
  o.prediction_s = 0.05;
  o.max_extrapolation_s = 0.1;
  HeadFilter f(o);
  for (int i = 0; i < 120; ++i) f.update(at(i / kRateHz, Vec3(i / kRateHz, 0, 1)));  // 1 m/s
  auto last = f.last();
  ASSERT_TRUE(last);
  auto p = f.predict(last->stamp + from_seconds(0.3));
  ASSERT_TRUE(p);
  EXPECT_LT(p->position_m.x() - last->position_m.x(), 0.1 * 1.05);
  EXPECT_FALSE(f.update(at(0.5, Vec3(0, 0, 1))));  // older than the newest: ignored
}

}  // namespace
}  // namespace fog::tracking
