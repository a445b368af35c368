// The per-frame cost of keeping a cluster job in lockstep: ClusterSync::broadcast of a typical
// frame state (2 viewers, 12 output views, 32 models, 4 touches) and barrier_before_swap, per
// frame, medians and 95th percentiles over FRAMES frames, against a 60 Hz frame (16.7 ms). Run it
// under mpirun with 2 and 4 ranks: bench/cluster/run.sh. Each frame also spends WORK_MS (default
// 2) of simulated rendering, so the barrier measures the ranks' skew as in a real frame loop.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "fog/cluster/cluster_sync.hpp"

namespace {

fog::cluster::FrameState typical_state(uint64_t k) {
  using namespace fog::cluster;
  FrameState s;
  s.frame = k;
  s.time_s = double(k) / 60;
  s.viewers = {{1, fog::Vec3(0.3, 1.6, 1.8), 0.063}, {2, fog::Vec3(-0.5, 1.7, -1.2), 0}};
  for (uint32_t o = 0; o < 12; ++o) s.views.push_back({o, fog::Vec3(0.1 * o, 0, o % 2 ? -2.0 : 2.0), 1.0, 0});
  s.models.resize(32);
  s.touches = {{1, 0, fog::Side::kFront, fog::Vec2(0.1, 0.2), 1},
               {2, 1, fog::Side::kBack, fog::Vec2(-0.3, 0), 2},
               {3, 2, fog::Side::kFront, fog::Vec2(0.5, -0.4), 1},
               {4, 0, fog::Side::kBack, fog::Vec2(0, 0), -1}};
  return s;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::min(v.size() - 1, size_t(p * double(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  const uint64_t frames = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 2000;
  const double work_ms = argc > 2 ? std::atof(argv[2]) : 2.0;
  auto sync = fog::cluster::ClusterSync::init(&argc, &argv);
  if (!sync) {
    std::fprintf(stderr, "%s\n", sync.error().message.c_str());
    return 1;
  }
  auto& s = **sync;
  if (auto st = s.startup(); !st) return fog::cluster::kExitRankLost;
  std::vector<double> bcast_us, barrier_us;
  const size_t bytes = fog::cluster::encode_frame_state(typical_state(0))->size();
  for (uint64_t k = 0; k < frames; ++k) {
    fog::cluster::FrameState state;
    if (s.is_device_rank()) state = typical_state(k);
    if (auto st = s.broadcast(state); !st) return fog::cluster::kExitRankLost;
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(work_ms));  // rendering
    if (auto st = s.barrier_before_swap(); !st) return fog::cluster::kExitRankLost;
    if (k >= 50) {  // after warm-up
      bcast_us.push_back(s.last_broadcast_s() * 1e6);
      barrier_us.push_back(s.last_barrier_s() * 1e6);
    }
  }
  if (s.is_device_rank()) {
    const double frame_us = 1e6 / 60;
    const double b50 = percentile(bcast_us, 0.5), w50 = percentile(barrier_us, 0.5);
    std::printf("ranks %d, state %zu bytes, %zu frames, %.1f ms simulated rendering per frame\n", s.size(), bytes,
                bcast_us.size(), work_ms);
    std::printf("  broadcast      median %8.1f us  p95 %8.1f us\n", b50, percentile(bcast_us, 0.95));
    std::printf("  swap barrier   median %8.1f us  p95 %8.1f us\n", w50, percentile(barrier_us, 0.95));
    std::printf("  sync per frame median %8.1f us = %.2f %% of a 60 Hz frame (%.0f us)\n", b50 + w50,
                100 * (b50 + w50) / frame_us, frame_us);
  }
  return 0;
}
