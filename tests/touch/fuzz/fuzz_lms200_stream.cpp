// libFuzzer: the LMS200 byte-stream parser on arbitrary bytes, fed in pieces of varying size and
// with stalls (the inter-byte timeout), both directions; every telegram it accepts must carry a
// valid CRC when re-encoded, and the measured-value / status decoders must take its data safely.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fog/touch/lms200_protocol.hpp"

using namespace fog::touch::lms200;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool replies = data[0] & 1;
  StreamParser parser(replies);
  fog::Time t{};
  StreamParser::Handlers handlers;
  handlers.on_telegram = [&](const Telegram& tg, fog::Time) {
    const auto bytes = encode(tg);
    if (bytes.size() < 6 || crc16(bytes.data(), bytes.size() - 2) !=
                                static_cast<uint16_t>(bytes[bytes.size() - 2] | (bytes[bytes.size() - 1] << 8)))
      __builtin_trap();
    if (tg.command == 0xB0) {
      (void)decode_values(tg.data, false);
      (void)decode_values(tg.data, true);
    }
    if (tg.command == 0xB1) (void)decode_status(tg.data);
    if (tg.command == 0x3B) (void)decode_variant_request(tg.data);
  };
  handlers.on_ack = [](bool, fog::Time) {};
  size_t i = 1;
  while (i < size) {
    // Piece length and an optional stall come from the input itself.
    const size_t piece = 1 + data[i] % 64;
    const bool stall = data[i] & 0x80;
    ++i;
    const size_t n = std::min(piece, size - i);
    if (stall) t += std::chrono::milliseconds(100);
    t += std::chrono::microseconds(20);
    parser.feed(data + i, n, t, handlers);
    i += n;
  }
  if (parser.pending() > 1024 * 1024) __builtin_trap();
  return 0;
}
