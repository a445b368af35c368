// Small POSIX socket helpers shared by the network sources and emulators.
#pragma once

#include <netinet/in.h>

#include <string>

#include "fog/core/result.hpp"

namespace fog::tracking::detail {

// Resolves an IPv4 address or host name ("127.0.0.1", "localhost").
Result<sockaddr_in> resolve_ipv4(const std::string& host, int port);
std::string errno_text();
// Waits until fd is readable or wake_fd fires or the timeout passes: 1 readable, 0 timeout/wake, -1 error.
int wait_readable(int fd, int wake_fd, double timeout_s);

}  // namespace fog::tracking::detail
