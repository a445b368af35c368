#include "fog/core/big_arrays.hpp"

#include <malloc.h>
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

constexpr uintptr_t kHuge = uintptr_t{2} << 20;
constexpr size_t kCollapseUpTo = size_t{16} << 20;

}  // namespace

void advise_huge_pages(void* p, size_t bytes) {
  const auto start = reinterpret_cast<uintptr_t>(p);
  const auto first = (start + kHuge - 1) & ~(kHuge - 1), end = (start + bytes) & ~(kHuge - 1);
  if (p && end > first) ::madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE);  // advice only
}

void prepare_big_array(void* p, size_t capacity_bytes, size_t used_bytes) {
  if (!p) return;
  const auto start = reinterpret_cast<uintptr_t>(p);
  // Whether the array is a mapping of its own made of whole 2 MiB pages (huge_page_capacity's
  // request, which glibc serves by mmap while the request is over its mmap threshold): its chunk
  // starts on a 2 MiB boundary (the 16 bytes of header before p) and ends on one. A request the
  // heap served from its arena (a threshold raised by earlier frees) fails this, and then only the
  // 2 MiB pages wholly inside the array are advised: the heap's neighbours are left alone.
  const size_t usable = ::malloc_usable_size(p);  // sanitizers answer with the size asked for
  const bool own_huge_pages = (start & (kHuge - 1)) == 16 && usable >= capacity_bytes && usable >= kHuge / 2 &&
                              ((start + usable) & (kHuge - 1)) == 0;
  if (own_huge_pages) {
    const uintptr_t first = start - 16;
    ::madvise(reinterpret_cast<void*>(first), start + usable - first, MADV_HUGEPAGE);  // advice only
    // The heap wrote the chunk header into the first 4 KiB page before the advice, so that 2 MiB
    // page would stay in 4 KiB pages: collapse it now (Linux 6.1; 0.5 ms here against 5 ms of
    // small page faults). Failure (older kernel, no free huge page) leaves it as it was. Only for
    // arrays up to 16 MiB, where that page is a large part of the whole: a collapse compacts
    // memory synchronously when no huge page is free, which stalled big loads by 250 ms.
    if (usable <= kCollapseUpTo) ::madvise(reinterpret_cast<void*>(first), kHuge, kMadvCollapse);
    // Not populated: it faults once per 2 MiB, and the loaders that fill big arrays on both cores
    // fault (and zero) them on both cores; populating here did it on one (10 M points: 2x slower).
  } else {
    advise_huge_pages(p, capacity_bytes);
    populate_pages(p, used_bytes);
  }
}

size_t huge_page_capacity(size_t n, size_t element_bytes) {
  constexpr size_t kChunkOverhead = 32, kFrom = size_t{1} << 20;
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
