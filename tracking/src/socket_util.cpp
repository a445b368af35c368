#include "socket_util.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace fog::tracking::detail {

std::string errno_text() { return std::strerror(errno); }

Result<sockaddr_in> resolve_ipv4(const std::string& host, int port) {
  if (port < 0 || port > 65535) return Error("port " + std::to_string(port) + " is out of range 0..65535");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) == 1) return addr;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res) {
    return Error("cannot resolve host \"" + host + "\"");
  }
  addr.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return addr;
}

int wait_readable(int fd, int wake_fd, double timeout_s) {
  pollfd p[2] = {{fd, POLLIN, 0}, {wake_fd, POLLIN, 0}};
  int r = ::poll(p, 2, int(std::ceil(timeout_s * 1000)));
  if (r < 0) return errno == EINTR ? 0 : -1;
  if (p[1].revents) return 0;
  if (p[0].revents & (POLLIN | POLLHUP | POLLERR)) return 1;
  return 0;
}

}  // namespace fog::tracking::detail
