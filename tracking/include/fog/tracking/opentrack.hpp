// opentrack's "UDP over network" output: each datagram is exactly 48 bytes, six little-endian
// IEEE doubles x, y, z (centimetres), yaw, pitch, roll (degrees). The listener binds to loopback
// unless configured otherwise; the sender is the emulator used by tests and the demo.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "fog/core/result.hpp"
#include "fog/tracking/head_source.hpp"

namespace fog::tracking {

inline constexpr int kOpentrackDefaultPort = 4242;
inline constexpr size_t kOpentrackDatagramBytes = 48;
inline constexpr double kOpentrackMaxPositionCm = 1000;  // 10 m: beyond any exhibit
inline constexpr double kOpentrackMaxAngleDeg = 360;

struct OpentrackPose {
  double x_cm = 0, y_cm = 0, z_cm = 0;
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
};

// Why a datagram was refused: "size", "not-finite", "out-of-range". Counted under that name.
struct DecodeFailure {
  std::string reason;
  std::string detail;
};

// Decodes and validates one datagram (pure; safe on any bytes).
std::optional<OpentrackPose> decode_opentrack(std::span<const uint8_t> datagram, DecodeFailure* why = nullptr);
std::array<uint8_t, kOpentrackDatagramBytes> encode_opentrack(const OpentrackPose& pose);
// Position in metres and orientation (yaw about +y, pitch about +x, roll about +z, applied
// roll, then pitch, then yaw) of a decoded pose, as a head sample in opentrack's frame.
HeadSample opentrack_to_sample(const OpentrackPose& pose, Time stamp);

// Listens on host:port (port 0: an ephemeral port, see bound_port()).
std::unique_ptr<HeadSource> make_opentrack_source(std::string host = "127.0.0.1", int port = kOpentrackDefaultPort);
// The port an opentrack source is bound to once started (0 before, or for other sources).
int opentrack_bound_port(const HeadSource& source);

// Emulated opentrack: sends datagrams to host:port from an ephemeral local port. Thread-compatible.
class OpentrackSender {
 public:
  static Result<std::unique_ptr<OpentrackSender>> open(const std::string& host, int port);
  ~OpentrackSender();
  Status send(const OpentrackPose& pose);
  Status send_raw(std::span<const uint8_t> bytes);  // for malformed-packet tests

 private:
  OpentrackSender() = default;
  int fd_ = -1;
};

}  // namespace fog::tracking
