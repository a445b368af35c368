#include "fog/core/big_arrays.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>

namespace fog {
namespace {

#ifdef MADV_COLLAPSE
constexpr int kMadvCollapse = MADV_COLLAPSE;
#else
constexpr int kMadvCollapse = 25;  // Linux 6.1's value; glibc 2.36's headers do not name it yet
#endif

}  // namespace

void advise_huge_pages(void* p, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20, kPage = 4096;
  if (!p || bytes < kHuge / 2) return;
  // From the 2 MiB page p lies in when the mapping starts on it (reserve_big's arrays), else the next.
  const auto start = reinterpret_cast<uintptr_t>(p);
  const bool from_its_page = (start & (kHuge - 1)) < kPage;
  const auto first = (start & ~(kHuge - 1)) + (from_its_page ? 0 : kHuge);
  const auto end = (start + bytes + kHuge - 1) & ~(kHuge - 1);
  if (end <= first) return;
  ::madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE);  // advice only
  // The heap wrote its chunk header into the first 4 KiB page before this advice, so that 2 MiB
  // page would stay in 4 KiB pages: collapse it now (Linux 6.1; 0.5 ms against 5 ms of small
  // page faults for it here). Failure (older kernel, no free huge page) leaves it as it was.
  if (from_its_page) ::madvise(reinterpret_cast<void*>(first), kHuge, kMadvCollapse);
}

size_t huge_page_capacity(size_t n, size_t element_bytes) {
  constexpr size_t kHuge = size_t{2} << 20, kChunkOverhead = 32, kFrom = size_t{1} << 20;
  if (element_bytes == 0 || n > SIZE_MAX / element_bytes / 2) return n;
  const size_t bytes = n * element_bytes;
  if (bytes < kFrom) return n;
  const size_t mapped = (bytes + kChunkOverhead + kHuge - 1) / kHuge * kHuge;
  return std::max(n, (mapped - kChunkOverhead) / element_bytes);
}

void populate_pages(void* p, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  constexpr uintptr_t kPage = 4096;
  constexpr size_t kWorthIt = size_t{256} << 10;  // below this, the heap's pages are mostly there
  if (!p || bytes < kWorthIt) return;
  const auto begin = (reinterpret_cast<uintptr_t>(p) + kPage - 1) & ~(kPage - 1);
  const auto end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kPage - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);  // EINVAL: older kernel
#else
  (void)p, (void)bytes;
#endif
}

}  // namespace fog
