// A POSIX serial port in raw 8N1 mode with any baud rate the adapter takes (termios2 / BOTHER, or
// the B* constants), read with timeouts. Works the same on a pseudo-terminal, where the rate is only
// recorded (a pty does not pace bytes) and exotic ioctls are skipped. Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "fog/core/result.hpp"
#include "fog/core/time.hpp"

namespace fog::touch {

class SerialPort {
 public:
  // Opens `path` read/write, non-blocking, raw 8N1, at `baud`. The error names the path.
  static Result<std::unique_ptr<SerialPort>> open(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Changes the rate (after the output drained). On a pty a rate the kernel refuses is only noted.
  Status set_baud(int baud);
  int baud() const;
  bool is_pty() const;
  const std::string& path() const;
  // Reads what is there, waiting up to `timeout` for the first byte. 0 bytes = timeout.
  // Hang-up / unplug / I/O errors come back as an error.
  Result<size_t> read(uint8_t* buffer, size_t capacity, Duration timeout);
  // Writes everything (waiting as the output buffer drains, up to `timeout`).
  Status write(const uint8_t* bytes, size_t n, Duration timeout = std::chrono::seconds(2));
  // Discards received bytes not yet read.
  void flush_input();

 private:
  struct Impl;
  explicit SerialPort(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fog::touch
