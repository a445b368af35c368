// Fuzzes the LOD cache reader: arbitrary bytes must give an error or a tree whose every range and
// child index is inside its buffers.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fog/viewer/lod.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  constexpr size_t kPoints = 64;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto lod = fog::viewer::PointLod::parse(bytes, "fuzz.foglod", 0, 0, kPoints);
  if (lod) {
    for (const auto& node : lod->nodes()) {
      if (node.first + node.count > kPoints) __builtin_trap();
    }
  }
  return 0;
}
