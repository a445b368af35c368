// libFuzzer: the VRPN stream parser (cookie, framing, descriptions) and Pos_Quat decoder, fed in
// chunks whose sizes come from the input itself.
#include <cstddef>
#include <cstdint>

#include "fog/tracking/vrpn.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fog::tracking::VrpnStreamParser parser;
  size_t pos = 0;
  while (pos < size) {
    size_t chunk = 1 + data[pos] % 97;
    size_t n = std::min(chunk, size - pos);
    if (!parser.feed({data + pos, n})) break;
    while (auto m = parser.next()) (void)fog::tracking::decode_vrpn_pos_quat(m->payload);
    pos += n;
  }
  return 0;
}
