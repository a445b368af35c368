// One load of one model file, timed inside the process (start-up excluded), for load_bench.py:
//   bench_load_one FILE            fogscreen's load_model()
//   bench_load_one --read FILE     the yardstick: open + one read() of the whole file into memory
//   bench_load_one --make DIR      writes the standard test files: PLY with the project's own writer;
//                                  OBJ, glb and binary_compressed PCD with the small writers below
// Prints one line: "ms=<wall> points=<n> triangles=<n> maxrss_kb=<peak RSS>".
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "fog/core/file.hpp"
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

// "v x y z" and "f a b c" lines, as scanning tools write meshes.
std::string obj_text(const fog::scenes::Model& m) {
  std::string out = "# written by bench_load_one\n";
  char buf[32];
  for (size_t i = 0; i < m.positions.size(); i += 3) {
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      out.append(buf, std::to_chars(buf, buf + sizeof(buf), m.positions[i + k]).ptr);
    }
    out += '\n';
  }
  for (size_t i = 0; i < m.indices.size(); i += 3) {
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      out.append(buf, std::to_chars(buf, buf + sizeof(buf), m.indices[i + k] + 1).ptr);
    }
    out += '\n';
  }
  return out;
}

// One buffer (float VEC3 positions, then uint32 indices) in a binary glTF 2.0 container.
std::string glb_bytes(const fog::scenes::Model& m) {
  const size_t pos_bytes = m.positions.size() * 4, idx_bytes = m.indices.size() * 4;
  const std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
      "\"buffers\":[{\"byteLength\":" +
      std::to_string(pos_bytes + idx_bytes) +
      "}],\"bufferViews\":[{\"buffer\":0,\"byteLength\":" + std::to_string(pos_bytes) +
      "},{\"buffer\":0,\"byteOffset\":" + std::to_string(pos_bytes) + ",\"byteLength\":" + std::to_string(idx_bytes) +
      "}],\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" + std::to_string(m.point_count()) +
      ",\"type\":\"VEC3\"},{\"bufferView\":1,\"componentType\":5125,\"count\":" + std::to_string(m.indices.size()) +
      ",\"type\":\"SCALAR\"}]}";
  std::string j = json;
  while (j.size() % 4) j += ' ';
  const uint32_t bin_len = static_cast<uint32_t>(pos_bytes + idx_bytes);
  const uint32_t header[5] = {0x46546C67u, 2, static_cast<uint32_t>(12 + 8 + j.size() + 8 + bin_len),
                              static_cast<uint32_t>(j.size()), 0x4E4F534Au};
  std::string out(reinterpret_cast<const char*>(header), sizeof(header));
  out += j;
  const uint32_t bin_header[2] = {bin_len, 0x004E4942u};
  out.append(reinterpret_cast<const char*>(bin_header), 8);
  out.append(reinterpret_cast<const char*>(m.positions.data()), pos_bytes);
  out.append(reinterpret_cast<const char*>(m.indices.data()), idx_bytes);
  return out;
}

// Greedy LZF (the liblzf stream format PCL writes): 3-byte hash matches up to 8 KiB back.
std::string lzf_compress(const uint8_t* in, size_t n) {
  std::vector<size_t> table(size_t{1} << 16, SIZE_MAX);
  std::string out;
  size_t lit = 0, i = 0;
  auto literals = [&](size_t end) {
    while (lit < end) {
      const size_t k = std::min<size_t>(32, end - lit);
      out += static_cast<char>(k - 1);
      out.append(reinterpret_cast<const char*>(in + lit), k);
      lit += k;
    }
  };
  while (i + 2 < n) {
    const uint32_t h = ((uint32_t{in[i]} << 16 | uint32_t{in[i + 1]} << 8 | in[i + 2]) * 2654435761u) >> 16;
    const size_t cand = table[h];
    table[h] = i;
    if (cand != SIZE_MAX && i - cand <= 8192 && std::memcmp(in + cand, in + i, 3) == 0) {
      size_t len = 3;
      const size_t max_len = std::min<size_t>(264, n - i);
      while (len < max_len && in[cand + len] == in[i + len]) ++len;
      literals(i);
      const size_t off = i - cand - 1, l = len - 2;
      out += static_cast<char>(((l < 7 ? l : 7) << 5) | (off >> 8));
      if (l >= 7) out += static_cast<char>(l - 7);
      out += static_cast<char>(off & 0xff);
      i += len;
      lit = i;
    } else {
      ++i;
    }
  }
  literals(n);
  return out;
}

// An organised w x h cloud (a smooth depth surface with a colour ramp, as a depth camera gives),
// x y z rgb, stored as PCL's binary_compressed.
std::string pcd_compressed(size_t w, size_t h) {
  const size_t n = w * h;
  std::vector<float> soa(n * 4);
  for (size_t r = 0; r < h; ++r) {
    for (size_t c = 0; c < w; ++c) {
      const size_t i = r * w + c;
      const float z = 2.f + 0.5f * std::sin(static_cast<float>(c) * 0.01f) * std::cos(static_cast<float>(r) * 0.013f);
      soa[i] = (static_cast<float>(c) - static_cast<float>(w) / 2) * 0.001f * z;
      soa[n + i] = (static_cast<float>(r) - static_cast<float>(h) / 2) * 0.001f * z;
      soa[2 * n + i] = z;
      const uint32_t rgb = (static_cast<uint32_t>(c * 255 / w) << 16) | (static_cast<uint32_t>(r * 255 / h) << 8) | 128;
      std::memcpy(&soa[3 * n + i], &rgb, 4);
    }
  }
  const std::string lzf = lzf_compress(reinterpret_cast<const uint8_t*>(soa.data()), soa.size() * 4);
  std::string out =
      "# .PCD v0.7 - written by bench_load_one\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\n"
      "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " +
      std::to_string(w) + "\nHEIGHT " + std::to_string(h) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
      "\nDATA binary_compressed\n";
  const uint32_t sizes[2] = {static_cast<uint32_t>(lzf.size()), static_cast<uint32_t>(soa.size() * 4)};
  out.append(reinterpret_cast<const char*>(sizes), 8);
  out += lzf;
  return out;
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
  const Model& grid = jobs[1].m;
  const struct {
    const char* name;
    std::string bytes;
  } others[] = {{"mesh_2M.obj", obj_text(grid)},
                {"mesh_2M.glb", glb_bytes(grid)},
                {"points_1M_compressed.pcd", pcd_compressed(1000, 1000)}};
  for (const auto& o : others) {
    const std::string path = dir + "/" + o.name;
    if (auto st = fog::write_file_atomic(path, o.bytes); !st) {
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
