#include "fog/calibration/tracker_procedure.hpp"

#include <random>

#include <gtest/gtest.h>

#include "fog/core/units.hpp"

namespace fog::calibration {
namespace {

constexpr double kSampleS = 1.0 / 30.0;

TEST(TrackerProcedure, HoldsAtFilmPointsGiveTheTransform) {
  const Isometry3 truth = make_transform(Vec3(0.05, 1.2, 0.3), Vec3(-15, 180, 2));  // tracker -> S
  const auto points = film_points(2.0, 1.5, 1.0);
  ASSERT_EQ(points.size(), 5u);
  EXPECT_EQ(points[0], Vec3(-1.0, 0.75, 1.0));
  TrackerProcedure p(points);
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 0.004);
  Time t = Time() + std::chrono::seconds(5);
  auto sample = [&](const Vec3& s) {
    p.update(t, Vec3(truth.inverse() * s + Vec3(n(rng), n(rng), n(rng))));
    t += from_seconds(kSampleS);
  };
  for (size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(p.current(), i);
    for (double s = 0; s < 1.4; s += kSampleS) sample(points[i]);
    ASSERT_EQ(p.current(), i + 1);
    // Still there: not taken twice; lost tracking while walking over.
    for (double s = 0; s < 1.4; s += kSampleS) sample(points[i]);
    EXPECT_EQ(p.current(), i + 1);
    p.update(t, std::nullopt);
    if (i + 1 < points.size()) {
      for (double s = 0; s < 1.0; s += kSampleS) sample(points[i] + (points[i + 1] - points[i]) * s);
    }
  }
  ASSERT_EQ(p.step(), TrackerStep::kDone);
  auto fit = p.fit();
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_LT(fit->rms_m, 0.005);
  EXPECT_LT((fit->transform.translation() - truth.translation()).norm(), 0.01);
  auto cal = make_tracker_calibration(*fit, 200, "site.json", "opentrack", "udp:4242");
  EXPECT_TRUE(tracking::validate_tracker_calibration(cal).ok());
  EXPECT_LT((cal.apply(truth.inverse() * Vec3(0.3, 0.2, 1.5)) - Vec3(0.3, 0.2, 1.5)).norm(), 0.01);
  const auto report = format_tracker_report(p.taken(), *fit);
  EXPECT_NE(report.find("rms_mm"), std::string::npos);
}

TEST(TrackerProcedure, UndoWaitsForAMoveAndRefitNeedsThreePoints) {
  TrackerProcedure p(film_points(2.0, 1.5, 1.0));
  Time t{};
  auto hold = [&](const Vec3& s, double secs) {
    for (double x = 0; x < secs; x += kSampleS) {
      p.update(t, s);
      t += from_seconds(kSampleS);
    }
  };
  hold(Vec3(0, 0, 1), 1.2);
  ASSERT_EQ(p.current(), 1u);
  EXPECT_FALSE(p.fit().ok());
  p.undo();
  EXPECT_EQ(p.current(), 0u);
  EXPECT_EQ(p.step(), TrackerStep::kAwaitMove);
  hold(Vec3(0, 0, 1), 1.2);
  EXPECT_EQ(p.current(), 0u);
  hold(Vec3(0.5, 0, 1), 1.2);
  EXPECT_EQ(p.current(), 1u);
  p.abort();
  hold(Vec3(0, 0.5, 1), 1.2);
  EXPECT_EQ(p.current(), 1u);
  p.restart();
  EXPECT_EQ(p.current(), 0u);
  EXPECT_EQ(p.step(), TrackerStep::kAwaitHold);
}

}  // namespace
}  // namespace fog::calibration
