// The frame-deadline point budget against a simulated machine (frame time = fixed part + a cost
// per point + noise; simulated milliseconds, no clock): it holds the target within 15 % while the
// model grows from 1 M to 20 M points, settles without pumping, and leaves small scenes alone.
#include <gtest/gtest.h>

#include <random>

#include "fog/viewer/frame_budget.hpp"

namespace fog::viewer {
namespace {

struct Machine {
  double fixed_ms = 12;      // compose, HUD, readback
  double ns_per_point = 60;  // llvmpipe-like
  double noise = 0.05;       // +-5 % per frame
  std::mt19937 rng{7};
  double frame_ms(size_t points) {
    std::uniform_real_distribution<double> u(1 - noise, 1 + noise);
    return (fixed_ms + double(points) * ns_per_point * 1e-6) * u(rng);
  }
};

TEST(FrameBudget, HoldsTheTargetWhileTheModelGrows) {
  FrameBudgetOptions o;
  o.target_frame_ms = 100;
  FrameBudget budget(o);
  Machine m;
  for (size_t model : {1'000'000u, 2'000'000u, 5'000'000u, 10'000'000u, 20'000'000u}) {
    std::vector<double> tail;
    for (int f = 0; f < 120; ++f) {
      const size_t drawn = std::min(model, budget.budget());
      const double ms = m.frame_ms(drawn);
      if (f >= 60) tail.push_back(ms);
      budget.update(ms, drawn);
    }
    std::sort(tail.begin(), tail.end());
    const double median = tail[tail.size() / 2];
    // 1 M points take 72 ms here, under the target: drawn in full. Bigger ones are cut to it.
    if (model == 1'000'000u) {
      EXPECT_LT(median, o.target_frame_ms) << model;
      EXPECT_GE(budget.budget(), model) << "a model that fits is drawn in full";
    } else {
      EXPECT_NEAR(median, o.target_frame_ms, 0.15 * o.target_frame_ms) << model << " points";
    }
  }
}

TEST(FrameBudget, SettlesWithoutPumping) {
  FrameBudgetOptions o;
  o.target_frame_ms = 50;
  FrameBudget budget(o);
  Machine m;
  for (int f = 0; f < 100; ++f) budget.update(m.frame_ms(budget.budget()), budget.budget());
  int changes = 0;
  size_t last = budget.budget(), lo = last, hi = last;
  for (int f = 0; f < 300; ++f) {
    budget.update(m.frame_ms(budget.budget()), budget.budget());
    if (budget.budget() != last) ++changes;
    last = budget.budget();
    lo = std::min(lo, last);
    hi = std::max(hi, last);
  }
  EXPECT_LE(changes, 6) << "+-5 % noise inside the dead band moves nothing";
  EXPECT_LT(double(hi - lo), 0.2 * double(lo)) << "the budget stays within 20 % once settled";
}

TEST(FrameBudget, ASlowFrameCutsHardAndRecoversSlowly) {
  FrameBudgetOptions o;
  o.target_frame_ms = 40;
  o.initial_points = 2'000'000;
  FrameBudget budget(o);
  for (int f = 0; f < 4; ++f) budget.update(400, 2'000'000);
  EXPECT_LE(budget.budget(), 1'000'000u) << "cut by at most half per change, but cut";
  EXPECT_GE(budget.budget(), o.min_points);
  const size_t cut = budget.budget();
  for (int f = 0; f < 3; ++f) budget.update(5, cut);
  EXPECT_LE(double(budget.budget()), 1.15 * double(cut) + 1);
  budget.update(std::nan(""), cut);
  budget.update(-1, cut);
  EXPECT_GE(budget.budget(), o.min_points) << "nonsense times are ignored";
}

}  // namespace
}  // namespace fog::viewer
