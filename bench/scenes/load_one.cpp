// One load of one model file, timed inside the process (start-up excluded), for load_bench.py:
//   bench_load_one FILE            fogscreen's load_model()
//   bench_load_one --read FILE     the yardstick: open + one read() of the whole file into memory
//   bench_load_one --make DIR      writes the standard test files with the project's own writer
// Prints one line: "ms=<wall> points=<n> triangles=<n> maxrss_kb=<peak RSS>".
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "fog/scenes/loaders.hpp"

namespace {

long maxrss_kb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}

int read_once(const char* path, size_t& bytes) {
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 1;
  struct stat st {};
  ::fstat(fd, &st);
  bytes = static_cast<size_t>(st.st_size);
  char* buf = static_cast<char*>(std::malloc(bytes ? bytes : 1));
  size_t have = 0;
  while (have < bytes) {
    const ssize_t n = ::read(fd, buf + have, bytes - have);
    if (n <= 0) break;
    have += static_cast<size_t>(n);
  }
  ::close(fd);
  volatile char sink = bytes ? buf[bytes / 2] : 0;
  (void)sink;
  std::free(buf);
  return have == bytes ? 0 : 1;
}

int make_files(const std::string& dir) {
  using fog::scenes::Model;
  using fog::scenes::PlyFormat;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-10.f, 10.f);
  auto cloud = [&](size_t n) {
    Model m;
    m.positions.resize(n * 3);
    m.colors.resize(n * 4, 255);
    for (auto& p : m.positions) p = u(rng);
    for (size_t i = 0; i < n; ++i) m.colors[i * 4] = static_cast<uint8_t>(i), m.colors[i * 4 + 1] = 7;
    return m;
  };
  // A grid mesh of 2 M triangles (1001 x 1001 vertices), wavy so it is not flat.
  Model mesh;
  const int g = 1001;
  for (int y = 0; y < g; ++y)
    for (int x = 0; x < g; ++x)
      mesh.positions.insert(mesh.positions.end(), {x * 0.01f, y * 0.01f, 0.1f * std::sin(x * 0.05f + y * 0.03f)});
  for (int y = 0; y + 1 < g; ++y) {
    for (int x = 0; x + 1 < g; ++x) {
      const uint32_t a = static_cast<uint32_t>(y * g + x), b = a + 1, c = a + g, d = c + 1;
      mesh.indices.insert(mesh.indices.end(), {a, b, d, a, d, c});
    }
  }
  struct Job {
    const char* name;
    Model m;
    PlyFormat f;
  };
  Job jobs[] = {{"points_10M_binary.ply", cloud(10'000'000), PlyFormat::kBinaryLittleEndian},
                {"mesh_2M_binary.ply", std::move(mesh), PlyFormat::kBinaryLittleEndian},
                {"points_1M_ascii.ply", cloud(1'000'000), PlyFormat::kAscii}};
  for (auto& j : jobs) {
    const std::string path = dir + "/" + j.name;
    if (auto st = fog::scenes::write_ply(path, j.m, j.f); !st) {
      std::fprintf(stderr, "%s\n", st.error().message.c_str());
      return 1;
    }
    std::printf("%s\n", path.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--make") == 0) return make_files(argv[2]);
  const bool yardstick = argc == 3 && std::strcmp(argv[1], "--read") == 0;
  if (argc != 2 && !yardstick) {
    std::fprintf(stderr, "usage: bench_load_one [--read] FILE | --make DIR\n");
    return 2;
  }
  const char* path = argv[argc - 1];
  const auto t0 = std::chrono::steady_clock::now();
  size_t points = 0, triangles = 0;
  if (yardstick) {
    size_t bytes = 0;
    if (read_once(path, bytes) != 0) return 1;
  } else {
    fog::scenes::LoadOptions options;
    options.load_textures = false;
    auto m = fog::scenes::load_model(path, options);
    if (!m) {
      std::fprintf(stderr, "%s\n", m.error().message.c_str());
      return 1;
    }
    points = m->point_count();
    triangles = m->triangle_count();
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("ms=%.2f points=%zu triangles=%zu maxrss_kb=%ld\n", ms, points, triangles, maxrss_kb());
  return 0;
}
