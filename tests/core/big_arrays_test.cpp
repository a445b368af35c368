// fog/core/big_arrays.hpp: the huge-page sizing is advice only, so what is tested is that arrays
// behave as the std::vector calls they stand for (contents, sizes, bounded slack), including
// arrays the heap serves from its arena once earlier frees raised glibc's mmap threshold.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "fog/core/big_arrays.hpp"

namespace fog {
namespace {

constexpr size_t kHuge = size_t{2} << 20;

TEST(BigArrays, CapacityIsWholeHugePagesLessTheHeapsHeaderFromOneMebibyte) {
  EXPECT_EQ(huge_page_capacity(1000, 4), 1000u);  // small: as asked
  EXPECT_EQ(huge_page_capacity((1 << 20) / 4 - 1, 4), (1u << 20) / 4 - 1);
  const size_t n = 3'690'000 / 4;  // a 3.7 MB array
  const size_t cap = huge_page_capacity(n, 4);
  EXPECT_EQ(cap * 4 + 32, 2 * kHuge);
  EXPECT_EQ(huge_page_capacity(cap, 4), cap);  // already whole pages
  for (size_t n : {size_t{1} << 20, kHuge / 12, kHuge / 12 + 1, size_t{12'500'000}}) {
    const size_t c = huge_page_capacity(n, 12);
    const size_t mapped = (c * 12 + 32 + kHuge - 1) / kHuge * kHuge;
    EXPECT_GE(c, n);
    EXPECT_LE((c - n) * 12, kHuge);          // at most one huge page of slack
    EXPECT_LT(mapped - (c * 12 + 32), 12u);  // the chunk ends within one element of a huge page
  }
  EXPECT_EQ(huge_page_capacity(SIZE_MAX / 2, 4), SIZE_MAX / 2);  // no overflow: as asked
  EXPECT_EQ(huge_page_capacity(10, 0), 10u);
}

TEST(BigArrays, ResizeBigIsAResizeWhateverTheHeapServes) {
  // Freeing a big mmap'd block raises glibc's mmap threshold, so the next arrays of that size come
  // from the arena: both kinds must come out the same.
  for (int round = 0; round < 3; ++round) {
    std::vector<float> v{1.f, 2.f, 3.f};
    resize_big(v, 5'000'000);
    ASSERT_EQ(v.size(), 5'000'000u);
    EXPECT_EQ(v[0], 1.f);
    EXPECT_EQ(v[2], 3.f);
    EXPECT_EQ(v[3], 0.f);
    EXPECT_EQ(v.back(), 0.f);
    EXPECT_LE(v.capacity() - v.size(), kHuge / sizeof(float));
    for (size_t i = 0; i < v.size(); i += 4096) v[i] = float(i);
    EXPECT_EQ(v[4096], 4096.f);
    std::vector<uint8_t> small;
    reserve_big(small, 100);
    EXPECT_GE(small.capacity(), 100u);
    EXPECT_TRUE(small.empty());
  }
}

}  // namespace
}  // namespace fog
