// Recording and replay of a cluster job's frame states (cluster/recording.hpp): what rank 0
// broadcast and what every all_loaded answered come back in order; a damaged file is an error
// naming it and the byte offset, at open or at the frame, never a crash.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "fog/cluster/recording.hpp"
#include "fog/test/support.hpp"

namespace fog::cluster {
namespace {

// Rank 0 of a job of one: broadcasts keep the state, all_loaded answers what it is given.
class Alone final : public FrameSync {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  Status broadcast(FrameState&, std::optional<double>) override { return {}; }
  Status barrier_before_swap(std::optional<double>) override { return {}; }
  Result<uint32_t> all_loaded(uint32_t g) override { return g; }
};

FrameState state_of(uint64_t k) {
  FrameState s;
  s.frame = k;
  s.time_s = double(k) / 25;
  s.viewers = {{0, Vec3(0.1 * double(k), 0, 2), 0}};
  s.hud = {"frame " + std::to_string(k)};
  return s;
}

std::filesystem::path record(const std::filesystem::path& dir, int frames) {
  const auto file = dir / "states.fogr";
  Alone alone;
  auto rec = RecordingSync::open(alone, file);
  EXPECT_TRUE(rec.ok()) << rec.error().message;
  for (int k = 0; k < frames; ++k) {
    auto s = state_of(uint64_t(k));
    EXPECT_TRUE((*rec)->broadcast(s, std::nullopt).ok());
    if (k % 3 == 0) {
      EXPECT_EQ(*(*rec)->all_loaded(uint32_t(k)), uint32_t(k));
    }
  }
  return file;
}

TEST(Recording, AReplayGivesBackEveryStateAndAnswerThenQuits) {
  fog::test::TempDir dir;
  const auto file = record(dir.path(), 10);
  auto replay = ReplaySync::open(file);
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  EXPECT_FALSE((*replay)->is_device_rank());
  for (int k = 0; k < 10; ++k) {
    FrameState s;
    ASSERT_TRUE((*replay)->broadcast(s, std::nullopt).ok());
    EXPECT_EQ(s, state_of(uint64_t(k)));
    if (k % 3 == 0) {
      EXPECT_EQ(*(*replay)->all_loaded(0), uint32_t(k));
    }
  }
  FrameState end;
  ASSERT_TRUE((*replay)->broadcast(end, std::nullopt).ok());
  EXPECT_TRUE(end.quit);
  EXPECT_EQ(end.frame, 9u);
}

TEST(Recording, EveryTruncationAndCorruptionIsAnErrorOrAnEndNeverACrash) {
  fog::test::TempDir dir;
  const auto file = record(dir.path(), 4);
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cut = dir.path() / "cut.fogr";
  auto replay_all = [&](const std::vector<char>& bytes) -> std::string {
    std::ofstream(cut, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
    auto replay = ReplaySync::open(cut);
    if (!replay) return replay.error().message;
    for (int k = 0; k < 8; ++k) {
      FrameState s;
      if (Status st = (*replay)->broadcast(s, std::nullopt); !st) return st.error().message;
      if (s.quit) return {};
      if (k % 3 == 0) {
        auto a = (*replay)->all_loaded(0);
        if (!a) return a.error().message;
      }
    }
    return {};
  };
  int errors = 0;
  for (size_t n = 0; n < good.size(); ++n) {
    const std::string e = replay_all(std::vector<char>(good.begin(), good.begin() + std::ptrdiff_t(n)));
    if (e.empty()) continue;  // cut between two records: a shorter recording
    ++errors;
    EXPECT_NE(e.find(cut.string()), std::string::npos) << e;
    EXPECT_NE(e.find("offset "), std::string::npos) << e;
  }
  EXPECT_GT(errors, int(good.size()) / 2);
  auto bad = good;
  bad[0] = 'X';
  EXPECT_NE(replay_all(bad).find("offset 0: not a frame-state recording"), std::string::npos);
  bad = good;
  bad[8] = 'Q';  // the first record's tag
  EXPECT_NE(replay_all(bad).find("offset 8: unknown record 'Q'"), std::string::npos) << replay_all(bad);
  bad = good;
  bad[9] = char(0xff);  // the first frame's length: over the limit
  bad[10] = bad[11] = bad[12] = char(0xff);
  EXPECT_NE(replay_all(bad).find("over the limit"), std::string::npos) << replay_all(bad);
  bad = good;
  bad[13] = 'X';  // the first state's magic
  EXPECT_NE(replay_all(bad).find("frame at offset 13: frame state: offset 0"), std::string::npos) << replay_all(bad);
}

}  // namespace
}  // namespace fog::cluster
