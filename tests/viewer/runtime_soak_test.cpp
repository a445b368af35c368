// The off-screen demo run for a long stretch (label soak: FOG_SOAK_SECONDS of exhibit time, by
// default 600) or a short one (the default test suite: a few seconds): its per-second statistics
// must show memory (RSS) and frame time staying flat. The figures are printed either way; only the
// long run compares frame times (a ratio against its own start, never a wall-clock limit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fog/test/support.hpp"
#include "runtime_process.hpp"

namespace fog::test {
namespace {

struct Second {
  double t_s = 0;
  long rss_kb = 0;
  double frame_ms_p50 = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST(RuntimeSoak, FOG_SOAK_TEST_NAME) {
  const int seconds = FOG_SOAK_SECONDS;
  TempDir dir;
  const auto stats = dir / "stats.jsonl";
  // 5 fps keeps the frame loop up with the devices on a slow software renderer, so nothing
  // piles up between them and a growing RSS means a leak.
  AppProcess app({"demo", "--offscreen", "--no-video", "--fps", "5", "--duration", std::to_string(seconds), "--stats",
                  stats.string(), "--out", (dir / "out").string()},
                 dir / "demo.log");
  ASSERT_EQ(app.wait(std::chrono::seconds(seconds * 6 + 180)), 0) << app.log_text();
  std::printf("%s", app.log_text().c_str());

  std::vector<Second> rows;
  std::ifstream in(stats);
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    rows.push_back({j.at("t_s").get<double>(), j.at("rss_kb").get<long>(), j.at("frame_ms_p50").get<double>()});
  }
  ASSERT_GE(rows.size(), static_cast<size_t>(seconds - 2));
  // After a warm-up (scene upload, first scans, LOD and driver buffers), memory stays flat.
  const size_t warm = std::min(rows.size() - 1, std::max<size_t>(3, rows.size() / 10));
  const long rss_start = rows[warm].rss_kb;
  long rss_max = 0;
  for (size_t i = warm; i < rows.size(); ++i) rss_max = std::max(rss_max, rows[i].rss_kb);
  std::printf("soak: %d s, RSS %ld kB after warm-up, %ld kB at most, %ld kB at the end\n", seconds, rss_start, rss_max,
              rows.back().rss_kb);
  EXPECT_LT(rss_max - rss_start, 32 * 1024) << "RSS grew by " << (rss_max - rss_start) << " kB";

  std::vector<double> first, last;
  const size_t tenth = std::max<size_t>(1, rows.size() / 10);
  for (size_t i = warm; i < warm + tenth && i < rows.size(); ++i) first.push_back(rows[i].frame_ms_p50);
  for (size_t i = rows.size() - tenth; i < rows.size(); ++i) last.push_back(rows[i].frame_ms_p50);
  std::printf("soak: frame time p50 %.1f ms in the first tenth, %.1f ms in the last\n", median(first), median(last));
  if (seconds >= 60) {
    EXPECT_LT(median(last), 2.0 * median(first) + 5.0) << "frame time grew over the run";
  }
}

}  // namespace
}  // namespace fog::test
