// The off-screen demo run for a long stretch (label soak: FOG_SOAK_SECONDS of exhibit time, by
// default 600) or a short one (the default test suite: a few seconds): its per-second statistics
// must show memory (RSS) and the work per frame staying flat. The figures are printed either way;
// only the long run compares the work per frame (a ratio against its own start, never a limit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fog/test/support.hpp"
#include "app_process.hpp"

namespace fog::test {
namespace {

struct Second {
  double t_s = 0;
  long rss_kb = 0;
  double frame_ms_p50 = 0;
  double cpu_ms_per_frame = 0;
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
    rows.push_back({j.at("t_s").get<double>(), j.at("rss_kb").get<long>(), j.at("frame_ms_p50").get<double>(),
                    j.at("cpu_ms_per_frame").get<double>()});
  }
  ASSERT_GE(rows.size(), static_cast<size_t>(seconds - 2));
  // After a warm-up (scene upload, first scans, LOD and driver buffers, and the demo's switch to
  // its second scene at 4 s, the acquired building, loaded by 7 s), memory stays flat.
  const size_t warm = std::min(rows.size() - 1, std::max<size_t>(7, rows.size() / 10));
  // The demo switches between its two scenes every 20 s, and while the next one loads the old one
  // is still on show, so RSS peaks at each switch and differs per scene: a leak is the typical
  // level growing. Compared: medians over whole 40 s periods (both scenes equally) at the start
  // after the warm-up and at the end; a short run (under three periods) uses tenths.
  constexpr size_t kPeriod = 40;
  const size_t after_warm = rows.size() - warm;
  const size_t span = after_warm >= 3 * kPeriod ? std::max(kPeriod, after_warm / 5 / kPeriod * kPeriod)
                                                : std::max<size_t>(1, after_warm / 10);
  auto window = [&](size_t from, auto field) {
    std::vector<double> v;
    for (size_t i = from; i < from + span && i < rows.size(); ++i) v.push_back(static_cast<double>(rows[i].*field));
    return median(v);
  };
  long rss_max = 0;
  for (size_t i = warm; i < rows.size(); ++i) rss_max = std::max(rss_max, rows[i].rss_kb);
  const double rss_first = window(warm, &Second::rss_kb), rss_last = window(rows.size() - span, &Second::rss_kb);
  std::printf("soak: %d s, RSS median %.0f kB after warm-up, %.0f kB at the end (%zu s windows), %ld kB at most\n",
              seconds, rss_first, rss_last, span, rss_max);
  EXPECT_LT(rss_last - rss_first, 32 * 1024) << "RSS grew by " << rss_last - rss_first << " kB";

  // Work per frame: process CPU time (all threads) per frame, which other programs on the machine
  // do not inflate the way they do the frame's wall time (printed too).
  const double cpu_first = window(warm, &Second::cpu_ms_per_frame);
  const double cpu_last = window(rows.size() - span, &Second::cpu_ms_per_frame);
  std::printf("soak: CPU per frame %.1f ms at the start, %.1f ms at the end; frame time p50 %.1f ms, %.1f ms\n",
              cpu_first, cpu_last, window(warm, &Second::frame_ms_p50),
              window(rows.size() - span, &Second::frame_ms_p50));
  if (seconds >= 60) {
    EXPECT_LT(cpu_last, 1.5 * cpu_first + 5.0) << "the work per frame grew over the run";
  }
}

}  // namespace
}  // namespace fog::test
