// Recordings: bit-identical replay, and every malformed line rejected with file:line.
#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>

#include "fog/test/support.hpp"
#include "sample_collector.hpp"
#include "fog/tracking/head_filter.hpp"
#include "fog/tracking/multi_head_filter.hpp"
#include "fog/tracking/simulated.hpp"

namespace fog::tracking {
namespace {

using test::Collector;

HeadRecording odd_recording() {
  HeadRecording rec;
  rec.frame = SampleFrame::kTracker;
  rec.source = "test";
  for (int i = 0; i < 50; ++i) {
    HeadSample s;
    s.stamp = Time(std::chrono::nanoseconds(123456789012LL + i * 16666667LL + (i % 3)));
    s.position_m = Vec3(0.1 * i / 3.0, std::sqrt(2.0) * 1e-3 * i, 1.0 / (i + 1));  // non-round doubles
    if (i % 2) s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * i, Vec3(1, 2, 3).normalized()));
    s.confidence = i % 5 ? 1.0 : 0.8;
    rec.samples.push_back(s);
  }
  return rec;
}

TEST(HeadRecording, WriteLoadIsBitExact) {
  test::TempDir dir;
  auto rec = odd_recording();
  {
    auto w = HeadRecorder::open(dir / "r.jsonl", rec.frame, rec.source);
    ASSERT_TRUE(w) << w.error().message;
    for (auto& s : rec.samples) ASSERT_TRUE((*w)->write(s));
    ASSERT_TRUE((*w)->close());
  }
  auto back = load_head_recording(dir / "r.jsonl");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->samples.size(), rec.samples.size());
  EXPECT_EQ(back->frame, SampleFrame::kTracker);
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const auto &a = rec.samples[i], &b = back->samples[i];
    EXPECT_EQ(a.stamp, b.stamp);
    EXPECT_EQ(a.position_m, b.position_m);  // exact equality: bit-identical doubles
    ASSERT_EQ(a.orientation.has_value(), b.orientation.has_value());
    if (a.orientation) {
      EXPECT_EQ(a.orientation->coeffs(), b.orientation->coeffs());
    }
    EXPECT_EQ(a.confidence, b.confidence);
  }
}

TEST(HeadRecording, ReplayReproducesSamplesAndFilterOutputExactly) {
  auto rec = odd_recording();
  auto source = make_replay_source(rec, {.realtime = false});
  Collector c;
  ASSERT_TRUE(source->start(c.callback()));
  auto got = c.wait_for(rec.samples.size());
  source->stop();
  ASSERT_EQ(got.size(), rec.samples.size());
  auto offset = got[0].stamp - rec.samples[0].stamp;
  HeadFilter live, replayed;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].stamp - rec.samples[i].stamp, offset);  // one integer shift for all
    EXPECT_EQ(got[i].position_m, rec.samples[i].position_m);
  }
  // The filter only sees stamp differences... but those of doubles of seconds: compare filtering
  // the recording itself against its replay with the same shift applied.
  for (size_t i = 0; i < got.size(); ++i) {
    HeadSample shifted = rec.samples[i];
    shifted.stamp += offset;
    auto a = live.update(shifted);
    auto b = replayed.update(got[i]);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (a) {
      EXPECT_EQ(a->position_m, b->position_m);
    }
  }
}

TEST(HeadRecording, MalformedFilesNameFileAndLine) {
  const std::string header =
      R"({"format": "fogscreen-head-recording", "version": 1, "frame": "screen", "source": "x"})";
  struct Case {
    std::string text, needle;
  } cases[] = {
      {"", "empty file"},
      {R"({"format": "fogscreen-head-recording", "version": 2, "frame": "screen"})", "r.jsonl:1: version"},
      {R"({"format": "other", "version": 1, "frame": "screen"})", "r.jsonl:1: format"},
      {header + "\n{\"t_ns\": 5, \"p\": [0, 0]}", "r.jsonl:2: p"},
      {header + "\n{\"t_ns\": 5.5, \"p\": [0, 0, 1]}", "r.jsonl:2: t_ns"},
      {header + "\n{\"t_ns\": 5, \"p\": [0, 0, 1]}\n{\"t_ns\": 4, \"p\": [0, 0, 1]}", "r.jsonl:3: t_ns goes backwards"},
      {header + "\n{\"t_ns\": 5, \"p\": [0, 0, 1]", "r.jsonl:2: invalid JSON"},
      {header + "\n{\"t_ns\": 5, \"p\": [0, 0, 1], \"c\": 7}", "r.jsonl:2: c"},
      {header + "\n{\"t_ns\": 5, \"p\": [0, 0, 1], \"extra\": 1}", "extra"},
  };
  for (auto& c : cases) {
    auto r = parse_head_recording(c.text, "r.jsonl");
    ASSERT_FALSE(r) << c.text;
    EXPECT_NE(r.error().message.find(c.needle), std::string::npos) << r.error().message;
  }
  auto ok = parse_head_recording(header + "\n{\"t_ns\": 5, \"p\": [0, 0, -1]}\n", "r.jsonl");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->samples[0].side, Side::kBack);
}

TEST(PathSource, WalksThePathInTheScreenFrame) {
  EyePath path({{0, Vec3(0, 0, 2)}, {1, Vec3(0, 0, -2)}}, EyePath::Interpolation::kLinear, false);
  auto source = make_path_source(path, {.rate_hz = 200, .loop = false});
  EXPECT_EQ(source->frame(), SampleFrame::kScreen);
  Collector c;
  ASSERT_TRUE(source->start(c.callback()));
  auto got = c.wait_for(150);
  source->stop();
  ASSERT_GE(got.size(), 150u);
  EXPECT_NEAR(got[0].position_m.z(), 2, 1e-12);
  EXPECT_EQ(got[0].side, Side::kFront);
  EXPECT_EQ(got[149].side, Side::kBack);  // walked through the film
  for (size_t i = 1; i < got.size(); ++i) EXPECT_NEAR(to_seconds(got[i].stamp - got[i - 1].stamp), 0.005, 1e-6);
  EXPECT_FALSE(make_path_source(EyePath{})->start({}));
}

TEST(HeadRecording, ViewerIdsAndTargetsRoundTrip) {
  test::TempDir dir;
  HeadRecording rec;
  rec.frame = SampleFrame::kScreen;
  rec.source = "two visitors";
  for (int i = 0; i < 6; ++i) {
    HeadSample s;
    s.stamp = Time(std::chrono::milliseconds(1000 + 16 * (i / 2)));  // two viewers per stamp
    s.position_m = Vec3(i % 2 ? 0.4 : -0.4, 0, i % 2 ? -1.2 : 1.5);
    s.viewer_id = i % 2;
    s.target = i % 2 ? 7 : -1;
    rec.samples.push_back(s);
  }
  {
    auto w = HeadRecorder::open(dir / "two.jsonl", rec.frame, rec.source);
    ASSERT_TRUE(w);
    for (auto& s : rec.samples) ASSERT_TRUE((*w)->write(s));
  }
  auto back = load_head_recording(dir / "two.jsonl");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->samples.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(back->samples[i].viewer_id, rec.samples[i].viewer_id);
    EXPECT_EQ(back->samples[i].target, rec.samples[i].target);
  }
  // A replay through the multi-viewer filter keeps the recorded ids.
  MultiHeadFilter f(MultiHeadOptions{.max_viewers = 2});
  for (const auto& s : back->samples) {
    auto out = f.update(s, SampleFrame::kScreen);
    ASSERT_TRUE(out);
    EXPECT_EQ(out->viewer_id, s.viewer_id);
  }
  // Old single-viewer lines (no id, no k) still load.
  auto old = parse_head_recording(
      "{\"format\": \"fogscreen-head-recording\", \"version\": 1, \"frame\": \"screen\"}\n"
      "{\"t_ns\": 5, \"p\": [0, 0, 1], \"c\": 1}\n",
      "old.jsonl");
  ASSERT_TRUE(old) << old.error().message;
  EXPECT_EQ(old->samples[0].viewer_id, -1);
}

}  // namespace
}  // namespace fog::tracking
