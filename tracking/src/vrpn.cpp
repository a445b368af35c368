#include "fog/tracking/vrpn.hpp"

#include <fcntl.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "socket_util.hpp"
#include "source_base.hpp"

namespace fog::tracking {
namespace {

constexpr int32_t kSenderDescription = -1;
constexpr int32_t kTypeDescription = -2;
constexpr size_t kAlign = 8;
constexpr size_t kMaxNameBytes = 100;  // VRPN's cName is 100 chars
constexpr size_t kPosQuatBytes = 8 + 7 * 8;
constexpr double kPollIntervalS = 0.1;
// Only the part up to the last '.' (the major version) must match, as VRPN itself checks.
constexpr size_t kMagicMajorBytes = 14;  // "vrpn: ver. 07."
constexpr double kQuatNormTolerance = 0.1;

size_t pad8(size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

uint32_t read_be32(const uint8_t* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}
void write_be32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 3; i >= 0; --i) out.push_back(uint8_t(v >> (8 * i)));
}
double read_be_double(const uint8_t* p) {
  uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits = (bits << 8) | p[i];
  return std::bit_cast<double>(bits);
}
void write_be_double(std::vector<uint8_t>& out, double v) {
  uint64_t bits = std::bit_cast<uint64_t>(v);
  for (int i = 7; i >= 0; --i) out.push_back(uint8_t(bits >> (8 * i)));
}

Status send_all(int fd, std::span<const uint8_t> bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd p{fd, POLLOUT, 0};
        ::poll(&p, 1, 100);
        continue;
      }
      return Error("send: " + detail::errno_text());
    }
    sent += size_t(n);
  }
  return Status::Ok();
}

std::optional<std::string> decode_name(const VrpnMessage& m) {
  if (m.payload.size() < 4) return std::nullopt;
  uint32_t n = read_be32(m.payload.data());
  if (n == 0 || n > kMaxNameBytes || n > m.payload.size() - 4) return std::nullopt;
  std::string name(reinterpret_cast<const char*>(m.payload.data() + 4), n);
  // The count includes the NUL; tolerate senders that leave it out.
  if (auto z = name.find('\0'); z != std::string::npos) name.resize(z);
  return name;
}

}  // namespace

// ---- stream parser ----------------------------------------------------------------------------

Status VrpnStreamParser::feed(std::span<const uint8_t> bytes) {
  if (broken_) return *broken_;
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  Status st = parse();
  if (!st) {
    broken_ = st.error();
    buf_.clear();
    buf_.shrink_to_fit();
    pos_ = 0;
  }
  // Drop consumed bytes now and then, so the buffer does not grow without bound.
  if (pos_ > 4096 && pos_ * 2 > buf_.size()) {
    buf_.erase(buf_.begin(), buf_.begin() + std::ptrdiff_t(pos_));
    pos_ = 0;
  }
  return st;
}

Status VrpnStreamParser::parse() {
  if (!cookie_done_) {
    if (buf_.size() - pos_ < kVrpnCookieBytes) return Status::Ok();
    if (std::memcmp(buf_.data() + pos_, kVrpnMagic, kMagicMajorBytes) != 0) {
      std::string got;
      for (size_t i = 0; i < kVrpnCookieBytes && buf_[pos_ + i] != 0; ++i) {
        char c = char(buf_[pos_ + i]);
        got += (c >= 32 && c < 127) ? c : '?';
      }
      // "vrpn: ver. " then another major: a VRPN peer of an incompatible version, not garbage.
      constexpr size_t kPrefixBytes = 11;  // "vrpn: ver. "
      if (std::memcmp(buf_.data() + pos_, kVrpnMagic, kPrefixBytes) == 0) {
        broken_reason_ = "version-mismatch";
        return Error("VRPN: the server speaks \"" + got + "\", this client \"" + kVrpnMagic +
                     "\" (the major versions must match)");
      }
      broken_reason_ = "bad-cookie";
      return Error("VRPN: bad cookie \"" + got + "\" at byte 0 (expected \"" + kVrpnMagic + "\"; not a VRPN server?)");
    }
    pos_ += kVrpnCookieBytes;
    cookie_done_ = true;
  }
  while (buf_.size() - pos_ >= kVrpnHeaderBytes) {
    const uint8_t* h = buf_.data() + pos_;
    uint32_t len = read_be32(h);
    if (len < kVrpnHeaderBytes || len > kVrpnMaxMessageBytes) {
      broken_reason_ = "framing";
      return Error("VRPN: impossible message length " + std::to_string(len) + " at stream byte " +
                   std::to_string(pos_));
    }
    size_t payload = len - kVrpnHeaderBytes;
    size_t total = kVrpnHeaderBytes + pad8(payload);
    if (buf_.size() - pos_ < total) break;
    VrpnMessage m;
    m.tv_sec = read_be32(h + 4);
    m.tv_usec = read_be32(h + 8);
    m.sender = int32_t(read_be32(h + 12));
    m.type = int32_t(read_be32(h + 16));
    m.payload.assign(h + kVrpnHeaderBytes, h + kVrpnHeaderBytes + payload);
    pos_ += total;
    if (m.type == kSenderDescription || m.type == kTypeDescription) {
      auto name = decode_name(m);
      if (!name) {
        broken_reason_ = "description";
        return Error("VRPN: malformed description message at stream byte " + std::to_string(pos_ - total));
      }
      auto& table = m.type == kSenderDescription ? senders_ : types_;
      if (table.size() >= kVrpnMaxDescriptions && !table.contains(m.sender)) {
        broken_reason_ = "too-many-descriptions";
        return Error("VRPN: more than " + std::to_string(kVrpnMaxDescriptions) + " " +
                     (m.type == kSenderDescription ? "sender" : "type") + " descriptions at stream byte " +
                     std::to_string(pos_ - total));
      }
      table[m.sender] = *name;
    }
    ready_.push_back(std::move(m));
  }
  return Status::Ok();
}

std::optional<VrpnMessage> VrpnStreamParser::next() {
  if (ready_pos_ >= ready_.size()) {
    ready_.clear();
    ready_pos_ = 0;
    return std::nullopt;
  }
  return std::move(ready_[ready_pos_++]);
}

// ---- encoders ---------------------------------------------------------------------------------

std::vector<uint8_t> encode_vrpn_cookie() {
  std::vector<uint8_t> out(kVrpnCookieBytes, 0);
  std::string c = std::string(kVrpnMagic) + "  0";  // two spaces, then the remote log mode (none)
  std::memcpy(out.data(), c.data(), c.size());
  return out;
}

std::vector<uint8_t> encode_vrpn_message(int32_t sender, int32_t type, std::span<const uint8_t> payload,
                                         uint32_t sequence) {
  std::vector<uint8_t> out;
  out.reserve(kVrpnHeaderBytes + pad8(payload.size()));
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  write_be32(out, uint32_t(kVrpnHeaderBytes + payload.size()));
  write_be32(out, uint32_t(ts.tv_sec));
  write_be32(out, uint32_t(ts.tv_nsec / 1000));
  write_be32(out, uint32_t(sender));
  write_be32(out, uint32_t(type));
  write_be32(out, sequence);
  out.insert(out.end(), payload.begin(), payload.end());
  out.resize(kVrpnHeaderBytes + pad8(payload.size()), 0);
  return out;
}

std::vector<uint8_t> encode_vrpn_description(int32_t description_type, int32_t id, const std::string& name) {
  std::vector<uint8_t> payload;
  write_be32(payload, uint32_t(name.size() + 1));
  payload.insert(payload.end(), name.begin(), name.end());
  payload.push_back(0);
  return encode_vrpn_message(id, description_type, payload);
}

std::vector<uint8_t> encode_vrpn_pos_quat(const VrpnPosQuat& r) {
  std::vector<uint8_t> out;
  write_be32(out, uint32_t(r.sensor));
  write_be32(out, uint32_t(r.sensor));  // VRPN repeats the sensor to align the doubles
  for (double v : r.pos_m) write_be_double(out, v);
  for (double v : r.quat_xyzw) write_be_double(out, v);
  return out;
}

std::optional<VrpnPosQuat> decode_vrpn_pos_quat(std::span<const uint8_t> p, std::string* why) {
  auto fail = [&](const char* reason) -> std::optional<VrpnPosQuat> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (p.size() != kPosQuatBytes) return fail("size");
  VrpnPosQuat r;
  r.sensor = int32_t(read_be32(p.data()));
  for (int i = 0; i < 3; ++i) r.pos_m[i] = read_be_double(p.data() + 8 + 8 * i);
  for (int i = 0; i < 4; ++i) r.quat_xyzw[i] = read_be_double(p.data() + 32 + 8 * i);
  double n2 = 0;
  for (double v : r.pos_m) {
    if (!std::isfinite(v)) return fail("not-finite");
    if (std::fabs(v) > kVrpnMaxPositionM) return fail("out-of-range");
  }
  for (double v : r.quat_xyzw) {
    if (!std::isfinite(v)) return fail("not-finite");
    n2 += v * v;
  }
  double n = std::sqrt(n2);
  if (std::fabs(n - 1) > kQuatNormTolerance) return fail("out-of-range");
  for (double& v : r.quat_xyzw) v /= n;
  return r;
}

// ---- client source ----------------------------------------------------------------------------

double vrpn_idle_timeout_s(const VrpnClientOptions& o) {
  constexpr double kMinIdleTimeoutS = 2.0;
  constexpr double kIdlePeriods = 20;
  if (o.idle_timeout_s > 0) return o.idle_timeout_s;
  const double periods = o.expected_rate_hz > 0 ? kIdlePeriods / o.expected_rate_hz : 0;
  return std::max(kMinIdleTimeoutS, periods);
}

namespace {

constexpr int kKeepaliveIntervalS = 1;
constexpr int kKeepaliveProbes = 3;

class VrpnSource final : public detail::SourceBase {
 public:
  explicit VrpnSource(VrpnClientOptions o) : o_(std::move(o)) {}
  ~VrpnSource() override { stop(); }

  Status start(SampleCallback cb) override {
    auto addr = detail::resolve_ipv4(o_.host, o_.port);
    if (!addr) return addr.error().with_context("VRPN client");
    addr_ = *addr;
    return launch(std::move(cb));
  }
  std::string describe() const override {
    std::string which;
    if (!o_.sensors.empty()) {
      which = o_.sensors.size() == 1 ? " sensor " : " sensors ";
      for (size_t i = 0; i < o_.sensors.size(); ++i) which += (i ? "," : "") + std::to_string(o_.sensors[i]);
    } else {
      which = o_.sensor >= 0 ? " sensor " + std::to_string(o_.sensor) : " every sensor";
    }
    return "VRPN " + o_.tracker + "@" + o_.host + ":" + std::to_string(o_.port) + which;
  }

 private:
  // Non-blocking connect bounded by connect_timeout_s (a dead host must not hang stop()).
  int connect_once() {
    int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) return -1;
    int r = ::connect(fd, reinterpret_cast<sockaddr*>(&addr_), sizeof addr_);
    if (r != 0 && errno != EINPROGRESS) {
      ::close(fd);
      return -1;
    }
    if (r != 0) {
      pollfd p[2] = {{fd, POLLOUT, 0}, {wake_fd(), POLLIN, 0}};
      int n = ::poll(p, 2, int(o_.connect_timeout_s * 1000));
      int err = 0;
      socklen_t len = sizeof err;
      if (n <= 0 || p[1].revents || getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0 || err != 0) {
        ::close(fd);
        return -1;
      }
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    // Keepalive notices a host that vanished without closing (half-open) even when the idle timer
    // is set long; the kernel then fails recv() with ETIMEDOUT.
    int idle_s = std::max(1, int(std::ceil(vrpn_idle_timeout_s(o_))));
    int interval_s = kKeepaliveIntervalS, probes = kKeepaliveProbes;
    setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &one, sizeof one);
    setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle_s, sizeof idle_s);
    setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &interval_s, sizeof interval_s);
    setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &probes, sizeof probes);
    return fd;
  }

  void run() override {
    while (!stop_requested()) {
      int fd = connect_once();
      if (fd < 0) {
        sleep_for(o_.reconnect_interval_s);
        continue;
      }
      session(fd);
      ::close(fd);
      counter_.set_connected(false);
      if (!stop_requested()) sleep_for(o_.reconnect_interval_s);
    }
  }

  void session(int fd) {
    // Our side of the handshake: cookie, then the names we use (as a VRPN remote would).
    std::vector<uint8_t> hello = encode_vrpn_cookie();
    auto add = [&](std::vector<uint8_t> m) { hello.insert(hello.end(), m.begin(), m.end()); };
    add(encode_vrpn_description(kSenderDescription, 0, o_.tracker));
    add(encode_vrpn_description(kTypeDescription, 0, kVrpnPosQuatType));
    if (!send_all(fd, hello)) return;
    VrpnStreamParser parser;
    uint8_t buf[4096];
    const double idle_timeout_s = vrpn_idle_timeout_s(o_);
    Time last_data = now();
    while (!stop_requested()) {
      int r = detail::wait_readable(fd, wake_fd(), kPollIntervalS);
      if (r < 0) return;
      if (r == 0) {
        if (stop_requested()) return;
        const double silent_s = to_seconds(now() - last_data);
        if (silent_s >= idle_timeout_s) {
          counter_.dropped("idle-timeout",
                           fmt::format("no data from {}:{} for {:.1f} s (the idle timeout); reconnecting", o_.host,
                                       o_.port, silent_s));
          return;
        }
        continue;
      }
      ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n == 0) {
        counter_.dropped("closed", "the server closed the connection");
        return;
      }
      if (n < 0) {
        if (errno == EAGAIN || errno == EINTR) continue;
        counter_.dropped("error", "recv: " + detail::errno_text());
        return;
      }
      Time stamp = now();
      last_data = stamp;
      if (!parser.feed({buf, size_t(n)})) {
        // A broken stream is both a rejected input (counted by what broke it) and a dropped link.
        const std::string why = parser.feed({}).error().message;
        counter_.reject(parser.broken_reason(), why);
        counter_.dropped(parser.broken_reason(), why);
        return;
      }
      if (parser.cookie_received()) counter_.set_connected(true);
      while (auto m = parser.next()) {
        if (m->type < 0) continue;  // system messages: descriptions (kept by the parser), UDP, log
        auto type = parser.types().find(m->type);
        auto sender = parser.senders().find(m->sender);
        if (type == parser.types().end() || sender == parser.senders().end()) {
          counter_.reject("undescribed");
          continue;
        }
        if (type->second != kVrpnPosQuatType || sender->second != o_.tracker) continue;
        std::string why;
        auto report = decode_vrpn_pos_quat(m->payload, &why);
        if (!report) {
          counter_.reject(why);
          continue;
        }
        if (!o_.sensors.empty() ? std::find(o_.sensors.begin(), o_.sensors.end(), report->sensor) == o_.sensors.end()
                                : o_.sensor >= 0 && report->sensor != o_.sensor)
          continue;
        HeadSample s;
        s.target = report->sensor;
        s.stamp = stamp;
        s.position_m = Vec3(report->pos_m[0], report->pos_m[1], report->pos_m[2]);
        s.orientation =
            Eigen::Quaterniond(report->quat_xyzw[3], report->quat_xyzw[0], report->quat_xyzw[1], report->quat_xyzw[2]);
        s.confidence = 1.0;
        s.side = side_of_z(s.position_m.z());
        deliver(s);
      }
    }
  }

  VrpnClientOptions o_;
  sockaddr_in addr_{};
};

}  // namespace

std::unique_ptr<HeadSource> make_vrpn_source(VrpnClientOptions options) {
  return std::make_unique<VrpnSource>(std::move(options));
}

// ---- test server ------------------------------------------------------------------------------

struct VrpnTestServer::Impl {
  std::string tracker;
  int listen_fd = -1;
  int port = 0;
  int wake[2] = {-1, -1};
  std::thread thread;
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<int> clients;  // completed the cookie exchange
  int handshakes = 0;
  std::atomic<uint32_t> sequence{0};

  void accept_loop() {
    while (true) {
      pollfd p[2] = {{listen_fd, POLLIN, 0}, {wake[0], POLLIN, 0}};
      if (::poll(p, 2, -1) < 0 && errno != EINTR) return;
      if (p[1].revents) return;
      if (!(p[0].revents & POLLIN)) continue;
      int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) continue;
      int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      // Server side of the handshake: our cookie and descriptions, then the client's cookie.
      std::vector<uint8_t> hello = encode_vrpn_cookie();
      auto add = [&](std::vector<uint8_t> m) { hello.insert(hello.end(), m.begin(), m.end()); };
      add(encode_vrpn_description(kSenderDescription, 0, tracker));
      add(encode_vrpn_description(kTypeDescription, 0, kVrpnPosQuatType));
      if (!send_all(fd, hello)) {
        ::close(fd);
        continue;
      }
      uint8_t cookie[kVrpnCookieBytes];
      size_t got = 0;
      while (got < sizeof cookie) {
        pollfd q[2] = {{fd, POLLIN, 0}, {wake[0], POLLIN, 0}};
        if (::poll(q, 2, 5000) <= 0 || q[1].revents) break;
        ssize_t n = ::recv(fd, cookie + got, sizeof cookie - got, 0);
        if (n <= 0) break;
        got += size_t(n);
      }
      if (got != sizeof cookie || std::memcmp(cookie, kVrpnMagic, kMagicMajorBytes) != 0) {
        ::close(fd);
        continue;
      }
      // The client's descriptions that follow are not needed by this server: drained on send.
      std::lock_guard lock(mutex);
      clients.push_back(fd);
      ++handshakes;
      cv.notify_all();
    }
  }

  Status send_to_all(std::span<const uint8_t> bytes) {
    std::lock_guard lock(mutex);
    Status result;
    for (int fd : clients) {
      // Discard what the client sent (its descriptions), so its socket buffer never fills.
      uint8_t sink[1024];
      while (::recv(fd, sink, sizeof sink, MSG_DONTWAIT) > 0) {
      }
      if (auto st = send_all(fd, bytes); !st) result = st;
    }
    return result;
  }
};

VrpnTestServer::VrpnTestServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<VrpnTestServer>> VrpnTestServer::start(const std::string& tracker, int port) {
  auto impl = std::make_unique<Impl>();
  impl->tracker = tracker;
  auto addr = detail::resolve_ipv4("127.0.0.1", port);
  if (!addr) return addr.error();
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error("VRPN test server: socket(): " + detail::errno_text());
  int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&*addr), sizeof(sockaddr_in)) != 0 || ::listen(fd, 4) != 0) {
    std::string e = detail::errno_text();
    ::close(fd);
    return Error("VRPN test server: cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + e);
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  impl->listen_fd = fd;
  impl->port = ntohs(bound.sin_port);
  if (::pipe2(impl->wake, O_CLOEXEC) != 0) {
    ::close(fd);
    return Error("VRPN test server: pipe(): " + detail::errno_text());
  }
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->accept_loop(); });
  return std::unique_ptr<VrpnTestServer>(new VrpnTestServer(std::move(impl)));
}

VrpnTestServer::~VrpnTestServer() {
  char c = 1;
  [[maybe_unused]] auto n = ::write(impl_->wake[1], &c, 1);
  if (impl_->thread.joinable()) impl_->thread.join();
  drop_clients();
  ::close(impl_->listen_fd);
  ::close(impl_->wake[0]);
  ::close(impl_->wake[1]);
}

int VrpnTestServer::port() const { return impl_->port; }

bool VrpnTestServer::wait_for_clients(int count, double timeout_s) {
  std::unique_lock lock(impl_->mutex);
  return impl_->cv.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return impl_->handshakes >= count; });
}

Status VrpnTestServer::send_pose(const VrpnPosQuat& report) {
  auto payload = encode_vrpn_pos_quat(report);
  auto msg = encode_vrpn_message(0, 0, payload, impl_->sequence++);
  return impl_->send_to_all(msg);
}

Status VrpnTestServer::send_raw(std::span<const uint8_t> bytes) { return impl_->send_to_all(bytes); }

void VrpnTestServer::drop_clients() {
  std::lock_guard lock(impl_->mutex);
  for (int fd : impl_->clients) ::close(fd);
  impl_->clients.clear();
}

}  // namespace fog::tracking
