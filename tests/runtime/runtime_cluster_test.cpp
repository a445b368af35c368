// The runtime in a cluster job, in one process: a device rank and a follower, each a Runtime on
// its own thread, joined by an in-process FrameSync (the collective calls meet like MPI's). The
// follower reads no device: its plans, touches (with the device rank's attribution and pick),
// model poses and scene switches all come from the frame state, and it switches scenes on the
// same frame as the device rank although it loads slower. MPI jobs of the app: tests/cluster.
#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "runtime_harness.hpp"

namespace fog::runtime::test {
namespace {

// Two ranks meeting in memory: every call returns once both have made it.
struct Meeting {
  std::mutex m;
  std::condition_variable cv;
  int arrived = 0;
  uint64_t phase = 0;
  cluster::FrameState state;
  std::array<uint32_t, 2> loaded{0, 0};
  void meet() {
    std::unique_lock lock(m);
    const uint64_t mine = phase;
    if (++arrived == 2) {
      arrived = 0;
      ++phase;
      cv.notify_all();
    } else {
      cv.wait(lock, [&] { return phase != mine; });
    }
  }
};

class InProcessSync final : public cluster::FrameSync {
 public:
  InProcessSync(Meeting& meeting, int rank) : meeting_(meeting), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return 2; }
  Status broadcast(cluster::FrameState& state, std::optional<double>) override {
    if (rank_ == 0) {
      std::lock_guard lock(meeting_.m);
      meeting_.state = state;
    }
    meeting_.meet();
    if (rank_ != 0) {
      std::lock_guard lock(meeting_.m);
      state = meeting_.state;
    }
    meeting_.meet();  // rank 0 does not write the next state before this one is read
    ++broadcasts;
    return {};
  }
  Status barrier_before_swap(std::optional<double>) override {
    meeting_.meet();
    ++barriers;
    return {};
  }
  Result<uint32_t> all_loaded(uint32_t generation) override {
    {
      std::lock_guard lock(meeting_.m);
      meeting_.loaded[size_t(rank_)] = generation;
    }
    meeting_.meet();
    uint32_t least = 0;
    {
      std::lock_guard lock(meeting_.m);
      least = std::min(meeting_.loaded[0], meeting_.loaded[1]);
    }
    meeting_.meet();
    return least;
  }
  int broadcasts = 0, barriers = 0;

 private:
  Meeting& meeting_;
  int rank_;
};

struct FrameRecord {
  uint64_t frame = 0;
  size_t scene = 0;
  Vec3 front_eye = Vec3::Zero(), back_eye = Vec3::Zero();
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  std::vector<std::string> hud;
};

std::vector<FrameRecord> run_frames(Harness& h, double to_s) {
  std::vector<FrameRecord> out;
  for (double t = 0; t <= to_s + 1e-9; t += 0.04) {
    auto r = h.runtime->frame(at(t));
    EXPECT_TRUE(r.ok()) << r.error().message;
    if (!r.ok() || !*r) break;
    FrameRecord rec;
    rec.frame = h.runtime->stats().frames;
    rec.scene = h.runtime->scene_index();
    rec.front_eye = h.runtime->plan().view(Side::kFront).eye_m;
    rec.back_eye = h.runtime->plan().view(Side::kBack).eye_m;
    rec.pose = h.recorder->pose.matrix();
    rec.hud = h.runtime->hud_lines();
    out.push_back(rec);
    // Real time passes too: the scene loads run on their own threads.
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return out;
}

TEST(RuntimeCluster, AFollowerShowsTheDeviceRanksFramesAndSwitchesScenesWithIt) {
  Meeting meeting;
  InProcessSync leader_sync(meeting, 0), follower_sync(meeting, 1);
  RuntimeOptions lo;
  lo.sync = &leader_sync;
  // The device rank: a visitor walking in front, a tap on empty fog (the next scene), then a drag
  // on the cube.
  Harness leader({{0.0, 12.0, {0.1, 0.0, 1.5}, {0.05, 0.0, 0.0}}},
                 {{3.0, 3.15, {0.8, 0.6}, {0.8, 0.6}}, {5.0, 6.0, {0.0, 0.0}, {0.25, 0.0}}}, lo);
  RuntimeOptions fo;
  fo.sync = &follower_sync;
  // The follower loads every scene 0.3 s slower: the switch waits for it.
  fo.load_model = [](const scenes::ModelEntry& entry) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return load_model_entry(entry);
  };
  Harness follower({}, {}, fo);

  std::vector<FrameRecord> a, b;
  std::thread ta([&] { a = run_frames(leader, 8.0); });
  std::thread tb([&] { b = run_frames(follower, 8.0); });
  ta.join();
  tb.join();

  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 100u);
  ASSERT_FALSE(leader.recorder->touches.empty()) << "no touch reached the device rank's exhibits";
  size_t switch_frame = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].frame, b[k].frame) << k;
    EXPECT_EQ(a[k].scene, b[k].scene) << "frame " << k;
    EXPECT_EQ(a[k].front_eye, b[k].front_eye) << "frame " << k;
    EXPECT_EQ(a[k].back_eye, b[k].back_eye) << "frame " << k;
    EXPECT_EQ(a[k].pose, b[k].pose) << "frame " << k;
    EXPECT_EQ(a[k].hud, b[k].hud) << "frame " << k;
    if (!switch_frame && a[k].scene == 1) switch_frame = k;
  }
  EXPECT_GT(switch_frame, 0u) << "the tap switched the scene";
  // The drag turned the cube on both ranks, the same way.
  EXPECT_FALSE(a.back().pose.isApprox(Eigen::Matrix4d::Identity())) << "the cube was not turned";
  // The follower's exhibits saw the device rank's touches, attributed and picked there.
  ASSERT_EQ(leader.recorder->touches.size(), follower.recorder->touches.size());
  for (size_t i = 0; i < leader.recorder->touches.size(); ++i) {
    const auto& x = leader.recorder->touches[i];
    const auto& y = follower.recorder->touches[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.phase, y.phase);
    EXPECT_EQ(x.side, y.side);
    EXPECT_EQ(x.model, y.model);
    EXPECT_EQ(x.position_m, y.position_m);
    EXPECT_EQ(x.hit_m, y.hit_m);
  }
  EXPECT_EQ(follower.runtime->stats().touches, leader.runtime->stats().touches);
  EXPECT_EQ(leader.recorder->scenes, 2);
  EXPECT_EQ(follower.recorder->scenes, 2);
  EXPECT_EQ(leader_sync.barriers, int(a.size()));
  EXPECT_EQ(follower_sync.broadcasts, int(a.size()));
}

TEST(RuntimeCluster, TheDeviceRanksQuitEndsEveryRank) {
  Meeting meeting;
  InProcessSync leader_sync(meeting, 0), follower_sync(meeting, 1);
  RuntimeOptions lo, fo;
  lo.sync = &leader_sync;
  fo.sync = &follower_sync;
  Harness leader({}, {}, lo);
  Harness follower({}, {}, fo);
  leader.recorder->script = [](ExhibitContext& c, const ExhibitFrame& f) {
    if (f.index == 20) c.request_quit();
  };
  std::vector<FrameRecord> a, b;
  std::thread ta([&] { a = run_frames(leader, 10.0); });
  std::thread tb([&] { b = run_frames(follower, 10.0); });
  ta.join();
  tb.join();
  EXPECT_EQ(a.size(), 20u);
  EXPECT_EQ(b.size(), 20u);
}

}  // namespace
}  // namespace fog::runtime::test
