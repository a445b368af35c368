// libFuzzer: the CARMEN log reader on arbitrary text (malformed lines must be skipped or refused
// with a message, never crash), and range lookups on whatever it accepts.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fog/core/carmen.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> skipped;
  auto log = fog::parse_carmen_log(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.log", &skipped);
  if (log) {
    for (const auto& scan : *log) {
      if (scan.range_m.empty()) __builtin_trap();
      (void)fog::carmen_range_at(scan, 0.0);
      (void)fog::carmen_range_at(scan, -1.0);
    }
  }
  return 0;
}
