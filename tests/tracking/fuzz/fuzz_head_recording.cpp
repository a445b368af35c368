// libFuzzer: the head recording parser on arbitrary text.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fog/tracking/simulated.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  (void)fog::tracking::parse_head_recording(text, "fuzz.jsonl");
  return 0;
}
