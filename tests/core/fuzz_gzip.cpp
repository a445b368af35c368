// libFuzzer: the gzip reader of recorded logs on arbitrary bytes, with a small output limit: any
// stream either inflates within the limit or fails with a message, never crashes or runs past it.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fog/core/file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  constexpr size_t kLimit = size_t(1) << 20;
  auto out = fog::gunzip(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.gz", kLimit);
  if (out && out->size() > kLimit) __builtin_trap();
  if (!out && out.error().message.rfind("fuzz.gz: ", 0) != 0) __builtin_trap();
  return 0;
}
