// libFuzzer: texture decoding (PNG/JPEG through stb_image) on arbitrary bytes: the declared size is
// checked against the limits before decoding, so no input allocates past kMaxTextureBytes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fog/scenes/loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto t = fog::scenes::decode_texture(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.png");
  if (t) {
    if (t->width > fog::scenes::kMaxTextureSidePx || t->height > fog::scenes::kMaxTextureSidePx) __builtin_trap();
    if (t->rgba.size() != size_t(t->width) * size_t(t->height) * 4) __builtin_trap();
  }
  return 0;
}
