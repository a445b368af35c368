// LOD preparation time of a point cloud: bench_lod_build FILE [repeats]. Loads the model (not
// timed), builds PointLod over its positions and prints the median build time over the repeats.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "fog/scenes/loaders.hpp"
#include "fog/viewer/lod.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_lod_build FILE [repeats]\n");
    return 2;
  }
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  auto m = fog::scenes::load_model(argv[1]);
  if (!m) {
    std::fprintf(stderr, "%s\n", m.error().message.c_str());
    return 1;
  }
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto lod = fog::viewer::PointLod::build(m->positions);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (lod.point_count() != m->point_count()) return 1;
  }
  std::sort(ms.begin(), ms.end());
  std::printf("points=%zu lod_build_ms_median=%.0f (of %d)\n", m->point_count(), ms[ms.size() / 2], repeats);
  return 0;
}
