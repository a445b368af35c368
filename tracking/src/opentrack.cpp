#include "fog/tracking/opentrack.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstring>

#include "fog/core/units.hpp"
#include "socket_util.hpp"
#include "source_base.hpp"

namespace fog::tracking {
namespace {

constexpr double kPollIntervalS = 0.1;  // how often the listener re-checks for stop()

double read_le_double(const uint8_t* p) {
  uint64_t bits = 0;
  for (int i = 7; i >= 0; --i) bits = (bits << 8) | p[i];
  return std::bit_cast<double>(bits);
}

void write_le_double(uint8_t* p, double v) {
  uint64_t bits = std::bit_cast<uint64_t>(v);
  for (int i = 0; i < 8; ++i) p[i] = uint8_t(bits >> (8 * i));
}

class OpentrackSource final : public detail::SourceBase {
 public:
  OpentrackSource(std::string host, int port) : host_(std::move(host)), port_(port) {}
  ~OpentrackSource() override {
    stop();
    if (fd_ >= 0) ::close(fd_);
  }

  Status start(SampleCallback cb) override {
    if (fd_ < 0) {
      auto addr = detail::resolve_ipv4(host_, port_);
      if (!addr) return addr.error().with_context("opentrack listener");
      int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
      if (fd < 0) return Error("opentrack listener: socket(): " + detail::errno_text());
      if (::bind(fd, reinterpret_cast<sockaddr*>(&*addr), sizeof(sockaddr_in)) != 0) {
        std::string e = detail::errno_text();
        ::close(fd);
        return Error("opentrack listener: cannot bind UDP " + host_ + ":" + std::to_string(port_) + ": " + e);
      }
      sockaddr_in bound{};
      socklen_t len = sizeof bound;
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
      bound_port_ = ntohs(bound.sin_port);
      fd_ = fd;
    }
    counter_.set_connected(true);
    return launch(std::move(cb));
  }

  std::string describe() const override {
    return "opentrack UDP " + host_ + ":" + std::to_string(bound_port_ ? bound_port_ : port_);
  }
  int bound_port() const { return bound_port_; }

 private:
  void run() override {
    // One byte more than a valid datagram, so an over-long one shows up as such.
    uint8_t buf[kOpentrackDatagramBytes + 1];
    while (!stop_requested()) {
      int r = detail::wait_readable(fd_, wake_fd(), kPollIntervalS);
      if (r <= 0) continue;
      // Drain everything queued; only the content of each datagram matters, the newest wins.
      while (true) {
        ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT | MSG_TRUNC);
        if (n < 0) break;
        Time stamp = now();
        size_t got = std::min(size_t(n), sizeof buf);
        DecodeFailure why;
        // MSG_TRUNC reports the real length, so over-long datagrams are refused by size.
        std::optional<OpentrackPose> pose;
        if (size_t(n) == kOpentrackDatagramBytes) {
          pose = decode_opentrack({buf, got}, &why);
        } else {
          why.reason = "size";
        }
        if (!pose) {
          counter_.reject(why.reason);
          continue;
        }
        deliver(opentrack_to_sample(*pose, stamp));
      }
    }
  }

  std::string host_;
  int port_;
  int bound_port_ = 0;
  int fd_ = -1;
};

}  // namespace

std::optional<OpentrackPose> decode_opentrack(std::span<const uint8_t> d, DecodeFailure* why) {
  auto fail = [&](const char* reason, std::string detail) -> std::optional<OpentrackPose> {
    if (why) *why = {reason, std::move(detail)};
    return std::nullopt;
  };
  if (d.size() != kOpentrackDatagramBytes) {
    return fail("size", "datagram of " + std::to_string(d.size()) + " bytes, expected 48");
  }
  double v[6];
  for (int i = 0; i < 6; ++i) {
    v[i] = read_le_double(d.data() + 8 * i);
    if (!std::isfinite(v[i])) return fail("not-finite", "value " + std::to_string(i) + " is not finite");
  }
  for (int i = 0; i < 3; ++i)
    if (std::fabs(v[i]) > kOpentrackMaxPositionCm)
      return fail("out-of-range", "position " + std::to_string(v[i]) + " cm beyond 10 m");
  for (int i = 3; i < 6; ++i)
    if (std::fabs(v[i]) > kOpentrackMaxAngleDeg)
      return fail("out-of-range", "angle " + std::to_string(v[i]) + " deg beyond 360");
  return OpentrackPose{v[0], v[1], v[2], v[3], v[4], v[5]};
}

std::array<uint8_t, kOpentrackDatagramBytes> encode_opentrack(const OpentrackPose& p) {
  std::array<uint8_t, kOpentrackDatagramBytes> out{};
  double v[6] = {p.x_cm, p.y_cm, p.z_cm, p.yaw_deg, p.pitch_deg, p.roll_deg};
  for (int i = 0; i < 6; ++i) write_le_double(out.data() + 8 * i, v[i]);
  return out;
}

HeadSample opentrack_to_sample(const OpentrackPose& p, Time stamp) {
  HeadSample s;
  s.stamp = stamp;
  s.position_m = Vec3(p.x_cm, p.y_cm, p.z_cm) * 0.01;
  s.orientation = Eigen::AngleAxisd(deg_to_rad(p.yaw_deg), Vec3::UnitY()) *
                  Eigen::AngleAxisd(deg_to_rad(p.pitch_deg), Vec3::UnitX()) *
                  Eigen::AngleAxisd(deg_to_rad(p.roll_deg), Vec3::UnitZ());
  s.confidence = 1.0;
  s.side = side_of_z(s.position_m.z());
  return s;
}

std::unique_ptr<HeadSource> make_opentrack_source(std::string host, int port) {
  return std::make_unique<OpentrackSource>(std::move(host), port);
}

int opentrack_bound_port(const HeadSource& source) {
  auto* o = dynamic_cast<const OpentrackSource*>(&source);
  return o ? o->bound_port() : 0;
}

Result<std::unique_ptr<OpentrackSender>> OpentrackSender::open(const std::string& host, int port) {
  auto addr = detail::resolve_ipv4(host, port);
  if (!addr) return addr.error().with_context("opentrack sender");
  int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error("opentrack sender: socket(): " + detail::errno_text());
  if (::connect(fd, reinterpret_cast<sockaddr*>(&*addr), sizeof(sockaddr_in)) != 0) {
    std::string e = detail::errno_text();
    ::close(fd);
    return Error("opentrack sender: connect " + host + ":" + std::to_string(port) + ": " + e);
  }
  std::unique_ptr<OpentrackSender> s(new OpentrackSender());
  s->fd_ = fd;
  return s;
}

OpentrackSender::~OpentrackSender() {
  if (fd_ >= 0) ::close(fd_);
}

Status OpentrackSender::send(const OpentrackPose& pose) {
  auto bytes = encode_opentrack(pose);
  return send_raw(bytes);
}

Status OpentrackSender::send_raw(std::span<const uint8_t> bytes) {
  if (::send(fd_, bytes.data(), bytes.size(), 0) != ssize_t(bytes.size())) {
    return Error("opentrack sender: send: " + detail::errno_text());
  }
  return Status::Ok();
}

}  // namespace fog::tracking
