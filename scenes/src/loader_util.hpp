// Private helpers shared by the model loaders.
#pragma once

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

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

// Asks for transparent huge pages over the 2 MiB pages of [p, p + bytes) (those that start inside
// it; the heap's slack after an array from reserve_big is part of its last page). Big vertex
// arrays fault in 512 times fewer pages; on a VM a 4 KiB page fault costs microseconds.
void advise_huge_pages(void* p, size_t bytes);

// Faults in the whole pages of [p, p + bytes) for writing in one system call
// (MADV_POPULATE_WRITE, Linux 5.14) instead of one fault per page on first touch: on this VM
// that is 10x faster for a 5 MB array (1.6 ms against 17 ms). Only for memory the caller is
// about to write in full. A kernel without it leaves the pages to fault as before.
void populate_pages(void* p, size_t bytes);

// The capacity to reserve for `n` elements of `element_bytes` so that the heap maps whole 2 MiB
// pages: from 1 MiB up, the request is rounded up to whole 2 MiB pages less glibc's 32 bytes of
// chunk overhead (its mmap'd chunk is then exactly those pages, and Linux >= 6.7 places such a
// mapping on a 2 MiB boundary), so every byte of the array can be a transparent huge page. On this
// VM a fresh 4 MiB array costs 0.3 ms to fill in huge pages against 11 ms in 4 KiB pages. At most
// 2 MiB of slack per array; elsewhere (another allocator or kernel) only that slack.
size_t huge_page_capacity(size_t n, size_t element_bytes);

// Reserves room for `n` elements that the caller fills, advised for huge pages and faulted in
// before it is first touched.
template <class T>
void reserve_big(std::vector<T>& v, size_t n) {
  if (n > v.capacity()) {
    v.reserve(huge_page_capacity(n, sizeof(T)));
    advise_huge_pages(v.data(), v.capacity() * sizeof(T));
    populate_pages(v.data(), n * sizeof(T));
  }
}

// Resizes `v` to `n` elements, the new storage advised for huge pages and faulted in before it
// is first touched.
template <class T>
void resize_big(std::vector<T>& v, size_t n) {
  reserve_big(v, n);
  v.resize(n);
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
