// libFuzzer target: the gltf parser must never crash, hang or leak on any input.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fog/scenes/loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  fog::scenes::LoadOptions options;
  options.load_textures = false;
  auto result =
      fog::scenes::parse_gltf(bytes, "fuzz.gltf", "/nonexistent", size > 4 && bytes.substr(0, 4) == "glTF", options);
  (void)result;
  return 0;
}
