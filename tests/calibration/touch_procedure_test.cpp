#include "fog/calibration/touch_procedure.hpp"

#include <random>

#include <gtest/gtest.h>

#include "fog/core/units.hpp"

namespace fog::calibration {
namespace {

constexpr double kScanPeriodS = 1.0 / 37.5;  // LMS200 at 0.5 deg, interlaced

// Scanner at the film's top-left corner looking down-right, as an installation would mount it.
Mat3 scanner_to_film(double dx_m, double dy_m, double rot_deg) {
  const double th = deg_to_rad(-45.0 + rot_deg);
  Mat3 h;
  h << std::cos(th), -std::sin(th), -1.05 + dx_m, std::sin(th), std::cos(th), 0.80 + dy_m, 0, 0, 1;
  return h;
}

struct Sim {
  Mat3 truth = scanner_to_film(0, 0, 0);
  std::mt19937 rng{11};
  std::normal_distribution<double> noise{0.0, 0.005};
  Time t = Time() + std::chrono::seconds(100);

  Vec2 finger_at(const Vec2& film) { return apply_homography(truth.inverse(), film) + Vec2(noise(rng), noise(rng)); }
  // Holds a finger on `film` for `seconds`, optionally with a second hand elsewhere.
  void hold(TouchProcedure& p, const Vec2& film, double seconds, std::optional<Vec2> other = std::nullopt) {
    for (double s = 0; s < seconds; s += kScanPeriodS) {
      std::vector<Vec2> contacts{finger_at(film)};
      if (other) contacts.push_back(finger_at(*other));
      p.update(t, contacts);
      t += from_seconds(kScanPeriodS);
    }
  }
  void empty(TouchProcedure& p, double seconds) {
    for (double s = 0; s < seconds; s += kScanPeriodS) {
      p.update(t, {});
      t += from_seconds(kScanPeriodS);
    }
  }
};

TEST(TouchProcedure, DefaultGridIsRowByRowFromTopLeft) {
  auto targets = make_targets(TargetGrid{}, 2.0, 1.5);
  ASSERT_TRUE(targets.ok());
  ASSERT_EQ(targets->size(), 9u);
  EXPECT_NEAR((*targets)[0].x(), -0.8, 1e-12);
  EXPECT_NEAR((*targets)[0].y(), 0.6, 1e-12);
  EXPECT_NEAR((*targets)[1].x(), 0.0, 1e-12);
  EXPECT_NEAR((*targets)[3].y(), 0.0, 1e-12);
  EXPECT_NEAR((*targets)[8].x(), 0.8, 1e-12);
  EXPECT_NEAR((*targets)[8].y(), -0.6, 1e-12);
  EXPECT_FALSE(make_targets(TargetGrid{1, 4}, 2, 1.5).ok());
  auto g = parse_grid("4x3");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->columns, 4);
  EXPECT_EQ(g->rows, 3);
  EXPECT_FALSE(parse_grid("4by3").ok());
  EXPECT_FALSE(parse_grid("1x3").ok());
  EXPECT_FALSE(parse_grid("3x3x").ok());
}

TEST(TouchProcedure, TakesEveryTargetDespiteJitterSecondHandAndWrongGuess) {
  Sim sim;
  auto targets = *make_targets(TargetGrid{}, 2.0, 1.5);
  // The placement is 4 cm and 3 degrees off.
  TouchProcedure p(targets, scanner_to_film(0.04, -0.03, 3.0));
  for (size_t i = 0; i < targets.size(); ++i) {
    ASSERT_EQ(p.current(), i);
    ASSERT_EQ(p.step(), TouchStep::kAwaitTouch) << i;
    // A second hand far away (another target) during every other hold.
    std::optional<Vec2> other;
    if (i % 2 == 1) other = targets[(i + 4) % targets.size()] + Vec2(0.1, 0.05);
    sim.hold(p, targets[i], 0.5, other);
    EXPECT_EQ(p.step(), TouchStep::kHolding);
    EXPECT_EQ(p.current(), i) << "taken too early";
    sim.hold(p, targets[i], 0.8, other);
    ASSERT_EQ(p.current(), i + 1) << "not taken after 1.3 s";
    if (i + 1 < targets.size()) {
      EXPECT_EQ(p.step(), TouchStep::kAwaitLift);
      sim.hold(p, targets[i], 1.5);  // still on it: nothing else is taken
      EXPECT_EQ(p.current(), i + 1);
      sim.empty(p, 0.5);
    }
  }
  EXPECT_EQ(p.step(), TouchStep::kDone);
  auto fit = p.fit();
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_TRUE(fit->rejected.empty());
  EXPECT_LT(fit->rms_m, 0.005);  // the hold averages ~37 samples of 5 mm noise
  for (const auto& t : p.taken()) EXPECT_LT(t.spread_m, 0.012);
  const auto report = format_touch_report(p.taken(), *fit);
  EXPECT_EQ(report.substr(report.rfind("rms_mm")).back(), '\n');
  auto cal = make_touch_calibration(*fit, "/dev/ttyUSB0", 2.0, 1.5);
  EXPECT_EQ(cal.points, 9);
  EXPECT_EQ(cal.film_size_m[0], 2.0);
}

TEST(TouchProcedure, TwoFingersOnOneTargetAreNotTaken) {
  Sim sim;
  auto targets = *make_targets(TargetGrid{}, 2.0, 1.5);
  TouchProcedure p(targets, sim.truth);
  sim.hold(p, targets[0], 2.0, targets[0] + Vec2(0.06, 0.0));
  EXPECT_EQ(p.current(), 0u);
  sim.hold(p, targets[0], 1.3);
  EXPECT_EQ(p.current(), 1u);
}

TEST(TouchProcedure, MovingFingerIsNotTaken) {
  Sim sim;
  auto targets = *make_targets(TargetGrid{}, 2.0, 1.5);
  TouchProcedure p(targets, sim.truth);
  // Sliding 5 cm per second around the target: never still for a second.
  for (int k = 0; k < 100; ++k) {
    const double a = k * kScanPeriodS;
    p.update(sim.t, {sim.finger_at(targets[0] + 0.05 * Vec2(std::cos(a), std::sin(a)))});
    sim.t += from_seconds(kScanPeriodS);
  }
  EXPECT_EQ(p.current(), 0u);
}

TEST(TouchProcedure, UndoAbortRestart) {
  Sim sim;
  auto targets = *make_targets(TargetGrid{}, 2.0, 1.5);
  TouchProcedure p(targets, sim.truth);
  sim.hold(p, targets[0], 1.3);
  sim.empty(p, 0.5);
  sim.hold(p, targets[1] + Vec2(0.1, 0.0), 1.3);  // 10 cm off: a wrong touch, taken anyway
  ASSERT_EQ(p.current(), 2u);
  p.undo();
  EXPECT_EQ(p.current(), 1u);
  EXPECT_EQ(p.step(), TouchStep::kAwaitLift);
  sim.hold(p, targets[1] + Vec2(0.1, 0.0), 1.5);  // finger still there: not re-taken
  EXPECT_EQ(p.current(), 1u);
  sim.empty(p, 0.5);
  EXPECT_EQ(p.step(), TouchStep::kAwaitTouch);
  sim.hold(p, targets[1], 1.3);
  ASSERT_EQ(p.current(), 2u);
  EXPECT_LT((apply_homography(sim.truth, p.taken()[1].scan_m) - targets[1]).norm(), 0.01);
  p.restart();
  EXPECT_EQ(p.current(), 0u);
  EXPECT_EQ(p.step(), TouchStep::kAwaitTouch);
  p.abort();
  EXPECT_EQ(p.step(), TouchStep::kAborted);
  sim.hold(p, targets[0], 1.3);
  EXPECT_EQ(p.current(), 0u);
  EXPECT_FALSE(p.fit().ok());  // fewer than 4 targets
}

TEST(TouchProcedure, ShortDropoutDoesNotBreakTheHold) {
  Sim sim;
  auto targets = *make_targets(TargetGrid{}, 2.0, 1.5);
  TouchProcedure p(targets, sim.truth);
  sim.hold(p, targets[0], 0.6);
  p.update(sim.t, {});  // one scan without the finger (dazzle)
  sim.t += from_seconds(kScanPeriodS);
  sim.hold(p, targets[0], 0.5);
  EXPECT_EQ(p.current(), 1u);
}

}  // namespace
}  // namespace fog::calibration
