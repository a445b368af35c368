// libFuzzer: the tracker calibration file parser on arbitrary text.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fog/tracking/tracker_calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  (void)fog::tracking::parse_tracker_calibration(text, "fuzz.json");
  return 0;
}
