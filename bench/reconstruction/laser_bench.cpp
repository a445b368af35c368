// NDT scan matching and whole-map building on real logs: ms per match of a 361-beam CSAIL scan
// against the previous one (grids built once), the grid build itself, localize_scans on the
// first 200 scans and on the whole Intel log (910 scans; odometry ignored), the local matching
// alone and the whole pipeline per stage on the first 200 scans of each log.
#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "fog/reconstruction/carmen.hpp"
#include "fog/reconstruction/localization.hpp"

namespace {

namespace rc = fog::reconstruction;

const std::vector<rc::PlanarScan>* load(const std::string& name) {
  static std::map<std::string, std::optional<std::vector<rc::PlanarScan>>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    auto log = rc::read_carmen_log(std::filesystem::path(FOG_SHARED_DATA_DIR) / "lms" / name);
    std::optional<std::vector<rc::PlanarScan>> scans;
    if (log) scans = rc::planar_scans(*log);
    it = cache.emplace(name, std::move(scans)).first;
  }
  return it->second ? &*it->second : nullptr;
}

void BM_NdtMatch361(benchmark::State& state) {
  const auto* scans = load("csail-corrected.log.gz");
  if (!scans) return state.SkipWithError("../shared/data/lms/csail-corrected.log.gz is absent");
  const auto& ref = (*scans)[100];
  const auto& scan = (*scans)[101];
  rc::NdtPyramid pyramid(ref.points);
  int iterations = 0;
  for (auto _ : state) {
    rc::NdtMatch m = pyramid.match(scan.points, fog::Pose2{});
    iterations += m.iterations;
    benchmark::DoNotOptimize(m);
  }
  state.counters["points"] = static_cast<double>(scan.points.size());
  state.counters["newton_steps"] = static_cast<double>(iterations) / state.iterations();
}
BENCHMARK(BM_NdtMatch361)->Unit(benchmark::kMillisecond);

void BM_NdtPyramidBuild361(benchmark::State& state) {
  const auto* scans = load("csail-corrected.log.gz");
  if (!scans) return state.SkipWithError("../shared/data/lms/csail-corrected.log.gz is absent");
  for (auto _ : state) {
    rc::NdtPyramid pyramid((*scans)[100].points);
    benchmark::DoNotOptimize(pyramid);
  }
}
BENCHMARK(BM_NdtPyramidBuild361)->Unit(benchmark::kMillisecond);

void BM_NdtSearch361(benchmark::State& state) {
  const auto* scans = load("csail-corrected.log.gz");
  if (!scans) return state.SkipWithError("../shared/data/lms/csail-corrected.log.gz is absent");
  rc::NdtPyramid pyramid((*scans)[100].points);
  for (auto _ : state) benchmark::DoNotOptimize(pyramid.search((*scans)[101].points, fog::Pose2{}, rc::SearchWindow{}));
}
BENCHMARK(BM_NdtSearch361)->Unit(benchmark::kMillisecond);

// state.range(0) scans of the Intel log (0 = all 910).
void BM_IntelMapBuild(benchmark::State& state) {
  const auto* all = load("intel-corrected.log.gz");
  if (!all) return state.SkipWithError("../shared/data/lms/intel-corrected.log.gz is absent");
  std::vector<rc::PlanarScan> scans = *all;
  if (state.range(0) > 0 && scans.size() > static_cast<size_t>(state.range(0)))
    scans.resize(static_cast<size_t>(state.range(0)));
  size_t loops = 0;
  for (auto _ : state) {
    auto r = rc::localize_scans(scans);
    loops = r ? r->loop_closures : 0;
    benchmark::DoNotOptimize(r);
  }
  state.counters["scans"] = static_cast<double>(scans.size());
  state.counters["loop_closures"] = static_cast<double>(loops);
}
BENCHMARK(BM_IntelMapBuild)->Arg(200)->Arg(0)->Unit(benchmark::kSecond)->Iterations(1);

// The first state.range(0) scans of log `name` (0 = all); nullopt (the benchmark skipped, saying
// why) when the log is absent.
std::optional<std::vector<rc::PlanarScan>> first_scans(benchmark::State& state, const char* name) {
  const auto* all = load(name);
  if (!all) {
    state.SkipWithError((std::string("../shared/data/lms/") + name + " is absent").c_str());
    return std::nullopt;
  }
  std::vector<rc::PlanarScan> scans = *all;
  if (state.range(0) > 0 && scans.size() > static_cast<size_t>(state.range(0)))
    scans.resize(static_cast<size_t>(state.range(0)));
  return scans;
}

// The local matching alone (issue #19's real-time target: < 13.3 ms per scan on one core, the
// LMS200's 75 Hz sweep): scan-to-local-map tracking (correlative search with the
// motion prior and free-space judging, NDT refinement, key scans into the chain), with the loop
// closures, the global alignment and the final pass against the map switched off; ms per scan of the first
// state.range(0) scans of a log.
void local_matching(benchmark::State& state, const char* name) {
  auto first = first_scans(state, name);
  if (!first) return;
  const std::vector<rc::PlanarScan>& scans = *first;
  rc::LocalizationOptions o;
  o.loop_candidates = 0;
  o.submap_candidates = 0;
  o.refine_against_map = false;
  o.scan_alignment.rounds = 0;
  double cpu_s = 0;
  rc::LocalizationResult::Timing t;
  for (auto _ : state) {
    const std::clock_t start = std::clock();  // process CPU time: the work of one core
    auto r = rc::localize_scans(scans, o);
    cpu_s += static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
    if (r) {
      t.local_map_s += r->timing.local_map_s;
      t.matching_s += r->timing.matching_s;
    }
    benchmark::DoNotOptimize(r);
  }
  const double per_scan = 1e3 / (static_cast<double>(state.iterations()) * static_cast<double>(scans.size()));
  state.counters["scans"] = static_cast<double>(scans.size());
  state.counters["cpu_ms_per_scan"] = cpu_s * per_scan;
  // The stages (tracking thread's CPU time): the local map's field and grids, and the search itself.
  state.counters["local_map_ms"] = t.local_map_s * per_scan;
  state.counters["matching_ms"] = t.matching_s * per_scan;
}
void BM_LocalMatchingIntel(benchmark::State& state) { local_matching(state, "intel-corrected.log.gz"); }
void BM_LocalMatchingAces(benchmark::State& state) { local_matching(state, "aces-corrected.log.gz"); }
void BM_LocalMatchingCsail(benchmark::State& state) { local_matching(state, "csail-corrected.log.gz"); }
BENCHMARK(BM_LocalMatchingIntel)->Arg(200)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_LocalMatchingAces)->Arg(200)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_LocalMatchingCsail)->Arg(200)->Unit(benchmark::kSecond)->Iterations(1);

// The whole pipeline (default options: tracking, loop closures and graph optimisation on the
// worker thread, global alignment, final pass) on the first state.range(0) scans (0 = the whole log), the closure
// job launched at every state.range(1)-th node (closure_every): ms per scan of each stage, in the
// CPU time of the thread that ran it, the tracking thread's wall-clock wait for the worker at the
// hand-over, and the process CPU time of the whole run (both threads).
void pipeline(benchmark::State& state, const char* name) {
  auto first = first_scans(state, name);
  if (!first) return;
  const std::vector<rc::PlanarScan>& scans = *first;
  rc::LocalizationOptions o;
  o.closure_every = static_cast<int>(state.range(1));
  rc::LocalizationResult::Timing t;
  double cpu_s = 0;
  for (auto _ : state) {
    const std::clock_t start = std::clock();
    auto r = rc::localize_scans(scans, o);
    cpu_s += static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
    if (r) {
      t.local_map_s += r->timing.local_map_s;
      t.matching_s += r->timing.matching_s;
      t.closures_s += r->timing.closures_s;
      t.optimization_s += r->timing.optimization_s;
      t.alignment_s += r->timing.alignment_s;
      t.final_pass_s += r->timing.final_pass_s;
      t.closure_wait_s += r->timing.closure_wait_s;
    }
    benchmark::DoNotOptimize(r);
  }
  const double per_scan = 1e3 / (static_cast<double>(state.iterations()) * static_cast<double>(scans.size()));
  state.counters["scans"] = static_cast<double>(scans.size());
  state.counters["alignment_ms"] = t.alignment_s * per_scan;
  state.counters["local_ms"] = (t.local_map_s + t.matching_s) * per_scan;
  state.counters["closures_ms"] = t.closures_s * per_scan;
  state.counters["optimize_ms"] = t.optimization_s * per_scan;
  state.counters["final_pass_ms"] = t.final_pass_s * per_scan;
  state.counters["wait_ms"] = t.closure_wait_s * per_scan;
  state.counters["cpu_ms_per_scan"] = cpu_s * per_scan;
}
void BM_PipelineIntel(benchmark::State& state) { pipeline(state, "intel-corrected.log.gz"); }
void BM_PipelineAces(benchmark::State& state) { pipeline(state, "aces-corrected.log.gz"); }
void BM_PipelineCsail(benchmark::State& state) { pipeline(state, "csail-corrected.log.gz"); }
BENCHMARK(BM_PipelineIntel)->Args({200, 1})->Args({200, 2})->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_PipelineAces)->Args({200, 1})->Args({200, 2})->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_PipelineCsail)->Args({200, 1})->Args({200, 2})->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
