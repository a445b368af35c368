// libFuzzer target: the pcd parser must never crash, hang or leak on any input.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fog/scenes/loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  fog::scenes::LoadOptions options;
  options.load_textures = false;
  auto result = fog::scenes::parse_pcd(bytes, "fuzz.pcd", options);
  (void)result;
  return 0;
}
