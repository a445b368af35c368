#include "fog/touch/tuio.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "fog/core/log.hpp"

namespace fog::touch {
namespace {

// OSC 1.0 encoding: big-endian 32-bit ints and floats, strings NUL-terminated and padded to 4.
class OscMessage {
 public:
  explicit OscMessage(const std::string& address) : address_(address), tags_(",") {}
  OscMessage& add(const std::string& s) {
    tags_ += 's';
    pad_string(args_, s);
    return *this;
  }
  OscMessage& add(int32_t v) {
    tags_ += 'i';
    put_u32(args_, static_cast<uint32_t>(v));
    return *this;
  }
  OscMessage& add(float v) {
    tags_ += 'f';
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    put_u32(args_, bits);
    return *this;
  }
  std::string bytes() const {
    std::string out;
    pad_string(out, address_);
    pad_string(out, tags_);
    out += args_;
    return out;
  }
  static void put_u32(std::string& out, uint32_t v) {
    char b[4] = {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                 static_cast<char>(v)};
    out.append(b, 4);
  }

 private:
  static void pad_string(std::string& out, const std::string& s) {
    out += s;
    out.append(4 - s.size() % 4, '\0');  // always at least one NUL
  }
  std::string address_, tags_, args_;
};

std::string bundle(const std::vector<const std::string*>& messages) {
  std::string out("#bundle\0", 8);
  // Time tag 1 = "immediately" (OSC 1.0).
  OscMessage::put_u32(out, 0);
  OscMessage::put_u32(out, 1);
  for (const auto* m : messages) {
    OscMessage::put_u32(out, static_cast<uint32_t>(m->size()));
    out += *m;
  }
  return out;
}

constexpr size_t kBundleHeaderBytes = 16;
constexpr size_t kElementSizeBytes = 4;
constexpr int kListenBacklog = 8;

std::string host_name() {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0) return "localhost";
  return name;
}

}  // namespace

std::vector<std::string> encode_tuio_frame(const std::vector<TouchPoint>& touches, int32_t fseq,
                                           const std::string& source, size_t max_bytes) {
  const std::string profile = "/tuio/2Dcur";
  std::string src = OscMessage(profile).add(std::string("source")).add(source).bytes();
  OscMessage alive_msg(profile);
  alive_msg.add(std::string("alive"));
  for (const auto& t : touches) alive_msg.add(static_cast<int32_t>(t.id));
  std::string alive = alive_msg.bytes();
  std::string seq = OscMessage(profile).add(std::string("fseq")).add(fseq).bytes();
  std::vector<std::string> sets;
  for (const auto& t : touches) {
    sets.push_back(OscMessage(profile)
                       .add(std::string("set"))
                       .add(static_cast<int32_t>(t.id))
                       .add(static_cast<float>(t.position_norm.x()))
                       .add(static_cast<float>(t.position_norm.y()))
                       .add(static_cast<float>(t.velocity_norm.x()))
                       .add(static_cast<float>(t.velocity_norm.y()))
                       .add(static_cast<float>(t.accel_norm))
                       .bytes());
  }
  const size_t fixed = kBundleHeaderBytes + 3 * kElementSizeBytes + src.size() + alive.size() + seq.size();
  std::vector<std::string> out;
  size_t i = 0;
  do {
    std::vector<const std::string*> parts{&src, &alive};
    size_t size = fixed;
    // At least one set per bundle, so an oversized one still goes out (alone).
    while (i < sets.size() && (parts.size() == 2 || size + kElementSizeBytes + sets[i].size() <= max_bytes)) {
      size += kElementSizeBytes + sets[i].size();
      parts.push_back(&sets[i]);
      ++i;
    }
    parts.push_back(&seq);
    out.push_back(bundle(parts));
  } while (i < sets.size());
  return out;
}

struct TuioSender::Impl {
  TuioOptions o;
  std::string source;
  int fd = -1;               // UDP socket, or the TCP listener
  std::vector<int> clients;  // TCP
  int port = 0;
  int32_t fseq = 0;
  TuioStats stats;

  ~Impl() {
    for (int c : clients) close(c);
    if (fd >= 0) close(fd);
  }

  void accept_clients() {
    while (true) {
      int c = accept4(fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (c < 0) break;
      int one = 1;
      setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      clients.push_back(c);
      log().info("tuio: TCP client connected ({} now)", clients.size());
    }
  }

  void send_packet(const std::string& packet) {
    ++stats.packets;
    stats.bytes += packet.size();
    if (!o.tcp) {
      ssize_t n = ::send(fd, packet.data(), packet.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      // Nobody listening on a loopback port answers with ICMP, seen here as ECONNREFUSED.
      if (n < 0 && errno != ECONNREFUSED && errno != EAGAIN) ++stats.send_errors;
      return;
    }
    std::string framed;
    OscMessage::put_u32(framed, static_cast<uint32_t>(packet.size()));
    framed += packet;
    for (size_t k = 0; k < clients.size();) {
      ssize_t n = ::send(clients[k], framed.data(), framed.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n != static_cast<ssize_t>(framed.size())) {
        // A partial write would corrupt the stream: drop the (gone or too slow) client.
        close(clients[k]);
        clients.erase(clients.begin() + static_cast<long>(k));
        log().info("tuio: TCP client dropped ({} left)", clients.size());
        continue;
      }
      ++k;
    }
  }
};

TuioSender::TuioSender(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TuioSender::~TuioSender() = default;

Result<std::unique_ptr<TuioSender>> TuioSender::create(const TuioOptions& o) {
  auto impl = std::make_unique<Impl>();
  impl->o = o;
  impl->source = o.source + "@" + host_name();
  std::string where = "tuio " + std::string(o.tcp ? "tcp " : "udp ") + o.host + ":" + std::to_string(o.port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = o.tcp ? SOCK_STREAM : SOCK_DGRAM;
  if (o.tcp) hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  std::string port = std::to_string(o.port);
  int gai = getaddrinfo(o.host.c_str(), port.c_str(), &hints, &res);
  if (gai != 0) return Error(where + ": cannot resolve host: " + gai_strerror(gai));
  std::string last_error = "no address";
  for (addrinfo* a = res; a; a = a->ai_next) {
    int fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      last_error = std::strerror(errno);
      continue;
    }
    bool ok;
    if (o.tcp) {
      int one = 1;
      setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
      ok = bind(fd, a->ai_addr, a->ai_addrlen) == 0 && listen(fd, kListenBacklog) == 0 &&
           fcntl(fd, F_SETFL, O_NONBLOCK) == 0;
    } else {
      ok = connect(fd, a->ai_addr, a->ai_addrlen) == 0;
    }
    if (!ok) {
      last_error = std::strerror(errno);
      close(fd);
      continue;
    }
    impl->fd = fd;
    sockaddr_storage local{};
    socklen_t len = sizeof(local);
    impl->port = o.port;
    if (o.tcp && getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0) {
      impl->port = ntohs(local.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&local)->sin6_port
                                                     : reinterpret_cast<sockaddr_in*>(&local)->sin_port);
    }
    break;
  }
  freeaddrinfo(res);
  if (impl->fd < 0) return Error(where + ": " + last_error);
  return std::unique_ptr<TuioSender>(new TuioSender(std::move(impl)));
}

void TuioSender::send(const std::vector<TouchPoint>& touches) {
  auto& d = *impl_;
  if (d.o.tcp) d.accept_clients();
  ++d.fseq;
  ++d.stats.frames;
  for (const auto& packet : encode_tuio_frame(touches, d.fseq, d.source, d.o.max_packet_bytes)) {
    d.send_packet(packet);
  }
  d.stats.tcp_clients = d.clients.size();
}

TuioStats TuioSender::stats() const { return impl_->stats; }
int TuioSender::port() const { return impl_->port; }

}  // namespace fog::touch
