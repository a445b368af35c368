// libFuzzer target: the frame-state decoder on arbitrary bytes (what a corrupted or hostile
// broadcast would hand a rank); a decoded state must encode back to the same bytes.
#include <cstdint>
#include <cstdlib>
#include <span>

#include "fog/cluster/frame_state.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto state = fog::cluster::decode_frame_state(std::span<const uint8_t>(data, size));
  if (state.ok()) {
    auto again = fog::cluster::encode_frame_state(*state);
    if (!again.ok() || again->size() != size || !std::equal(again->begin(), again->end(), data)) std::abort();
  }
  return 0;
}
