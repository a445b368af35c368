// Model loading throughput, as a ratio to reading the same file into memory in the same run:
//   BM_ReadFile/<kind>   - read_file() of the file (page cache warm)
//   BM_LoadPly/<kind>    - load_model() of the same file (read + parse)
// Ratio = time(ReadFile) / time(LoadPly); the target for binary little-endian x/y/z/rgb is >= 0.5.
// Files are generated once into the build tree: 10 M points binary (150 MB), 1 M points ascii.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "fog/core/file.hpp"
#include "fog/scenes/loaders.hpp"

namespace {

std::filesystem::path bench_file(const std::string& kind, size_t points, fog::scenes::PlyFormat format) {
  auto path = std::filesystem::temp_directory_path() / ("fog_bench_" + kind + "_" + std::to_string(points) + ".ply");
  if (std::filesystem::exists(path)) return path;
  fog::scenes::Model m;
  m.positions.resize(points * 3);
  m.colors.resize(points * 4, 255);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-10.f, 10.f);
  for (auto& p : m.positions) p = u(rng);
  for (size_t i = 0; i < points; ++i) m.colors[i * 4] = static_cast<uint8_t>(i);
  // write_ply always writes alpha; drop it for the canonical x/y/z/rgb layout.
  std::string header =
      std::string("ply\nformat ") + (format == fog::scenes::PlyFormat::kAscii ? "ascii" : "binary_little_endian") +
      " 1.0\nelement vertex " + std::to_string(points) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nend_header\n";
  std::string body;
  if (format == fog::scenes::PlyFormat::kAscii) {
    char buf[96];
    for (size_t i = 0; i < points; ++i) {
      int n = std::snprintf(buf, sizeof buf, "%g %g %g %d %d %d\n", m.positions[i * 3], m.positions[i * 3 + 1],
                            m.positions[i * 3 + 2], m.colors[i * 4], 255, 255);
      body.append(buf, static_cast<size_t>(n));
    }
  } else {
    body.reserve(points * 15);
    for (size_t i = 0; i < points; ++i) {
      body.append(reinterpret_cast<const char*>(&m.positions[i * 3]), 12);
      body.append(reinterpret_cast<const char*>(&m.colors[i * 4]), 3);
    }
  }
  (void)fog::write_file_atomic(path, header + body);
  return path;
}

const std::filesystem::path& binary_file() {
  static auto p = bench_file("binary", 10'000'000, fog::scenes::PlyFormat::kBinaryLittleEndian);
  return p;
}
const std::filesystem::path& ascii_file() {
  static auto p = bench_file("ascii", 1'000'000, fog::scenes::PlyFormat::kAscii);
  return p;
}

void BM_ReadFile(benchmark::State& state, const std::filesystem::path& (*file)()) {
  const auto& path = file();
  size_t bytes = 0;
  for (auto _ : state) {
    auto data = fog::read_file(path);
    bytes = data->size();
    benchmark::DoNotOptimize(data->data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes * state.iterations()));
}

void BM_LoadPly(benchmark::State& state, const std::filesystem::path& (*file)()) {
  const auto& path = file();
  size_t points = 0;
  for (auto _ : state) {
    auto m = fog::scenes::load_model(path);
    points = m->point_count();
    benchmark::DoNotOptimize(m->positions.data());
  }
  state.counters["points/s"] =
      benchmark::Counter(static_cast<double>(points * state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_ReadFile, binary_le_xyzrgb_10M, binary_file)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_LoadPly, binary_le_xyzrgb_10M, binary_file)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_ReadFile, ascii_xyzrgb_1M, ascii_file)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_LoadPly, ascii_xyzrgb_1M, ascii_file)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
