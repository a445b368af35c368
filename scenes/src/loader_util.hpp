// Private helpers shared by the model loaders.
#pragma once

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "fog/core/big_arrays.hpp"  // reserve_big, resize_big
#include "fog/core/result.hpp"
#include "fog/scenes/model.hpp"

namespace fog::scenes {

// Decodes PNG/JPEG bytes (stb_image) into RGBA8; false with `error` set when undecodable.
bool decode_image(const unsigned char* data, size_t size, Texture& out, std::string& error);

// Splits `line` at blanks into `out`, reusing its storage (no allocation per line).
inline void split_into(std::string_view line, std::vector<std::string_view>& out) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  out.clear();
  size_t i = 0;
  const size_t n = line.size();
  while (i < n) {
    while (i < n && blank(line[i])) ++i;
    const size_t start = i;
    while (i < n && !blank(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

// How many threads a loader splits `items` of work over: 1 below `min_per_thread` items per
// thread, else up to the hardware's cores (at most 8).
inline unsigned loader_threads(size_t items, size_t min_per_thread = 65536) {
  const unsigned hw = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  return static_cast<unsigned>(std::clamp<size_t>(items / std::max<size_t>(1, min_per_thread), 1, hw));
}

// Calls fn(chunk, begin, end) for `threads` contiguous chunks of [0, n), chunk 0 on the calling
// thread. fn must not throw.
template <class Fn>
void parallel_chunks(size_t n, unsigned threads, Fn&& fn) {
  threads = std::max(1u, threads);
  if (threads == 1 || n < threads) {
    fn(0u, size_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (unsigned c = 1; c < threads; ++c) {
    pool.emplace_back([&fn, c, n, threads] { fn(c, n * c / threads, n * (c + 1) / threads); });
  }
  fn(0u, size_t{0}, n / threads);
  for (auto& t : pool) t.join();
}

// Where a file named inside a model (glTF buffer/image URI, OBJ mtllib or map_Kd) lies: `rel`
// resolved against `base_dir`, the folder of `naming_file`. Unless `allow_outside` is set, an
// absolute path or one whose normal form leaves `base_dir` ("../../etc/passwd") is refused with an
// error naming `naming_file` and `rel`. The check is lexical: links inside the folder are followed.
Result<std::filesystem::path> resolve_inside(const std::filesystem::path& base_dir, std::string_view rel,
                                             const std::string& naming_file, bool allow_outside);

}  // namespace fog::scenes
