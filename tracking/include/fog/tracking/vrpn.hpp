// A small client of the VRPN wire protocol (TCP only) for VRPN tracker servers, and a test server
// that speaks the same bytes. On the wire (all integers and doubles big-endian):
//   both sides first send a 24-byte cookie "vrpn: ver. 07.35  0" (NUL padded); majors must match;
//   then messages: a 24-byte header {uint32 length (header + payload, unpadded), uint32 tv_sec,
//   uint32 tv_usec, int32 sender, int32 type, uint32 sequence}, the payload, zero padding to 8.
//   type -1 / -2 describe a sender / message type: the header's sender field is the id being
//   named, the payload {uint32 n, n bytes of name incl. NUL}. "vrpn_Tracker Pos_Quat" payloads
//   are {int32 sensor, int32 pad, float64 pos[3] (m), float64 quat[4] (x, y, z, w)}.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/tracking/head_source.hpp"

namespace fog::tracking {

inline constexpr int kVrpnDefaultPort = 3883;
inline constexpr size_t kVrpnCookieBytes = 24;
inline constexpr size_t kVrpnHeaderBytes = 24;
inline constexpr size_t kVrpnMaxMessageBytes = 64000;  // VRPN's own TCP buffer size
inline constexpr const char* kVrpnMagic = "vrpn: ver. 07.35";
inline constexpr const char* kVrpnPosQuatType = "vrpn_Tracker Pos_Quat";
inline constexpr double kVrpnMaxPositionM = 100;
// Most distinct ids a peer may describe, per table (senders, types). A real server names a few
// dozen; past this the stream is treated as hostile and dropped.
inline constexpr size_t kVrpnMaxDescriptions = 256;

struct VrpnMessage {
  int32_t sender = 0;
  int32_t type = 0;
  uint32_t tv_sec = 0, tv_usec = 0;
  std::vector<uint8_t> payload;  // unpadded
};

// Incremental parser of one direction of a VRPN TCP stream (cookie, then messages). Feed it
// bytes as they arrive; it yields complete messages and keeps the remote sender/type names.
// A framing error (bad cookie, other major version, impossible length, malformed or too many
// descriptions) is fatal for the stream: the connection must be dropped, since TCP framing cannot
// resynchronise. Memory is bounded: one message (kVrpnMaxMessageBytes) plus kVrpnMaxDescriptions
// names per table. Safe on any bytes (fuzzed).
class VrpnStreamParser {
 public:
  // Appends bytes; returns an error once the stream is broken (and for every later call).
  Status feed(std::span<const uint8_t> bytes);
  // Next complete message (descriptions included), or nullopt.
  std::optional<VrpnMessage> next();
  bool cookie_received() const { return cookie_done_; }
  // Once broken: a short reason for counters ("version-mismatch", "bad-cookie", "framing" (impossible length),
  // "description", "too-many-descriptions"); empty while the stream is fine.
  const std::string& broken_reason() const { return broken_reason_; }
  // Names announced by the peer through description messages.
  const std::map<int32_t, std::string>& senders() const { return senders_; }
  const std::map<int32_t, std::string>& types() const { return types_; }

 private:
  Status parse();
  std::vector<uint8_t> buf_;
  size_t pos_ = 0;
  bool cookie_done_ = false;
  std::optional<Error> broken_;
  std::string broken_reason_;
  std::vector<VrpnMessage> ready_;
  size_t ready_pos_ = 0;
  std::map<int32_t, std::string> senders_, types_;
};

struct VrpnPosQuat {
  int32_t sensor = 0;
  double pos_m[3] = {0, 0, 0};
  double quat_xyzw[4] = {0, 0, 0, 1};
};

// Decodes and validates a Pos_Quat payload ("size", "not-finite", "out-of-range" failures).
std::optional<VrpnPosQuat> decode_vrpn_pos_quat(std::span<const uint8_t> payload, std::string* why = nullptr);
std::vector<uint8_t> encode_vrpn_pos_quat(const VrpnPosQuat& report);
std::vector<uint8_t> encode_vrpn_cookie();
// A whole message (header, payload, padding).
std::vector<uint8_t> encode_vrpn_message(int32_t sender, int32_t type, std::span<const uint8_t> payload,
                                         uint32_t sequence = 0);
// A sender (-1) or type (-2) description message naming `id`.
std::vector<uint8_t> encode_vrpn_description(int32_t description_type, int32_t id, const std::string& name);

struct VrpnClientOptions {
  std::string host = "127.0.0.1";
  int port = kVrpnDefaultPort;
  std::string tracker = "Tracker0";
  int sensor = 0;                     // -1: any sensor (ignored when `sensors` is set)
  std::vector<int> sensors;           // several viewers: these sensors (each sample's target is its sensor)
  double reconnect_interval_s = 1.0;  // between connection attempts after a failure or drop
  double connect_timeout_s = 2.0;
  // A server that sends nothing for the idle timeout is taken as dead (silent, or half-open after
  // a cable pull or a crash without FIN): the client drops the connection and reconnects. 0 derives
  // it from the rate the tracker reports at: vrpn_idle_timeout_s(). TCP keepalive probes (first
  // after the same time, then every second, 3 unanswered end the connection) catch a dead host too.
  double expected_rate_hz = 60;
  double idle_timeout_s = 0;
};

// The idle timeout in use: idle_timeout_s when > 0, else 20 report periods and at least 2 s.
double vrpn_idle_timeout_s(const VrpnClientOptions& options);

// Connects (and reconnects) to a VRPN server, delivers the chosen sensors' Pos_Quat reports, each
// sample's target set to its sensor number.
// start() succeeds even when the server is not up yet; stats().connected tells. Rejected messages
// are counted per reason in stats().rejected_by_reason, dropped connections per reason in
// stats().dropped_by_reason ("idle-timeout", "closed", "version-mismatch", ...).
std::unique_ptr<HeadSource> make_vrpn_source(VrpnClientOptions options);

// Test/demo server: listens on 127.0.0.1:port (0 = ephemeral), accepts clients, exchanges
// cookies, announces `tracker` and the Pos_Quat type, then sends what it is told. Thread-safe.
class VrpnTestServer {
 public:
  static Result<std::unique_ptr<VrpnTestServer>> start(const std::string& tracker = "Tracker0", int port = 0);
  ~VrpnTestServer();
  int port() const;
  // Blocks until `count` clients have completed the cookie exchange, or the timeout; true if so.
  bool wait_for_clients(int count, double timeout_s);
  // Sends a Pos_Quat report to every connected client.
  Status send_pose(const VrpnPosQuat& report);
  // Sends raw bytes to every connected client (malformed-stream tests).
  Status send_raw(std::span<const uint8_t> bytes);
  // Closes every client connection (reconnect tests).
  void drop_clients();
  struct Impl;

 private:
  explicit VrpnTestServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fog::tracking
