#include "fog/cluster/liveness.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <mutex>
#include <random>
#include <thread>

#include "fog/core/log.hpp"

namespace fog::cluster {
namespace {

using Clock = std::chrono::steady_clock;

// The hello a connecting rank sends: "FOGL", its rank, the job's size (little-endian u32 each), and
// the accepting rank's token (u64, random per run, known only through the MPI address exchange).
constexpr std::array<char, 4> kMagic = {'F', 'O', 'G', 'L'};
constexpr size_t kHelloBytes = 20;
constexpr char kLeave = 'L';
constexpr char kFailing = 'F';

double seconds_left(Clock::time_point deadline) {
  return std::chrono::duration<double>(deadline - Clock::now()).count();
}
int poll_ms(Clock::time_point deadline) { return std::max(0, int(seconds_left(deadline) * 1000.0) + 1); }

std::string this_host() {
  char name[256]{};
  gethostname(name, sizeof name - 1);
  return name;
}

void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}
uint32_t get_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
void put_u64(uint8_t* p, uint64_t v) {
  put_u32(p, uint32_t(v));
  put_u32(p + 4, uint32_t(v >> 32));
}
uint64_t get_u64(const uint8_t* p) { return uint64_t(get_u32(p)) | uint64_t(get_u32(p + 4)) << 32; }

// Connects to host:port within the deadline; -1 on failure (`why` says what failed).
int connect_to(const std::string& host, uint16_t port, Clock::time_point deadline, std::string& why) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* list = nullptr;
  const std::string service = std::to_string(port);
  if (const int rc = getaddrinfo(host.c_str(), service.c_str(), &hints, &list); rc != 0) {
    why = "host name " + host + " does not resolve (" + gai_strerror(rc) + ")";
    return -1;
  }
  int result = -1;
  why = host + ":" + service + ": no address";
  for (addrinfo* a = list; a && result < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, a->ai_protocol);
    if (fd < 0) continue;
    int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      int err = ETIMEDOUT;
      if (::poll(&p, 1, poll_ms(deadline)) == 1) {
        socklen_t len = sizeof err;
        getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      }
      rc = err == 0 ? 0 : -1;
      errno = err;
    }
    if (rc == 0) {
      result = fd;
    } else {
      why = host + ":" + service + ": " + std::strerror(errno);
      ::close(fd);
    }
  }
  freeaddrinfo(list);
  return result;
}

// Writes all of `bytes` (a blocking-style loop on a non-blocking socket) within the deadline.
bool send_all(int fd, const uint8_t* bytes, size_t n, Clock::time_point deadline) {
  while (n > 0) {
    const ssize_t w = ::send(fd, bytes, n, MSG_NOSIGNAL);
    if (w > 0) {
      bytes += w;
      n -= size_t(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) return false;
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, poll_ms(deadline)) != 1) return false;
  }
  return true;
}

// Reads a hello within the deadline: the sender's rank, or -1 (wrong bytes, closed, too slow).
int read_hello(int fd, int size, uint64_t token, Clock::time_point deadline) {
  std::array<uint8_t, kHelloBytes> in{};
  size_t got = 0;
  while (got < in.size()) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, poll_ms(deadline)) != 1) return -1;
    const ssize_t r = ::recv(fd, in.data() + got, in.size() - got, 0);
    if (r == 0) return -1;
    if (r < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      return -1;
    }
    got += size_t(r);
  }
  if (std::memcmp(in.data(), kMagic.data(), kMagic.size()) != 0) return -1;
  if (get_u32(in.data() + 8) != uint32_t(size) || get_u64(in.data() + 12) != token) return -1;
  const uint32_t rank = get_u32(in.data() + 4);
  return rank < uint32_t(size) ? int(rank) : -1;
}

}  // namespace

struct Liveness::Impl {
  int rank = 0, size = 1;
  int listen_fd = -1;
  uint16_t port = 0;
  uint64_t token = 0;
  std::vector<int> fds;                              // per rank; -1: not connected (set by connect_all)
  std::unique_ptr<std::atomic<bool>[]> dead;         // per rank
  std::unique_ptr<std::atomic<bool>[]> peer_left;    // per rank
  std::unique_ptr<std::atomic<bool>[]> peer_failed;  // per rank
  std::atomic<bool> any_dead{false}, any_left{false}, any_failed{false};
  std::atomic<bool> told{false};  // leave() or fail_job() has sent its byte
  int wake[2] = {-1, -1};
  std::thread watcher;
  std::mutex send_mutex;  // leave() against the destructor

  void tell(char byte);  // leave() / fail_job(): one byte to every peer, once
  std::vector<int> ranks_with(const std::unique_ptr<std::atomic<bool>[]>& flags) const {
    std::vector<int> out;
    for (int r = 0; r < size; ++r) {
      if (flags[size_t(r)].load()) out.push_back(r);
    }
    return out;
  }

  // The watcher: one poll over every peer's connection. A peer sends nothing after its hello but
  // the leave byte, so readable means "left" or "closed".
  void watch() {
    std::vector<pollfd> set;
    std::vector<int> who;
    for (int r = 0; r < size; ++r) {
      if (fds[size_t(r)] < 0) continue;
      set.push_back({fds[size_t(r)], POLLIN, 0});
      who.push_back(r);
    }
    set.push_back({wake[0], POLLIN, 0});
    size_t open = who.size();
    while (open > 0) {
      const int n = ::poll(set.data(), nfds_t(set.size()), -1);
      if (n < 0) {
        if (errno == EINTR) continue;
        return;
      }
      if (set.back().revents != 0) return;  // the destructor
      for (size_t i = 0; i < who.size(); ++i) {
        if (set[i].fd < 0 || set[i].revents == 0) continue;
        std::array<char, 64> buf{};
        const ssize_t r = ::recv(set[i].fd, buf.data(), buf.size(), MSG_DONTWAIT);
        if (r > 0) {
          if (std::find(buf.begin(), buf.begin() + r, kLeave) != buf.begin() + r) {
            peer_left[size_t(who[i])].store(true);
            any_left.store(true);
          }
          if (std::find(buf.begin(), buf.begin() + r, kFailing) != buf.begin() + r) {
            peer_failed[size_t(who[i])].store(true);
            any_failed.store(true);
          }
          continue;
        }
        if (r < 0 && (errno == EAGAIN || errno == EINTR)) continue;
        // Closed (0) or reset (ECONNRESET): the peer process is gone.
        if (!peer_left[size_t(who[i])].load() && !peer_failed[size_t(who[i])].load()) {
          dead[size_t(who[i])].store(true);
          any_dead.store(true);
        }
        set[i].fd = -1;  // poll skips it from now on
        --open;
      }
    }
  }
};

Liveness::Liveness(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<Liveness>> Liveness::listen(int rank, int size) {
  if (size < 1 || rank < 0 || rank >= size)
    return Error("liveness: rank " + std::to_string(rank) + " of " + std::to_string(size) +
                 " is not a rank of the job");
  auto impl = std::make_unique<Impl>();
  impl->rank = rank;
  impl->size = size;
  impl->fds.assign(size_t(size), -1);
  impl->dead = std::make_unique<std::atomic<bool>[]>(size_t(size));
  impl->peer_left = std::make_unique<std::atomic<bool>[]>(size_t(size));
  impl->peer_failed = std::make_unique<std::atomic<bool>[]>(size_t(size));
  for (int r = 0; r < size; ++r) {
    impl->dead[size_t(r)].store(false);
    impl->peer_left[size_t(r)].store(false);
    impl->peer_failed[size_t(r)].store(false);
  }
  // IPv6 with IPv4-mapped addresses where the kernel has IPv6, else IPv4.
  int fd = ::socket(AF_INET6, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd >= 0) {
    int off = 0;
    setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &off, sizeof off);
    sockaddr_in6 a{};
    a.sin6_family = AF_INET6;
    a.sin6_addr = in6addr_any;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  if (fd < 0) {
    fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) return Error(std::string("liveness: socket(): ") + std::strerror(errno));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_ANY);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      return Error("liveness: bind(): " + why);
    }
  }
  if (::listen(fd, std::min(size + 16, SOMAXCONN)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    return Error("liveness: listen(): " + why);
  }
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  impl->port = bound.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port)
                                           : ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  impl->listen_fd = fd;
  std::random_device random;
  impl->token = uint64_t(random()) << 32 | uint64_t(random());
  if (::pipe2(impl->wake, O_CLOEXEC) != 0) {
    ::close(fd);
    return Error(std::string("liveness: pipe2(): ") + std::strerror(errno));
  }
  return std::unique_ptr<Liveness>(new Liveness(std::move(impl)));
}

Liveness::~Liveness() {
  auto& m = *impl_;
  if (m.watcher.joinable()) {
    const char stop = 's';
    [[maybe_unused]] const ssize_t w = ::write(m.wake[1], &stop, 1);
    m.watcher.join();
  }
  std::lock_guard lock(m.send_mutex);
  for (int& fd : m.fds) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  if (m.listen_fd >= 0) ::close(m.listen_fd);
  for (int fd : m.wake) {
    if (fd >= 0) ::close(fd);
  }
}

uint16_t Liveness::port() const { return impl_->port; }
uint64_t Liveness::token() const { return impl_->token; }

std::vector<int> Liveness::connect_all(const std::vector<PeerAddress>& peers, double timeout_s) {
  auto& m = *impl_;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  const std::string me = this_host();
  std::array<uint8_t, kHelloBytes> hello{};
  std::memcpy(hello.data(), kMagic.data(), kMagic.size());
  put_u32(hello.data() + 4, uint32_t(m.rank));
  put_u32(hello.data() + 8, uint32_t(m.size));
  // Lower ranks: connect. The kernel completes the handshake from the listen backlog, so no rank
  // has to be accepting yet — no ordering between ranks can deadlock.
  for (int r = 0; r < m.rank && r < int(peers.size()); ++r) {
    const PeerAddress& p = peers[size_t(r)];
    std::string why;
    put_u64(hello.data() + 12, p.token);
    const int fd = connect_to(p.host == me ? std::string("localhost") : p.host, p.port, deadline, why);
    if (fd < 0) {
      log().warn(
          "cluster: rank {}: no liveness connection to rank {} ({}): its death is found by the frame "
          "deadline instead",
          m.rank, r, why);
      continue;
    }
    if (!send_all(fd, hello.data(), hello.size(), deadline)) {
      log().warn("cluster: rank {}: the liveness hello to rank {} failed: {}", m.rank, r, std::strerror(errno));
      ::close(fd);
      continue;
    }
    m.fds[size_t(r)] = fd;
  }
  // Higher ranks: accept, each identified by its hello; anything else is closed.
  int expected = m.size - 1 - m.rank;
  while (expected > 0 && seconds_left(deadline) > 0) {
    pollfd p{m.listen_fd, POLLIN, 0};
    if (::poll(&p, 1, poll_ms(deadline)) != 1) break;
    const int fd = ::accept4(m.listen_fd, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) continue;
    const int r = read_hello(fd, m.size, m.token, std::min(deadline, Clock::now() + std::chrono::seconds(1)));
    if (r <= m.rank || m.fds[size_t(r)] >= 0) {
      log().warn("cluster: rank {}: closed a liveness connection that is not a higher rank of this job", m.rank);
      ::close(fd);
      continue;
    }
    m.fds[size_t(r)] = fd;
    --expected;
  }
  ::close(m.listen_fd);
  m.listen_fd = -1;
  std::vector<int> missing;
  for (int r = 0; r < m.size; ++r) {
    if (r != m.rank && m.fds[size_t(r)] < 0) missing.push_back(r);
  }
  m.watcher = std::thread([this] { impl_->watch(); });
  return missing;
}

bool Liveness::any_dead() const { return impl_->any_dead.load(); }

std::vector<int> Liveness::dead() const { return impl_->ranks_with(impl_->dead); }

bool Liveness::any_left() const { return impl_->any_left.load(); }
bool Liveness::any_failed() const { return impl_->any_failed.load(); }

std::vector<int> Liveness::failed() const { return impl_->ranks_with(impl_->peer_failed); }

bool Liveness::left(int rank) const { return rank >= 0 && rank < impl_->size && impl_->peer_left[size_t(rank)].load(); }

bool Liveness::watched(int rank) const { return rank >= 0 && rank < impl_->size && impl_->fds[size_t(rank)] >= 0; }

void Liveness::leave() { impl_->tell(kLeave); }
void Liveness::fail_job() { impl_->tell(kFailing); }

void Liveness::Impl::tell(char byte) {
  std::lock_guard lock(send_mutex);
  if (told.exchange(true)) return;
  for (int fd : fds) {
    if (fd < 0) continue;
    [[maybe_unused]] const ssize_t w = ::send(fd, &byte, 1, MSG_NOSIGNAL | MSG_DONTWAIT);
  }
}

}  // namespace fog::cluster
