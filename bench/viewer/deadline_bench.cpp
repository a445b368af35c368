// The frame-deadline point budget on the off-screen (llvmpipe) context: two 1280x800 views per
// frame (front and back) of one LOD cloud growing from 1 M to 20 M points, the per-view budget
// chosen by viewer::FrameBudget for a target frame rate, against the fixed default budget
// (RendererOptions::point_budget_per_view, 4 M). Counters per model size:
//   frame_ms_p50 / target_ms and frame_ms_p90 / target_ms over the settled frames (the last half),
//   fixed_frame_ms (the fixed budget's frame time), budget (the settled per-view budget) and
//   points_per_s drawn.
// FOG_DEADLINE_FPS overrides the target (default 8 fps: see docs/rendering.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>

#include "fog/viewer/frame_budget.hpp"
#include "bench_support.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/renderer.hpp"

namespace fog::viewer {
namespace {

constexpr int kW = 1280, kH = 800;
constexpr int kFrames = 40;  // the budget settles within the first half

double target_fps() {
  const char* e = std::getenv("FOG_DEADLINE_FPS");
  return e ? std::max(0.5, std::atof(e)) : 8.0;
}

using bench::context;

// A room-sized cloud around the film: walls and a sculpture-like blob, so the LOD selection has
// near and far nodes like a real scan.
std::shared_ptr<scenes::Model> cloud(size_t n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 0.25f);
  auto m = std::make_shared<scenes::Model>();
  m->positions.resize(n * 3);
  m->colors.resize(n * 4);
  for (size_t i = 0; i < n; ++i) {
    float x, y, z;
    if (i % 3 == 0) {  // the blob at the film
      x = g(rng), y = g(rng), z = g(rng);
    } else {  // a box room 6 x 3 x 8 m
      const int face = static_cast<int>(i % 5);
      x = 3 * u(rng), y = 1.5f * u(rng), z = 4 * u(rng);
      if (face == 0) x = -3;
      if (face == 1) x = 3;
      if (face == 2) y = -1.5f;
      if (face == 3) z = -4;
      if (face == 4) z = 4;
    }
    m->positions[i * 3] = x, m->positions[i * 3 + 1] = y, m->positions[i * 3 + 2] = z;
    m->colors[i * 4] = uint8_t(128 + 100 * x / 3), m->colors[i * 4 + 1] = uint8_t(128 + 80 * y / 1.5f);
    m->colors[i * 4 + 2] = uint8_t(128 + 30 * z / 4), m->colors[i * 4 + 3] = 255;
  }
  return m;
}

ViewSpec view(Side side) {
  ViewSpec v;
  v.side = side;
  v.eye_m = side == Side::kFront ? Vec3(0.3, 0.1, 2.0) : Vec3(-0.3, 0.1, -2.0);
  v.size_px = {kW, kH};
  return v;
}

double frame_ms(Renderer& r) {
  const auto t0 = std::chrono::steady_clock::now();
  (void)r.render_view(view(Side::kFront), 0);
  (void)r.render_view(view(Side::kBack), 1);
  r.finish();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void BM_Deadline(benchmark::State& state) {
  const size_t n = static_cast<size_t>(state.range(0));
  RendererOptions o;
  o.lod_min_points = 500'000;
  o.lod_cache = false;
  auto r = Renderer::create(context(), o);
  if (!r) return state.SkipWithError(r.error().message.c_str());
  SceneContent content;
  SceneModel m;
  m.name = "cloud";
  m.model = cloud(n);
  m.point_size_px = 1;
  m.point_style = scenes::PointStyle::kFixed;
  content.models.push_back(m);
  if (Status s = (*r)->set_scene(content); !s) return state.SkipWithError(s.error().message.c_str());
  (void)frame_ms(**r);  // untimed: shader compilation, buffer layout

  // The fixed default budget first.
  std::vector<double> fixed;
  for (int i = 0; i < 5; ++i) fixed.push_back(frame_ms(**r));
  std::sort(fixed.begin(), fixed.end());

  FrameBudgetOptions bo;
  bo.target_frame_ms = 1e3 / target_fps();
  bo.initial_points = o.point_budget_per_view;
  FrameBudget budget(bo);
  std::vector<double> settled;
  double points = 0, seconds = 0;
  for (auto _ : state) {
    for (int f = 0; f < kFrames; ++f) {
      (*r)->set_point_budget_per_view(budget.budget());
      (*r)->reset_stats();
      const double ms = frame_ms(**r);
      const size_t drawn = (*r)->stats().points_drawn / 2;
      budget.update(ms, drawn);
      if (f >= kFrames / 2) {
        settled.push_back(ms);
        points += double((*r)->stats().points_drawn);
        seconds += ms * 1e-3;
      }
    }
  }
  std::sort(settled.begin(), settled.end());
  const double target = bo.target_frame_ms;
  state.counters["target_ms"] = target;
  state.counters["p50_over_target"] = settled[settled.size() / 2] / target;
  state.counters["p90_over_target"] = settled[settled.size() * 9 / 10] / target;
  state.counters["fixed_frame_ms"] = fixed[fixed.size() / 2];
  state.counters["budget"] = double(budget.budget());
  state.counters["points_per_s"] = points / seconds;
}

BENCHMARK(BM_Deadline)
    ->Arg(1'000'000)
    ->Arg(2'000'000)
    ->Arg(5'000'000)
    ->Arg(10'000'000)
    ->Arg(20'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace fog::viewer

BENCHMARK_MAIN();
