// Several viewers from one source: ids by target, by replayed id and by position continuity
// (two heads crossing the camera's view side by side, dropouts), fixed targets, confirmation of
// new heads, and that one viewer is exactly the single-viewer HeadFilter.
#include "fog/tracking/multi_head_filter.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>

namespace fog::tracking {
namespace {

constexpr double kRateHz = 60;

HeadSample raw(double t, Vec3 p, int target = -1) {
  HeadSample s;
  s.stamp = Time(from_seconds(1000 + t));
  s.position_m = p;
  s.target = target;
  return s;
}

Time at(double t) { return Time(from_seconds(1000 + t)); }

MultiHeadOptions options(int max_viewers) {
  MultiHeadOptions o;
  o.max_viewers = max_viewers;
  return o;
}

TEST(MultiHeadFilter, OneViewerIsTheSingleViewerFilter) {
  // A noisy walk with an outlier, a confirmed jump (another person) and a timeout: every output
  // equals HeadFilter's.
  MultiHeadFilter multi(options(1));
  HeadFilter single;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.003);
  int compared = 0;
  for (int i = 0; i < 600; ++i) {
    double t = i / kRateHz;
    if (i >= 400) t += 1.0;  // a second of silence: the single filter re-seeds
    Vec3 p(0.3 * std::sin(t), 0.1, 1.2 + (i >= 250 ? 0.8 : 0.0));
    if (i == 100) p.x() += 1.0;  // a lone outlier
    const auto s = raw(t, p + Vec3(noise(rng), noise(rng), noise(rng)));
    const auto a = multi.update(s);
    const auto b = single.update(s);
    ASSERT_EQ(a.has_value(), b.has_value()) << "sample " << i;
    if (!a) continue;
    ASSERT_EQ(a->position_m, b->position_m) << "sample " << i;
    ASSERT_EQ(multi.predict_primary(at(t + 0.01))->position_m, single.predict(at(t + 0.01))->position_m);
    ++compared;
  }
  EXPECT_GT(compared, 590);
  EXPECT_EQ(multi.filter_stats().reseeds, single.stats().reseeds);
  EXPECT_EQ(multi.filter_stats().rejected_jumps, single.stats().rejected_jumps);
}

TEST(MultiHeadFilter, TwoUnlabelledHeadsKeepTheirIdsByPosition) {
  // Two visitors 0.5 m apart walk side by side; each camera frame reports them in either order.
  MultiHeadFilter f(options(2));
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.005);
  std::map<int, double> id_of_x;  // id -> the x its head started at
  for (int i = 0; i < 300; ++i) {
    const double t = i / kRateHz;
    std::vector<Vec3> heads = {Vec3(-0.25 + 0.4 * t / 5, 0, 1.5 - 0.1 * t), Vec3(0.25 + 0.4 * t / 5, 0.05, 1.6)};
    if (i % 3 == 0) std::swap(heads[0], heads[1]);
    for (const auto& h : heads) {
      const auto out = f.update(raw(t, h + Vec3(noise(rng), noise(rng), noise(rng))));
      ASSERT_TRUE(out);
      const double x0 = h.y() > 0.01 ? 0.25 : -0.25;
      auto [it, fresh] = id_of_x.try_emplace(out->viewer_id, x0);
      ASSERT_EQ(it->second, x0) << "viewer " << out->viewer_id << " swapped heads at sample " << i;
    }
  }
  EXPECT_EQ(id_of_x.size(), 2u);
  const auto v = f.predict(at(300 / kRateHz));
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].id, 0);
  EXPECT_EQ(v[1].id, 1);
  EXPECT_EQ(f.primary(at(300 / kRateHz)), 0);
}

TEST(MultiHeadFilter, IdsSurviveAShortDropoutAndAThirdHeadIsNotAViewer) {
  MultiHeadFilter f(options(2));
  const Vec3 a(-0.4, 0, 1.2), b(0.4, 0, 1.4);
  for (int i = 0; i < 60; ++i) {
    f.update(raw(i / kRateHz, a));
    f.update(raw(i / kRateHz, b));
  }
  // B is not seen for 1 s (longer than the filter timeout, shorter than forget_after_s).
  for (int i = 60; i < 120; ++i) f.update(raw(i / kRateHz, a));
  EXPECT_EQ(f.predict(at(120 / kRateHz)).size(), 1u);
  const auto back = f.update(raw(120 / kRateHz, b + Vec3(0.1, 0, 0)));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->viewer_id, 1);
  EXPECT_EQ(f.stats().regained, 1u);
  // A third head while both are tracked: it is neither a new viewer nor either of them.
  const auto third = f.update(raw(121 / kRateHz, Vec3(0, 0, 2.5)));
  EXPECT_FALSE(third);
  EXPECT_EQ(f.stats().new_viewers, 2u);
  // Forgotten after forget_after_s: B's id is not handed back to a head far away much later.
  for (int i = 122; i < 400; ++i) f.update(raw(i / kRateHz, a));
  const auto late = f.update(raw(400 / kRateHz, Vec3(1.5, 0, 2.0)));
  ASSERT_TRUE(late);
  EXPECT_EQ(late->viewer_id, 2);
}

TEST(MultiHeadFilter, TargetsFixedTargetsAndReplayedIds) {
  MultiHeadOptions o = options(2);
  o.fixed_targets = {7, 3};  // viewer 0 wears marker 7, viewer 1 marker 3
  MultiHeadFilter f(o);
  auto s = f.update(raw(0, Vec3(0, 0, 1), 3));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->viewer_id, 1);
  EXPECT_EQ(s->target, 3);
  s = f.update(raw(0, Vec3(0.5, 0, 1), 7));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->viewer_id, 0);
  EXPECT_FALSE(f.update(raw(0.01, Vec3(0, 0, 2), 5)));  // a stranger's marker
  EXPECT_EQ(f.stats().refused_target, 1u);
  // Targets are the identity: the same target right next to the other viewer stays itself.
  s = f.update(raw(0.02, Vec3(0.3, 0, 1), 3));  // 0.2 m from viewer 0, 0.3 m from its own last
  ASSERT_TRUE(s);
  EXPECT_EQ(s->viewer_id, 1);

  // Anonymous targets: ids in order of appearance, at most max_viewers.
  MultiHeadFilter g(options(2));
  EXPECT_EQ(g.update(raw(0, Vec3(0, 0, 1), 12))->viewer_id, 0);
  EXPECT_EQ(g.update(raw(0, Vec3(1, 0, 1), 4))->viewer_id, 1);
  EXPECT_FALSE(g.update(raw(0, Vec3(2, 0, 1), 9)));

  // A replay of filtered samples keeps the recorded ids.
  MultiHeadFilter r(options(2));
  HeadSample replayed = raw(0, Vec3(0, 0, 1));
  replayed.viewer_id = 5;
  EXPECT_EQ(r.update(replayed, SampleFrame::kScreen)->viewer_id, 5);
  EXPECT_EQ(r.update(raw(0, Vec3(1, 0, 1)), SampleFrame::kScreen)->viewer_id, 6);
}

TEST(MultiHeadFilter, ConfirmSamplesDropsFalseDetections) {
  MultiHeadOptions o = options(2);
  o.confirm_samples = 5;
  MultiHeadFilter f(o);
  // A real face every frame, a false detection in two frames.
  int first_output = -1;
  for (int i = 0; i < 30; ++i) {
    if (f.update(raw(i / kRateHz, Vec3(0, 0, 1))) && first_output < 0) first_output = i;
    if (i == 3 || i == 4) {
      EXPECT_FALSE(f.update(raw(i / kRateHz, Vec3(0.8, 0.3, 2.0))));
    }
  }
  EXPECT_EQ(first_output, 4);  // the 5th sample in a row
  EXPECT_EQ(f.stats().new_viewers, 1u);
  const auto v = f.predict(at(30 / kRateHz));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].id, 0);
}

}  // namespace
}  // namespace fog::tracking
