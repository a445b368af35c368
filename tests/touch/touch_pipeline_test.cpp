// The scan -> touch pipeline on synthetic scans (no pty): background, region, clusters, tracking,
// occlusion, bodies and arms; errors are measured against the scripted positions.
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>

#include "fog/touch/pipeline.hpp"
#include "touch_synthetic.hpp"

namespace fog::touch {
namespace {

using test::Capsule;
using test::Circle;
using test::SynthWorld;

constexpr double kScanPeriodS = 1.0 / 37.5;  // 0.5 deg interlaced
constexpr double kLearnS = 2.5;              // empty room before the scripted part starts
constexpr double kFingerRadiusM = 0.009;

struct ScriptRun {
  std::vector<TouchEvent> events;
  // Per scan after learning: scripted positions (S) and the live touches.
  struct Sample {
    double t;
    std::vector<Vec2> truth;
    std::vector<TouchPoint> live;
  };
  std::vector<Sample> samples;
  int max_live = 0;
  size_t count(TouchEventType type) const {
    size_t n = 0;
    for (const auto& e : events) n += e.type == type;
    return n;
  }
};

// Runs `script` (time since the end of learning -> fingers' S positions, empty = absent) for
// `duration_s`, after learning the empty `room`.
ScriptRun run_script(const std::function<SynthWorld(double)>& world_at, double duration_s, PipelineOptions options = {},
                     double noise_m = 0.005) {
  test::SynthScanner scanner(test::test_placement(), 361, noise_m);
  TouchPipeline pipeline(options, scanner.map());
  ScriptRun run;
  for (double t = 0; t < kLearnS + duration_s; t += kScanPeriodS) {
    double ts = t - kLearnS;
    SynthWorld w = ts < 0 ? test::test_room() : world_at(ts);
    Scan scan = scanner.scan(w, t);
    const TouchFrame& f = pipeline.process(scan);
    run.events.insert(run.events.end(), f.events.begin(), f.events.end());
    if (ts >= 0) {
      ScriptRun::Sample s{ts, {}, f.touches};
      for (const auto& c : w.circles) {
        if (c.radius_m < 0.05) s.truth.push_back(c.centre_m);
      }
      run.samples.push_back(s);
      run.max_live = std::max(run.max_live, static_cast<int>(f.touches.size()));
    }
  }
  return run;
}

SynthWorld room_with(std::vector<Circle> circles) {
  SynthWorld w = test::test_room();
  w.circles = std::move(circles);
  return w;
}

// Nearest live touch error per scripted finger; ids seen per finger.
struct Accuracy {
  double mean_m = 0, max_m = 0;
  size_t matched = 0, missing = 0;
  std::map<size_t, std::set<uint32_t>> ids;  // finger index -> ids it was matched to
};
Accuracy accuracy(const ScriptRun& run, double settle_s = 0.15, double max_match_m = 0.08) {
  Accuracy a;
  double sum = 0;
  for (const auto& s : run.samples) {
    for (size_t f = 0; f < s.truth.size(); ++f) {
      double best = 1e9;
      uint32_t id = 0;
      for (const auto& t : s.live) {
        double d = (t.position_m - s.truth[f]).norm();
        if (d < best) {
          best = d;
          id = t.id;
        }
      }
      if (best > max_match_m) {
        if (s.t > settle_s) ++a.missing;
        continue;
      }
      a.ids[f].insert(id);
      ++a.matched;
      sum += best;
      a.max_m = std::max(a.max_m, best);
    }
  }
  a.mean_m = a.matched ? sum / static_cast<double>(a.matched) : 0;
  return a;
}

TEST(Background, LearnsThenStaysQuietOnNoisyClutter) {
  ScriptRun run = run_script([](double) { return test::test_room(); }, 20.0);
  EXPECT_TRUE(run.events.empty()) << run.events.size() << " events on an empty room";
}

TEST(Background, LearningEndsWithinLearnTime) {
  test::SynthScanner scanner(test::test_placement());
  PipelineOptions o;
  o.background.learn_time_s = 1.0;
  TouchPipeline pipeline(o, scanner.map());
  int learning_scans = 0;
  for (int i = 0; i < 100; ++i) {
    if (pipeline.process(scanner.scan(test::test_room(), i * kScanPeriodS)).learning) ++learning_scans;
  }
  EXPECT_LE(learning_scans, static_cast<int>(1.0 / kScanPeriodS) + 2);
  EXPECT_GE(learning_scans, static_cast<int>(1.0 / kScanPeriodS));
}

TEST(Background, ClutterThatLeavesIsForgotten) {
  // A person stood beside the film (outside the region) while the background was learned.
  SynthWorld with_person = test::test_room();
  with_person.circles.push_back({{0.4, -0.5}, 0.2});
  test::SynthScanner scanner(test::test_placement());
  TouchPipeline pipeline({}, scanner.map());
  double t = 0;
  for (; t < 2.5; t += kScanPeriodS) pipeline.process(scanner.scan(with_person, t));
  // They leave: their beams now see farther (never foreground) and adapt back within seconds.
  for (; t < 12.0; t += kScanPeriodS) pipeline.process(scanner.scan(test::test_room(), t));
  // A finger where they stood is now found.
  int downs = 0;
  for (double end = t + 1.0; t < end; t += kScanPeriodS) {
    auto& f = pipeline.process(scanner.scan(room_with({{{0.4, -0.5}, kFingerRadiusM}}), t));
    for (auto& e : f.events) downs += e.type == TouchEventType::kDown;
  }
  EXPECT_EQ(downs, 1);
}

TEST(Pipeline, TapGivesOneDownAndOneUpWithOneId) {
  ScriptRun run = run_script(
      [](double t) {
        if (t > 0.5 && t < 1.0) return room_with({{{0.3, -0.2}, kFingerRadiusM}});
        return test::test_room();
      },
      2.0);
  ASSERT_EQ(run.count(TouchEventType::kDown), 1u);
  ASSERT_EQ(run.count(TouchEventType::kUp), 1u);
  std::set<uint32_t> ids;
  for (const auto& e : run.events) ids.insert(e.id);
  EXPECT_EQ(ids.size(), 1u);
  Accuracy a = accuracy(run);
  EXPECT_LT(a.mean_m, 0.01) << "mean position error";
  EXPECT_LT(a.max_m, 0.02);
  const TouchEvent& down = run.events.front();
  EXPECT_NEAR(down.position_norm.x(), 0.3 / 2.0 + 0.5, 0.01);
  EXPECT_NEAR(down.position_norm.y(), 0.5 + 0.2 / 1.5, 0.01);  // origin top-left
  EXPECT_EQ(down.event_stamp, down.scan_stamp);                // deterministic default clock
}

TEST(Pipeline, DragKeepsItsIdAndFollowsWithoutLag) {
  // 1 m/s from left to right across the film, 0.4 m below the centre.
  ScriptRun run = run_script(
      [](double t) {
        if (t < 0.2 || t > 1.8) return test::test_room();
        return room_with({{{-0.8 + (t - 0.2) * 1.0, -0.4}, kFingerRadiusM}});
      },
      2.2);
  EXPECT_EQ(run.count(TouchEventType::kDown), 1u);
  EXPECT_EQ(run.count(TouchEventType::kUp), 1u);
  Accuracy a = accuracy(run, 0.3);
  ASSERT_EQ(a.ids.size(), 1u);
  EXPECT_EQ(a.ids[0].size(), 1u) << "id changed during the drag";
  // The 1-euro filter's lag at 1 m/s stays under a finger width.
  EXPECT_LT(a.mean_m, 0.015) << "mean error during a 1 m/s drag";
  EXPECT_EQ(a.missing, 0u);
  std::printf("drag 1 m/s: mean error %.4f m, max %.4f m over %zu samples\n", a.mean_m, a.max_m, a.matched);
  // Velocity is reported (m/s in S).
  bool saw_velocity = false;
  for (const auto& e : run.events) saw_velocity |= e.type == TouchEventType::kMove && e.velocity_mps.x() > 0.8;
  EXPECT_TRUE(saw_velocity);
}

TEST(Pipeline, TwoHandsGetTwoStableIds) {
  ScriptRun run = run_script(
      [](double t) {
        double dx = 0.2 * std::sin(t * 2.0);
        return room_with({{{-0.5 + dx, -0.3}, 0.03}, {{0.5 - dx, 0.1}, kFingerRadiusM}});
      },
      3.0);
  EXPECT_EQ(run.count(TouchEventType::kDown), 2u);
  EXPECT_EQ(run.count(TouchEventType::kUp), 0u);
  EXPECT_EQ(run.max_live, 2);
  Accuracy a = accuracy(run);
  EXPECT_EQ(a.ids[0].size(), 1u);
  EXPECT_EQ(a.ids[1].size(), 1u);
  EXPECT_NE(*a.ids[0].begin(), *a.ids[1].begin());
  EXPECT_LT(a.mean_m, 0.015);
}

TEST(Pipeline, HandShadowedByAnotherKeepsItsId) {
  // Finger B stays at (0.3, -0.6); finger A passes between B and the scanner (at (0, 0.8)),
  // hiding B for ~0.15 s.
  ScriptRun run = run_script(
      [](double t) {
        Vec2 b(0.3, -0.6);
        Vec2 a(-0.3 + 0.4 * t, -0.1);  // crosses the line of sight near t = 1.1
        return room_with({{b, 0.012}, {a, 0.03}});
      },
      2.0);
  EXPECT_EQ(run.count(TouchEventType::kDown), 2u);
  EXPECT_EQ(run.count(TouchEventType::kUp), 0u) << "the hidden finger lifted";
  Accuracy a = accuracy(run, 0.15, 0.1);
  EXPECT_EQ(a.ids[0].size(), 1u);
  bool held = false;
  for (const auto& s : run.samples) {
    for (const auto& t : s.live) held |= t.occluded;
  }
  EXPECT_TRUE(held) << "the scenario should hide finger B at least once";
}

TEST(Pipeline, ArmFromTheSideTouchesWithItsTip) {
  // An arm lying in the scan plane reaches in over the left edge: the touch is at its tip.
  ScriptRun run = run_script(
      [](double t) {
        SynthWorld w = test::test_room();
        double tip = std::min(-0.6, -1.6 + t * 1.0);
        if (t > 0.3) w.capsules.push_back({{tip - 0.6, -0.2}, {tip, -0.2}, 0.04});
        return w;
      },
      2.5);
  EXPECT_EQ(run.count(TouchEventType::kDown), 1u);
  EXPECT_EQ(run.count(TouchEventType::kBody), 0u);
  ASSERT_FALSE(run.samples.back().live.empty());
  Vec2 p = run.samples.back().live.front().position_m;
  EXPECT_NEAR(p.x(), -0.6, 0.05) << "touch should sit at the arm's tip";
  EXPECT_NEAR(p.y(), -0.2, 0.05);
}

TEST(Pipeline, BodyWalkingThroughIsNotATouch) {
  // A torso (0.4 m wide) crosses the scan plane: it appears at once and leaves.
  ScriptRun run = run_script(
      [](double t) {
        SynthWorld w = test::test_room();
        if (t > 0.3 && t < 1.5) w.circles.push_back({{0.1, -0.3}, 0.2});
        return w;
      },
      2.0);
  EXPECT_EQ(run.count(TouchEventType::kDown), 0u);
  EXPECT_GT(run.count(TouchEventType::kBody), 10u);
  for (const auto& e : run.events) {
    if (e.type == TouchEventType::kBody) {
      EXPECT_NEAR(e.position_m.x(), 0.1, 0.1);
    }
  }
}

TEST(Pipeline, OutsideTheFilmIsIgnored) {
  ScriptRun run = run_script([](double) { return room_with({{{1.08, -0.3}, kFingerRadiusM}}); }, 1.5);
  EXPECT_EQ(run.count(TouchEventType::kDown), 0u);
}

TEST(Pipeline, DebounceRejectsSingleScanFlicker) {
  int scan = 0;
  ScriptRun run = run_script(
      [&](double) {
        ++scan;
        if (scan % 5 == 0) return room_with({{{0.0, -0.3}, kFingerRadiusM}});
        return test::test_room();
      },
      2.0);
  EXPECT_EQ(run.count(TouchEventType::kDown), 0u);
}

TEST(Pipeline, ClockComesFromTheRuntime) {
  PipelineOptions o;
  Time fixed = Time(from_seconds(42.0));
  o.clock = [fixed] { return fixed; };
  ScriptRun run = run_script([](double) { return room_with({{{0.0, -0.3}, kFingerRadiusM}}); }, 0.5, o);
  ASSERT_FALSE(run.events.empty());
  EXPECT_EQ(run.events.front().event_stamp, fixed);
}

TEST(Pipeline, RelearnLiftsTouchesAndLearnsAgain) {
  test::SynthScanner scanner(test::test_placement());
  TouchPipeline pipeline({}, scanner.map());
  double t = 0;
  for (; t < 2.5; t += kScanPeriodS) pipeline.process(scanner.scan(test::test_room(), t));
  auto with_finger = room_with({{{0.0, -0.3}, kFingerRadiusM}});
  for (int i = 0; i < 5; ++i, t += kScanPeriodS) pipeline.process(scanner.scan(with_finger, t));
  pipeline.relearn();
  const TouchFrame& f = pipeline.process(scanner.scan(with_finger, t));
  ASSERT_EQ(f.events.size(), 1u);
  EXPECT_EQ(f.events[0].type, TouchEventType::kUp);
  EXPECT_TRUE(f.learning);
}

TEST(Pipeline, ChangedScanGeometryRestartsLearning) {
  test::SynthScanner scanner(test::test_placement());
  test::SynthScanner coarse(test::test_placement(), 181);
  TouchPipeline pipeline({}, scanner.map());
  double t = 0;
  for (; t < 2.5; t += kScanPeriodS) pipeline.process(scanner.scan(test::test_room(), t));
  EXPECT_FALSE(pipeline.process(scanner.scan(test::test_room(), t)).learning);
  EXPECT_TRUE(pipeline.process(coarse.scan(test::test_room(), t + kScanPeriodS)).learning);
}

TEST(Events, QueueDropsOldestWhenFull) {
  TouchEventQueue q(3);
  std::vector<TouchEvent> ev(5);
  for (uint32_t i = 0; i < 5; ++i) ev[i].id = i;
  q.push(ev);
  auto out = q.drain();
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out.front().id, 2u);
  EXPECT_EQ(q.dropped(), 2u);
  EXPECT_TRUE(q.drain().empty());
}

TEST(Events, SerializationCoversEveryField) {
  TouchEvent a;
  a.id = 3;
  a.position_m = {0.1, 0.2};
  TouchEvent b = a;
  EXPECT_EQ(serialize_events({a}), serialize_events({b}));
  b.event_stamp = Time(from_seconds(1.0));
  EXPECT_NE(serialize_events({a}), serialize_events({b}));
  b = a;
  b.scan_sequence = 9;
  EXPECT_NE(serialize_events({a}), serialize_events({b}));
}

}  // namespace
}  // namespace fog::touch
