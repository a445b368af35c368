// Off-screen frame times at 1280x800 per view, two views (front + back) per frame:
//  - 1 M points and a 1 M-triangle mesh through the Renderer, and the same data drawn by a bare
//    program (one draw call, minimal shader) in the same context: the ratio is our overhead;
//  - LOD clouds of 1 M, 5 M and 20 M points at one point budget per view (should be flat);
//  - points per second drawn;
//  - late re-projection of one finished 1280x800 view (1 M points, and the 1 M-triangle mesh) to
//    an eye 3 cm away, against rendering that view: the re-projection's cost is the scene's
//    independent per-pixel pass, so render_ms / reproject_ms grows with the scene.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>

#include "bench_support.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/renderer.hpp"
#include "gl_functions.hpp"

namespace fog::viewer {
namespace {

constexpr int kW = 1280, kH = 800;
constexpr size_t kLodBudget = 1'000'000;

using bench::context;

scenes::Model random_cloud(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-1.0f, 1.0f), y(-0.75f, 0.75f), z(-1.5f, 0.5f);
  std::uniform_int_distribution<int> c(0, 255);
  scenes::Model m;
  m.positions.resize(n * 3);
  m.colors.resize(n * 4);
  for (size_t i = 0; i < n; ++i) {
    m.positions[i * 3] = x(rng), m.positions[i * 3 + 1] = y(rng), m.positions[i * 3 + 2] = z(rng);
    m.colors[i * 4] = uint8_t(c(rng)), m.colors[i * 4 + 1] = uint8_t(c(rng)), m.colors[i * 4 + 2] = uint8_t(c(rng));
    m.colors[i * 4 + 3] = 255;
  }
  return m;
}

// A wavy height field of (side - 1)^2 * 2 triangles without colours (lit).
scenes::Model grid_mesh(int side) {
  scenes::Model m;
  for (int j = 0; j < side; ++j) {
    for (int i = 0; i < side; ++i) {
      const float u = float(i) / (side - 1), v = float(j) / (side - 1);
      m.positions.insert(m.positions.end(),
                         {-1.0f + 2 * u, -0.75f + 1.5f * v, -0.3f + 0.1f * std::sin(u * 30) * std::cos(v * 20)});
    }
  }
  for (int j = 0; j + 1 < side; ++j) {
    for (int i = 0; i + 1 < side; ++i) {
      const uint32_t a = j * side + i, b = a + 1, c = a + side, d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  }
  return m;
}

const scenes::Model& cached_model(const std::string& key) {
  static std::map<std::string, std::shared_ptr<scenes::Model>> cache;
  auto& slot = cache[key];
  if (!slot) {
    if (key == "mesh1M")
      slot = std::make_shared<scenes::Model>(grid_mesh(708));
    else
      slot = std::make_shared<scenes::Model>(random_cloud(std::stoul(key), 42));
  }
  return *slot;
}

ViewSpec view(Side side) {
  ViewSpec v;
  v.side = side;
  v.eye_m = side == Side::kFront ? Vec3(0.3, 0.1, 2.0) : Vec3(-0.3, 0.1, -2.0);
  v.size_px = {kW, kH};
  return v;
}

void run_renderer(benchmark::State& state, const std::string& key, const RendererOptions& options,
                  scenes::PointStyle style) {
  auto r = Renderer::create(context(), options);
  if (!r) return state.SkipWithError(r.error().message.c_str());
  SceneContent content = bench::one_model(cached_model(key), key, style);
  const auto t0 = std::chrono::steady_clock::now();
  if (Status s = (*r)->set_scene(content); !s) return state.SkipWithError(s.error().message.c_str());
  (*r)->finish();
  const double upload_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // One untimed frame: llvmpipe compiles shaders and lays out buffers on the first draw.
  (void)(*r)->render_view(view(Side::kFront), 0);
  (void)(*r)->render_view(view(Side::kBack), 1);
  (*r)->finish();
  (*r)->reset_stats();
  for (auto _ : state) {
    (void)(*r)->render_view(view(Side::kFront), 0);
    (void)(*r)->render_view(view(Side::kBack), 1);
    (*r)->finish();
  }
  const auto& s = (*r)->stats();
  state.counters["points_per_frame"] = double(s.points_drawn) / double(state.iterations());
  state.counters["points_per_s"] = benchmark::Counter(double(s.points_drawn), benchmark::Counter::kIsRate);
  state.counters["triangles_per_s"] = benchmark::Counter(double(s.triangles_drawn), benchmark::Counter::kIsRate);
  state.counters["prepare_s"] = upload_s;
}

// The same data, one plain program, one draw per view: what our pipeline is measured against.
void run_bare(benchmark::State& state, const std::string& key) {
  const GlFunctions& gl = context().gl();
  const scenes::Model& m = cached_model(key);
  const char* vs = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 color;
uniform mat4 mvp;
out vec4 v_color;
void main() { gl_Position = mvp * vec4(position, 1.0); gl_PointSize = 1.0; v_color = color; })";
  const char* fs = R"(#version 330 core
in vec4 v_color;
out vec4 frag_color;
void main() { frag_color = v_color; })";
  auto shader = [&](GLenum type, const char* src) {
    GLuint s = gl.CreateShader(type);
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    return s;
  };
  GLuint program = gl.CreateProgram();
  gl.AttachShader(program, shader(GL_VERTEX_SHADER, vs));
  gl.AttachShader(program, shader(GL_FRAGMENT_SHADER, fs));
  gl.LinkProgram(program);
  GLuint vao = 0, buffers[3] = {};
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  gl.GenBuffers(3, buffers);
  gl.BindBuffer(GL_ARRAY_BUFFER, buffers[0]);
  gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(m.positions.size() * 4), m.positions.data(), GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  if (m.has_colors()) {
    gl.BindBuffer(GL_ARRAY_BUFFER, buffers[1]);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(m.colors.size()), m.colors.data(), GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
  } else {
    gl.VertexAttrib4f(1, 0.8f, 0.8f, 0.8f, 1.0f);
  }
  if (m.is_mesh()) {
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[2]);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * 4), m.indices.data(), GL_STATIC_DRAW);
  }
  GLuint fbo[2] = {}, color[2] = {}, depth[2] = {};
  for (int i = 0; i < 2; ++i) {
    gl.GenTextures(1, &color[i]);
    gl.BindTexture(GL_TEXTURE_2D, color[i]);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kW, kH, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    gl.GenRenderbuffers(1, &depth[i]);
    gl.BindRenderbuffer(GL_RENDERBUFFER, depth[i]);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, kW, kH);
    gl.GenFramebuffers(1, &fbo[i]);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo[i]);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color[i], 0);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth[i]);
  }
  const auto corners_f = view_corners(Side::kFront, 2.0, 1.5), corners_b = view_corners(Side::kBack, 2.0, 1.5);
  const Eigen::Matrix4f mvp[2] = {
      off_axis_frustum(corners_f, view(Side::kFront).eye_m, 0.05, 200).view_projection().cast<float>(),
      off_axis_frustum(corners_b, view(Side::kBack).eye_m, 0.05, 200).view_projection().cast<float>()};
  gl.UseProgram(program);
  const GLint loc = gl.GetUniformLocation(program, "mvp");
  gl.Enable(GL_DEPTH_TEST);
  auto frame = [&] {
    for (int i = 0; i < 2; ++i) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo[i]);
      gl.Viewport(0, 0, kW, kH);
      gl.ClearColor(0, 0, 0, 1);
      gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      gl.UniformMatrix4fv(loc, 1, GL_FALSE, mvp[i].data());
      if (m.is_mesh()) {
        gl.DrawElements(GL_TRIANGLES, GLsizei(m.indices.size()), GL_UNSIGNED_INT, nullptr);
      } else {
        gl.DrawArrays(GL_POINTS, 0, GLsizei(m.point_count()));
      }
    }
    gl.Finish();
  };
  frame();  // untimed, as for the renderer: shader compilation and buffer layout on first draw
  for (auto _ : state) frame();
  const double per_frame = m.is_mesh() ? double(m.triangle_count()) * 2 : double(m.point_count()) * 2;
  state.counters[m.is_mesh() ? "triangles_per_s" : "points_per_s"] =
      benchmark::Counter(per_frame * double(state.iterations()), benchmark::Counter::kIsRate);
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.DeleteFramebuffers(2, fbo);
  gl.DeleteTextures(2, color);
  gl.DeleteRenderbuffers(2, depth);
  gl.DeleteBuffers(3, buffers);
  gl.DeleteVertexArrays(1, &vao);
  gl.DeleteProgram(program);
}

RendererOptions no_lod() {
  RendererOptions o;
  o.lod_min_points = 100'000'000;
  return o;
}

void BM_Points1M_Bare(benchmark::State& state) { run_bare(state, "1000000"); }
void BM_Points1M_Renderer(benchmark::State& state) {
  run_renderer(state, "1000000", no_lod(), scenes::PointStyle::kFixed);
}
void BM_Points1M_RendererRound(benchmark::State& state) {
  run_renderer(state, "1000000", no_lod(), scenes::PointStyle::kRound);
}
void BM_Mesh1M_Bare(benchmark::State& state) { run_bare(state, "mesh1M"); }
void BM_Mesh1M_Renderer(benchmark::State& state) {
  run_renderer(state, "mesh1M", no_lod(), scenes::PointStyle::kFixed);
}

void BM_Lod(benchmark::State& state) {
  RendererOptions o;
  o.lod_min_points = 500'000;
  o.point_budget_per_view = kLodBudget;
  o.lod_cache = false;
  run_renderer(state, std::to_string(state.range(0)), o, scenes::PointStyle::kFixed);
}

// One view rendered at P0 per frame untimed; each timed iteration re-projects it to P1.
void BM_Reproject(benchmark::State& state, const std::string& key, bool compute = true) {
  RendererOptions options = no_lod();
  options.compute_reprojection = compute;
  auto r = Renderer::create(context(), options);
  if (!r) return state.SkipWithError(r.error().message.c_str());
  SceneContent content = bench::one_model(cached_model(key), key, scenes::PointStyle::kFixed);
  if (Status s = (*r)->set_scene(content); !s) return state.SkipWithError(s.error().message.c_str());
  const ViewSpec v0 = view(Side::kFront);
  const Vec3 p1 = v0.eye_m + Vec3(0.03, 0.0, 0.0);
  auto first = (*r)->render_view(v0, 0);  // untimed: shader compilation
  if (!first) return state.SkipWithError(first.error().message.c_str());
  (void)(*r)->reproject_view(*first, p1);
  (*r)->finish();
  double render_s = 0, reproject_s = 0;
  int renders = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto t0 = std::chrono::steady_clock::now();
    auto h = (*r)->render_view(v0, 0);
    (*r)->finish();
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++renders;
    state.ResumeTiming();
    const auto t1 = std::chrono::steady_clock::now();
    auto done = (*r)->reproject_view(*h, p1);
    (*r)->finish();
    reproject_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    if (!done || !*done) return state.SkipWithError("re-projection failed");
  }
  state.counters["render_ms"] = 1e3 * render_s / renders;
  state.counters["reproject_ms"] = 1e3 * reproject_s / renders;
  state.counters["reproject_over_render"] = reproject_s / render_s;
}
void BM_Reproject_Points1M(benchmark::State& state) { BM_Reproject(state, "1000000"); }
void BM_Reproject_Mesh1M(benchmark::State& state) { BM_Reproject(state, "mesh1M"); }
// The OpenGL 3.3 path (one point per pixel), for contexts without compute shaders.
void BM_Reproject_Points1M_PointPass(benchmark::State& state) { BM_Reproject(state, "1000000", false); }
void BM_Reproject_Mesh1M_PointPass(benchmark::State& state) { BM_Reproject(state, "mesh1M", false); }

BENCHMARK(BM_Reproject_Points1M)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(20);
BENCHMARK(BM_Reproject_Mesh1M)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(20);
BENCHMARK(BM_Reproject_Points1M_PointPass)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(20);
BENCHMARK(BM_Reproject_Mesh1M_PointPass)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(20);
BENCHMARK(BM_Points1M_Bare)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Points1M_Renderer)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Points1M_RendererRound)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Mesh1M_Bare)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Mesh1M_Renderer)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Lod)
    ->Arg(1'000'000)
    ->Arg(5'000'000)
    ->Arg(20'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(10);

}  // namespace
}  // namespace fog::viewer

BENCHMARK_MAIN();
