// Big arrays (vertex arrays, LOD work arrays) sized before they are filled, in whole transparent
// huge pages where the system allows it. On a VM a first touch of a fresh 4 KiB page costs
// microseconds (this machine: a fresh 4 MiB array fills in 11 ms in 4 KiB pages, 0.3 ms in 2 MiB
// pages), which dominates loading a model. Everything here is advice: on another kernel or
// allocator the arrays are the same, only slower to touch. Thread-safe (no shared state).
#pragma once

#include <cstddef>
#include <vector>

namespace fog {

// Asks for transparent huge pages over the 2 MiB pages wholly inside [p, p + bytes).
void advise_huge_pages(void* p, size_t bytes);

// What reserve_big does to a fresh array of `capacity_bytes` at `p` that the caller fills up to
// `used_bytes`: when it is a mapping of its own in whole 2 MiB pages (huge_page_capacity), all of
// it advised for huge pages and the first collapsed into one (MADV_COLLAPSE, Linux 6.1; the heap
// touched it before the advice); otherwise (the heap served it from its arena) only the 2 MiB
// pages inside it, and populate_pages over the used bytes.
void prepare_big_array(void* p, size_t capacity_bytes, size_t used_bytes);

// Faults in the whole pages of [p, p + bytes) for writing in one system call
// (MADV_POPULATE_WRITE, Linux 5.14) instead of one fault per page on first touch: on this VM
// that is 10x faster for a 5 MB array (1.6 ms against 17 ms). Only for memory the caller is
// about to write in full. A kernel without it leaves the pages to fault as before.
void populate_pages(void* p, size_t bytes);

// The capacity to reserve for `n` elements of `element_bytes` so that the heap maps whole 2 MiB
// pages: from 1 MiB up, the request is rounded up to whole 2 MiB pages less glibc's 32 bytes of
// chunk overhead (its mmap'd chunk is then exactly those pages, and Linux >= 6.7 places such a
// mapping on a 2 MiB boundary), so every byte of the array can be a transparent huge page. At most
// 2 MiB of slack per array; elsewhere (another allocator or kernel) only that slack.
size_t huge_page_capacity(size_t n, size_t element_bytes);

// Reserves room for `n` elements that the caller fills, advised for huge pages and faulted in
// before it is first touched.
template <class T>
void reserve_big(std::vector<T>& v, size_t n) {
  if (n > v.capacity()) {
    v.reserve(huge_page_capacity(n, sizeof(T)));
    prepare_big_array(v.data(), v.capacity() * sizeof(T), n * sizeof(T));
  }
}

// Resizes `v` to `n` elements, the new storage advised for huge pages and faulted in before it
// is first touched.
template <class T>
void resize_big(std::vector<T>& v, size_t n) {
  reserve_big(v, n);
  v.resize(n);
}

}  // namespace fog
