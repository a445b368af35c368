// Shared by the peer adapters: time one load in-process, print the line load_bench.py reads.
#pragma once

#include <sys/resource.h>

#include <chrono>
#include <cstdio>

template <class Fn>
int run_timed(Fn&& load) {
  const auto t0 = std::chrono::steady_clock::now();
  size_t points = 0, triangles = 0;
  if (!load(points, triangles)) return 1;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("ms=%.2f points=%zu triangles=%zu maxrss_kb=%ld\n", ms, points, triangles, ru.ru_maxrss);
  return 0;
}
