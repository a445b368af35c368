// TUIO 1.1 output: the live touches of each scan as one OSC bundle of /tuio/2Dcur messages
// (source, alive, set s x y X Y m, fseq), split into several bundles when one would exceed the
// packet limit; sent over UDP (default 127.0.0.1:3333) or, optionally, TCP with a 4-byte big-endian
// length before each bundle (this side listens; TUIO clients connect).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/touch/pipeline.hpp"

namespace fog::touch {

struct TuioOptions {
  bool enabled = true;
  std::string host = "127.0.0.1";  // UDP: where to send; TCP: the address to listen on
  int port = 3333;
  bool tcp = false;
  // Largest bundle: fits an Ethernet frame without IP fragmentation (1500 - IP and UDP headers).
  size_t max_packet_bytes = 1472;
  std::string source = "fogscreen";  // the source message's name ("name@host" is built from it)
};

// The bundles of one frame; each at most max_packet_bytes unless a single set message with the
// alive list already exceeds it. Every bundle repeats source, the full alive list and fseq (the
// TUIO 1.1 rule for split frames). Thread-safe (pure).
std::vector<std::string> encode_tuio_frame(const std::vector<TouchPoint>& touches, int32_t fseq,
                                           const std::string& source, size_t max_packet_bytes);

struct TuioStats {
  uint64_t frames = 0;
  uint64_t packets = 0;
  uint64_t bytes = 0;
  uint64_t send_errors = 0;  // UDP: nobody listening is not an error and is not counted
  size_t tcp_clients = 0;
};

// Sends frames. Not thread-safe (one thread sends); non-blocking: a slow TCP client is dropped.
class TuioSender {
 public:
  // Resolves the host and opens the socket (UDP) or listens (TCP); the error names host:port.
  static Result<std::unique_ptr<TuioSender>> create(const TuioOptions& options);
  ~TuioSender();
  TuioSender(const TuioSender&) = delete;
  TuioSender& operator=(const TuioSender&) = delete;

  // One frame (fseq counts frames from 1).
  void send(const std::vector<TouchPoint>& touches);
  TuioStats stats() const;
  // The TCP port actually listened on (useful with port 0); the UDP port sent to.
  int port() const;

 private:
  struct Impl;
  explicit TuioSender(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fog::touch
