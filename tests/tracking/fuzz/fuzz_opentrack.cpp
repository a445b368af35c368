// libFuzzer: the opentrack datagram decoder on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "fog/tracking/opentrack.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fog::tracking::DecodeFailure why;
  if (auto pose = fog::tracking::decode_opentrack({data, size}, &why)) {
    auto s = fog::tracking::opentrack_to_sample(*pose, fog::Time{});
    if (!s.position_m.allFinite()) __builtin_trap();
  }
  return 0;
}
