// View planning: other-side policies, crossing the film, tracking loss, timeout and regain — every
// transition eased without jumps, deterministic given the time stamps.
#include "fog/viewer/view_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

namespace fog::viewer {
namespace {

constexpr double kFrameS = 1.0 / 60.0;

ViewPlannerOptions options(scenes::OtherSide other = scenes::OtherSide::kSpectator) {
  ViewPlannerOptions o;
  o.viewer.default_eye_front = Vec3(0, 0.1, 2.0);
  o.viewer.default_eye_back = Vec3(0, 0.1, -2.0);
  o.viewer.other_side = other;
  o.viewer.crossing_zone_m = 0.15;
  o.viewer.ease_time_s = 0.5;
  o.viewer.tracking_timeout_s = 1.0;
  return o;
}

Time at(double s) { return time_from_seconds(100.0 + s); }

TEST(ViewPlanner, StaticPlanPolicies) {
  const Vec3 eye(0.3, 0.2, 1.2);
  auto p = ViewPlanner::plan_static(options(), eye);
  ASSERT_TRUE(p.tracked_side);
  EXPECT_EQ(*p.tracked_side, Side::kFront);
  EXPECT_EQ(p.view(Side::kFront).source, EyeSource::kTracked);
  EXPECT_TRUE(p.view(Side::kFront).eye_m.isApprox(eye));
  EXPECT_EQ(p.view(Side::kBack).source, EyeSource::kSpectator);
  EXPECT_TRUE(p.view(Side::kBack).eye_m.isApprox(Vec3(0, 0.1, -2.0)));

  p = ViewPlanner::plan_static(options(scenes::OtherSide::kMirror), eye);
  EXPECT_EQ(p.view(Side::kBack).source, EyeSource::kMirror);
  EXPECT_TRUE(p.view(Side::kBack).eye_m.isApprox(Vec3(0.3, 0.2, -1.2)));

  p = ViewPlanner::plan_static(options(scenes::OtherSide::kOff), Vec3(0.3, 0.2, -1.2));
  EXPECT_EQ(*p.tracked_side, Side::kBack);
  EXPECT_EQ(p.view(Side::kBack).source, EyeSource::kTracked);
  EXPECT_EQ(p.view(Side::kFront).source, EyeSource::kOff);
  EXPECT_EQ(p.view(Side::kFront).intensity, 0.0);

  p = ViewPlanner::plan_static(options(), std::nullopt);
  EXPECT_FALSE(p.tracked_side);
  EXPECT_EQ(p.view(Side::kFront).source, EyeSource::kSpectator);
  EXPECT_EQ(p.view(Side::kBack).source, EyeSource::kSpectator);
}

TEST(ViewPlanner, FirstUpdateFollowsTheEyeAtOnce) {
  ViewPlanner planner(options());
  const Vec3 eye(0.5, 0.0, 1.5);
  const auto p = planner.update(at(0), HeadSample{at(0), eye});
  EXPECT_TRUE(p.view(Side::kFront).eye_m.isApprox(eye));
  EXPECT_FALSE(p.view(Side::kFront).easing);
}

struct Track {
  std::vector<ViewPlan> plans;
  double max_step(Side side) const {
    double m = 0;
    for (size_t i = 1; i < plans.size(); ++i) {
      m = std::max(m, (plans[i].view(side).eye_m - plans[i - 1].view(side).eye_m).norm());
    }
    return m;
  }
};

// Walks the viewer from z = +1.5 through the film to z = -1.5 at 1 m/s.
Track walk_through(ViewPlanner& planner) {
  Track t;
  for (int i = 0; i <= 3.0 / kFrameS + 60; ++i) {
    const double s = i * kFrameS;
    const double z = std::max(-1.5, 1.5 - s);
    t.plans.push_back(planner.update(at(s), HeadSample{at(s), Vec3(0.2, 0.0, z)}));
  }
  return t;
}

TEST(ViewPlanner, CrossingTheFilmSwitchesSidesWithoutJumps) {
  for (auto policy : {scenes::OtherSide::kSpectator, scenes::OtherSide::kMirror, scenes::OtherSide::kOff}) {
    ViewPlanner planner(options(policy));
    const Track t = walk_through(planner);
    const ViewPlan& last = t.plans.back();
    ASSERT_TRUE(last.tracked_side);
    EXPECT_EQ(*last.tracked_side, Side::kBack) << to_string(policy);
    EXPECT_EQ(last.view(Side::kBack).source, EyeSource::kTracked);
    EXPECT_TRUE(last.view(Side::kBack).eye_m.isApprox(Vec3(0.2, 0.0, -1.5)));
    // Walking speed is 1/60 m per frame; easing over 0.5 s between eyes ~2 m apart moves at most
    // ~0.1 m per frame. A hard switch would be a jump of 2 m.
    EXPECT_LT(t.max_step(Side::kFront), 0.12) << to_string(policy);
    EXPECT_LT(t.max_step(Side::kBack), 0.12) << to_string(policy);
    for (const auto& p : t.plans) {
      EXPECT_GE(p.view(Side::kFront).eye_m.z(), 0.15 - 1e-9);  // never inside the crossing zone
      EXPECT_LE(p.view(Side::kBack).eye_m.z(), -0.15 + 1e-9);
    }
    if (policy == scenes::OtherSide::kOff) {
      EXPECT_EQ(last.view(Side::kFront).intensity, 0.0);
      EXPECT_EQ(t.plans.front().view(Side::kBack).intensity, 0.0);
    } else if (policy == scenes::OtherSide::kSpectator) {
      EXPECT_TRUE(last.view(Side::kFront).eye_m.isApprox(Vec3(0, 0.1, 2.0)));
    } else {
      EXPECT_TRUE(last.view(Side::kFront).eye_m.isApprox(Vec3(0.2, 0.0, 1.5)));
    }
  }
}

TEST(ViewPlanner, IntensityFadesSmoothlyWithOffPolicy) {
  ViewPlanner planner(options(scenes::OtherSide::kOff));
  const Track t = walk_through(planner);
  double max_change = 0;
  for (size_t i = 1; i < t.plans.size(); ++i) {
    for (Side s : {Side::kFront, Side::kBack}) {
      max_change = std::max(max_change, std::abs(t.plans[i].view(s).intensity - t.plans[i - 1].view(s).intensity));
    }
  }
  EXPECT_LT(max_change, 0.06);  // 1.5 / (0.5 s * 60 fps) at the steepest
  EXPECT_GT(max_change, 0.0);
}

TEST(ViewPlanner, JitterAtTheFilmDoesNotFlipSides) {
  ViewPlanner planner(options());
  planner.update(at(0), HeadSample{at(0), Vec3(0, 0, 0.5)});
  ViewPlan p;
  for (int i = 1; i < 100; ++i) {
    const double z = (i % 2 ? 0.01 : -0.01);  // within the hysteresis
    p = planner.update(at(i * kFrameS), HeadSample{at(i * kFrameS), Vec3(0, 0, z)});
    ASSERT_EQ(*p.tracked_side, Side::kFront);
  }
  EXPECT_NEAR(p.view(Side::kFront).eye_m.z(), 0.15, 1e-9);  // held at the crossing zone
}

TEST(ViewPlanner, LossHoldsThenFallsBackThenRegainEases) {
  ViewPlanner planner(options());
  const Vec3 eye(0.8, 0.3, 1.0);
  const HeadSample last{at(0), eye};
  planner.update(at(0), last);
  // Lost (no newer sample) but within the timeout: the last eye is held.
  auto p = planner.update(at(0.5), last);
  EXPECT_EQ(p.view(Side::kFront).source, EyeSource::kHeld);
  EXPECT_TRUE(p.view(Side::kFront).eye_m.isApprox(eye));
  // After the timeout both sides ease to the default eyes.
  std::vector<ViewPlan> plans;
  for (double s = 0.5; s <= 2.5; s += kFrameS) plans.push_back(planner.update(at(s), last));
  p = plans.back();
  EXPECT_FALSE(p.tracked_side);
  EXPECT_EQ(p.view(Side::kFront).source, EyeSource::kSpectator);
  EXPECT_TRUE(p.view(Side::kFront).eye_m.isApprox(Vec3(0, 0.1, 2.0)));
  for (size_t i = 1; i < plans.size(); ++i) {
    // ~1.3 m eased over 0.5 s: at most 1.3 * 1.5 / 30 = 0.065 m per frame.
    EXPECT_LT((plans[i].view(Side::kFront).eye_m - plans[i - 1].view(Side::kFront).eye_m).norm(), 0.08);
  }
  // Regained far from the default eye: eased there, not jumped.
  const Vec3 regained(-0.9, -0.2, 0.8);
  p = planner.update(at(2.6), HeadSample{at(2.6), regained});
  EXPECT_EQ(p.view(Side::kFront).source, EyeSource::kTracked);
  EXPECT_TRUE(p.view(Side::kFront).easing);
  EXPECT_LT((p.view(Side::kFront).eye_m - Vec3(0, 0.1, 2.0)).norm(), 0.06);
  for (double s = 2.6; s <= 3.4; s += kFrameS) p = planner.update(at(s), HeadSample{at(s), regained});
  EXPECT_FALSE(p.view(Side::kFront).easing);
  EXPECT_TRUE(p.view(Side::kFront).eye_m.isApprox(regained));
}

TEST(ViewPlanner, DeterministicAndZeroEaseIsImmediate) {
  ViewPlanner a(options(scenes::OtherSide::kMirror)), b(options(scenes::OtherSide::kMirror));
  const Track ta = walk_through(a), tb = walk_through(b);
  ASSERT_EQ(ta.plans.size(), tb.plans.size());
  for (size_t i = 0; i < ta.plans.size(); ++i) {
    for (Side s : {Side::kFront, Side::kBack}) {
      ASSERT_EQ(ta.plans[i].view(s).eye_m, tb.plans[i].view(s).eye_m);
      ASSERT_EQ(ta.plans[i].view(s).intensity, tb.plans[i].view(s).intensity);
    }
  }
  auto o = options();
  o.viewer.ease_time_s = 0;
  ViewPlanner c(o);
  c.update(at(0), HeadSample{at(0), Vec3(0, 0, 1)});
  auto p = c.update(at(kFrameS), HeadSample{at(kFrameS), Vec3(0, 0, -1)});
  p = c.update(at(2 * kFrameS), HeadSample{at(2 * kFrameS), Vec3(0, 0, -1)});
  EXPECT_TRUE(p.view(Side::kBack).eye_m.isApprox(Vec3(0, 0, -1)));
}

TEST(ViewPlanner, TimeGoingBackwardsIsNoTimePassing) {
  ViewPlanner planner(options());
  planner.update(at(1), HeadSample{at(1), Vec3(0, 0, 1)});
  const auto p = planner.update(at(0.5), HeadSample{at(1), Vec3(0, 0, 1.2)});
  EXPECT_TRUE(p.view(Side::kFront).eye_m.isApprox(Vec3(0, 0, 1.2)));
}

// ---- several viewers ------------------------------------------------------------------------

// A frame's samples: every viewer seen at `t` (stamp = t), positions as given.
std::vector<ViewerSample> seen(double t, std::initializer_list<std::pair<int, Vec3>> eyes) {
  std::vector<ViewerSample> out;
  for (const auto& [id, eye] : eyes) out.push_back({id, at(t), eye, 0.0});
  return out;
}

TEST(ViewPlannerViewers, NearestOwnerKeepsTheSideWithinTheHysteresis) {
  auto o = options();
  o.owner_policy = OwnerPolicy::kNearest;
  o.owner_hysteresis_m = 0.25;
  o.owner_dwell_s = 1.0;
  ViewPlanner planner(o);
  const Vec3 a(0.4, 0, 1.2);
  auto p = planner.update(at(0), seen(0, {{7, a}}));
  EXPECT_EQ(p.view(Side::kFront).owner, 7);
  // B arrives a little nearer and sways: the view stays with A for good.
  double s = 0;
  for (int i = 1; i <= 300; ++i) {
    s = i * kFrameS;
    const Vec3 b(-0.4, 0, 1.05 + 0.1 * std::sin(i * 0.3));
    p = planner.update(at(s), seen(s, {{7, a}, {9, b}}));
    ASSERT_EQ(p.view(Side::kFront).owner, 7) << "frame " << i;
    ASSERT_FALSE(p.view(Side::kFront).easing);
  }
  // B steps much nearer, but only for half the dwell time: still A.
  const double t0 = s;
  for (; s < t0 + 0.5; s += kFrameS) {
    p = planner.update(at(s), seen(s, {{7, a}, {9, Vec3(-0.4, 0, 0.6)}}));
    ASSERT_EQ(p.view(Side::kFront).owner, 7);
  }
  for (double e = s + 0.5; s < e; s += kFrameS) p = planner.update(at(s), seen(s, {{7, a}, {9, Vec3(-0.4, 0, 1.0)}}));
  EXPECT_EQ(p.view(Side::kFront).owner, 7);
  // Now for longer than the dwell time: B takes the front, and the view eases over.
  std::vector<ViewPlan> plans;
  const double t1 = s;
  for (; s < t1 + 2.5; s += kFrameS) plans.push_back(planner.update(at(s), seen(s, {{7, a}, {9, Vec3(-0.4, 0, 0.6)}})));
  size_t switched = 0;
  while (switched < plans.size() && plans[switched].view(Side::kFront).owner != 9) ++switched;
  ASSERT_LT(switched, plans.size());
  EXPECT_NEAR(to_seconds(plans[switched].time - at(t1)), 1.0, 2 * kFrameS);
  EXPECT_TRUE(plans[switched].view(Side::kFront).easing);
  for (size_t i = 1; i < plans.size(); ++i) {
    // 1 m between the eyes eased over 0.5 s: at most 1 * 1.5 / 30 = 0.05 m per frame.
    EXPECT_LT((plans[i].view(Side::kFront).eye_m - plans[i - 1].view(Side::kFront).eye_m).norm(), 0.06);
  }
  EXPECT_TRUE(plans.back().view(Side::kFront).eye_m.isApprox(Vec3(-0.4, 0, 0.6)));
  EXPECT_EQ(plans.back().view(Side::kBack).source, EyeSource::kSpectator);  // nobody behind
}

TEST(ViewPlannerViewers, FirstAndCentrePolicies) {
  const Vec3 a(0.8, 0, 1.0), b(0.05, 0, 0.5);  // A came first, off-centre; B nearer and central
  auto owner_after = [&](OwnerPolicy policy) {
    auto o = options();
    o.owner_policy = policy;
    ViewPlanner planner(o);
    planner.update(at(0), seen(0, {{1, a}}));
    ViewPlan p;
    for (double s = kFrameS; s < 3; s += kFrameS) p = planner.update(at(s), seen(s, {{1, a}, {2, b}}));
    return p.view(Side::kFront).owner;
  };
  EXPECT_EQ(owner_after(OwnerPolicy::kFirst), 1);
  EXPECT_EQ(owner_after(OwnerPolicy::kNearest), 2);
  EXPECT_EQ(owner_after(OwnerPolicy::kCentre), 2);
  // Two at once on a free side: the policy picks at once, no dwell.
  auto o = options();
  o.owner_policy = OwnerPolicy::kCentre;
  ViewPlanner planner(o);
  EXPECT_EQ(planner.update(at(0), seen(0, {{1, a}, {2, b}})).view(Side::kFront).owner, 2);
  EXPECT_EQ(owner_policy_from_string("centre"), OwnerPolicy::kCentre);
  EXPECT_FALSE(owner_policy_from_string("middle"));
}

TEST(ViewPlannerViewers, OneOnEachSideAndPerViewerIpd) {
  ViewPlanner planner(options(scenes::OtherSide::kMirror));
  std::vector<ViewerSample> v = {{3, at(0), Vec3(0.2, 0, 1.0), 0.058}, {4, at(0), Vec3(-0.3, 0.1, -1.4), 0.070}};
  const auto p = planner.update(at(0), v);
  EXPECT_EQ(p.view(Side::kFront).owner, 3);
  EXPECT_EQ(p.view(Side::kBack).owner, 4);
  EXPECT_EQ(p.view(Side::kFront).source, EyeSource::kTracked);
  EXPECT_EQ(p.view(Side::kBack).source, EyeSource::kTracked);  // no mirror: both sides are owned
  EXPECT_TRUE(p.view(Side::kBack).eye_m.isApprox(Vec3(-0.3, 0.1, -1.4)));
  EXPECT_EQ(p.view(Side::kFront).ipd_m, 0.058);
  EXPECT_EQ(p.view(Side::kBack).ipd_m, 0.070);
  ASSERT_TRUE(p.tracked_side);
  EXPECT_EQ(*p.tracked_side, Side::kFront);  // both first seen together: the front's (lower id)

  const std::vector<Vec3> eyes = {Vec3(0.2, 0, 1.0), Vec3(-0.3, 0.1, -1.4)};
  const auto st = ViewPlanner::plan_static(options(), eyes);
  EXPECT_EQ(st.view(Side::kFront).owner, 0);
  EXPECT_EQ(st.view(Side::kBack).owner, 1);
  EXPECT_TRUE(st.view(Side::kBack).eye_m.isApprox(eyes[1]));
}

// A walks from the front through the film to z = -1.5 at 1 m/s while B stands at `b` (or nobody
// when b is absent) and C, when given, stands in front.
std::vector<ViewPlan> walk_past(ViewPlanner& planner, std::optional<Vec3> b, std::optional<Vec3> c) {
  std::vector<ViewPlan> plans;
  for (int i = 0; i <= 3.0 / kFrameS + 90; ++i) {
    const double s = i * kFrameS;
    std::vector<ViewerSample> v = {{0, at(s), Vec3(0.2, 0, std::max(-1.5, 1.5 - s)), 0.0}};
    if (b) v.push_back({1, at(s), *b, 0.0});
    if (c) v.push_back({2, at(s), *c, 0.0});
    plans.push_back(planner.update(at(s), v));
  }
  return plans;
}

TEST(ViewPlannerViewers, WalkThroughKeepsTheOtherSidesOwner) {
  ViewPlanner planner(options(scenes::OtherSide::kMirror));
  const Vec3 b(-0.2, 0, -2.0);  // B behind, further from the film than A will stand
  const auto plans = walk_past(planner, b, std::nullopt);
  EXPECT_EQ(plans.front().view(Side::kFront).owner, 0);
  for (const auto& p : plans) {
    ASSERT_EQ(p.view(Side::kBack).owner, 1);  // B keeps the back all along, though A is nearer
    ASSERT_FALSE(p.view(Side::kBack).easing);
  }
  // The front, left empty, mirrors the back's owner.
  EXPECT_EQ(plans.back().view(Side::kFront).owner, -1);
  EXPECT_EQ(plans.back().view(Side::kFront).source, EyeSource::kMirror);
  EXPECT_TRUE(plans.back().view(Side::kFront).eye_m.isApprox(Vec3(-0.2, 0, 2.0)));
  // Once B leaves, A (still behind) gets the back.
  const double s = 3.0 + 91 * kFrameS;
  const auto p = planner.update(at(s), seen(s, {{0, Vec3(0.2, 0, -1.5)}}));
  EXPECT_EQ(p.view(Side::kBack).owner, 0);
  EXPECT_TRUE(p.view(Side::kBack).easing);
}

TEST(ViewPlannerViewers, WalkThroughTakesAFreeSideAndTheNextViewerTheFront) {
  ViewPlanner planner(options());
  const Vec3 c(-0.5, 0, 1.8);  // C waits in front, behind A
  const auto plans = walk_past(planner, std::nullopt, c);
  EXPECT_EQ(plans.front().view(Side::kFront).owner, 0);
  EXPECT_EQ(plans.front().view(Side::kBack).owner, -1);
  EXPECT_EQ(plans.back().view(Side::kBack).owner, 0);
  EXPECT_EQ(plans.back().view(Side::kFront).owner, 2);
  EXPECT_TRUE(plans.back().view(Side::kFront).eye_m.isApprox(c));
  for (size_t i = 1; i < plans.size(); ++i) {
    for (Side side : {Side::kFront, Side::kBack}) {
      EXPECT_LT((plans[i].view(side).eye_m - plans[i - 1].view(side).eye_m).norm(), 0.12);
    }
  }
}

TEST(ViewPlannerViewers, LossAndRegainOfOneLeavesTheOtherAlone) {
  ViewPlanner planner(options(scenes::OtherSide::kMirror));
  const Vec3 a(0.3, 0, 1.1), b(-0.1, 0.05, -1.3);
  planner.update(at(0), seen(0, {{0, a}, {1, b}}));
  std::vector<ViewPlan> plans;
  // A's tracker stops at t = 0 (its sample ages); B keeps being seen.
  for (double s = kFrameS; s < 2.5; s += kFrameS) {
    const std::vector<ViewerSample> v = {{0, at(0), a, 0.0}, {1, at(s), b, 0.0}};
    plans.push_back(planner.update(at(s), v));
  }
  bool held = false;
  for (const auto& p : plans) {
    held = held || p.view(Side::kFront).source == EyeSource::kHeld;
    ASSERT_EQ(p.view(Side::kBack).owner, 1);
    ASSERT_EQ(p.view(Side::kBack).source, EyeSource::kTracked);
    ASSERT_FALSE(p.view(Side::kBack).easing);
    ASSERT_TRUE(p.view(Side::kBack).eye_m.isApprox(b));
  }
  EXPECT_TRUE(held);
  EXPECT_EQ(plans.back().view(Side::kFront).owner, -1);
  EXPECT_EQ(plans.back().view(Side::kFront).source, EyeSource::kMirror);  // timed out: mirrors B
  EXPECT_TRUE(plans.back().view(Side::kFront).eye_m.isApprox(Vec3(-0.1, 0.05, 1.3)));
  // A is back (same id): the front is A's again, eased from the mirror eye.
  double s = 2.5;
  auto p = planner.update(at(s), seen(s, {{0, a}, {1, b}}));
  EXPECT_EQ(p.view(Side::kFront).owner, 0);
  EXPECT_TRUE(p.view(Side::kFront).easing);
  EXPECT_FALSE(p.view(Side::kBack).easing);
  for (; s < 3.2; s += kFrameS) p = planner.update(at(s), seen(s, {{0, a}, {1, b}}));
  EXPECT_TRUE(p.view(Side::kFront).eye_m.isApprox(a));
  EXPECT_EQ(p.view(Side::kBack).owner, 1);
}

}  // namespace
}  // namespace fog::viewer
