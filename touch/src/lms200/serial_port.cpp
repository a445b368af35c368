// POSIX serial port (see serial_port.hpp).
#include "fog/touch/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "fog/core/log.hpp"
#include "lms200/termios2.hpp"

namespace fog::touch {
namespace {

// UNIX98 pty slaves have majors 136..143 (Documentation/admin-guide/devices.txt).
constexpr unsigned kPtySlaveMajorFirst = 136;
constexpr unsigned kPtySlaveMajorLast = 143;

std::string errno_text() { return std::strerror(errno); }

speed_t standard_speed(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 500000:
      return B500000;
    default:
      return 0;
  }
}

}  // namespace

struct SerialPort::Impl {
  std::string path;
  int fd = -1;
  int baud = 0;
  bool pty = false;
  ~Impl() {
    if (fd >= 0) ::close(fd);
  }
};

SerialPort::SerialPort(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SerialPort::~SerialPort() = default;

Result<std::unique_ptr<SerialPort>> SerialPort::open(const std::string& path, int baud) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (impl->fd < 0) return Error(path + ": cannot open: " + errno_text());
  struct stat st {};
  if (::fstat(impl->fd, &st) == 0 && S_ISCHR(st.st_mode)) {
    const unsigned maj = major(st.st_rdev);
    impl->pty = maj >= kPtySlaveMajorFirst && maj <= kPtySlaveMajorLast;
  }
  termios tio{};
  if (::tcgetattr(impl->fd, &tio) != 0) return Error(path + ": not a serial port: " + errno_text());
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);  // 8N1, no flow control
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::tcsetattr(impl->fd, TCSANOW, &tio) != 0) return Error(path + ": cannot set raw mode: " + errno_text());
  std::unique_ptr<SerialPort> port(new SerialPort(std::move(impl)));
  if (auto s = port->set_baud(baud); !s) return s.error();
  port->flush_input();
  return port;
}

Status SerialPort::set_baud(int baud) {
  Impl& p = *impl_;
  // Let queued output go out at the old rate first (the LMS switches after its reply, too).
  if (!p.pty) ::tcdrain(p.fd);
  bool ok = false;
  if (speed_t code = standard_speed(baud); code != 0) {
    termios tio{};
    if (::tcgetattr(p.fd, &tio) == 0 && ::cfsetispeed(&tio, code) == 0 && ::cfsetospeed(&tio, code) == 0 &&
        ::tcsetattr(p.fd, TCSANOW, &tio) == 0) {
      ok = detail::get_baud_termios2(p.fd) == baud || p.pty;
    }
  }
  // Adapters without the B* constant for this rate take it through termios2 / BOTHER.
  if (!ok) ok = detail::set_baud_termios2(p.fd, baud);
  if (!ok) {
    if (p.pty) {
      // A pty paces nothing; the rate is only bookkeeping, so a refusal must not end the session.
      log().debug("{}: pty refused {} baud; continuing", p.path, baud);
    } else {
      return Error(p.path + ": the adapter does not take " + std::to_string(baud) + " baud");
    }
  }
  p.baud = baud;
  return Status::Ok();
}

int SerialPort::baud() const { return impl_->baud; }
bool SerialPort::is_pty() const { return impl_->pty; }
const std::string& SerialPort::path() const { return impl_->path; }

Result<size_t> SerialPort::read(uint8_t* buffer, size_t capacity, Duration timeout) {
  Impl& p = *impl_;
  pollfd pfd{p.fd, POLLIN, 0};
  const int ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count());
  const int r = ::poll(&pfd, 1, ms < 0 ? 0 : ms);
  if (r < 0) {
    if (errno == EINTR) return size_t{0};
    return Error(p.path + ": poll: " + errno_text());
  }
  if (r == 0) return size_t{0};
  if (pfd.revents & POLLIN) {
    const ssize_t n = ::read(p.fd, buffer, capacity);
    if (n > 0) return static_cast<size_t>(n);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return size_t{0};
    if (n == 0) return Error(p.path + ": end of file (device gone)");
    return Error(p.path + ": read: " + errno_text());
  }
  if (pfd.revents & (POLLHUP | POLLERR | POLLNVAL)) return Error(p.path + ": hang-up (device unplugged?)");
  return size_t{0};
}

Status SerialPort::write(const uint8_t* bytes, size_t n, Duration timeout) {
  Impl& p = *impl_;
  const Time deadline = now() + timeout;
  size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(p.fd, bytes + done, n - done);
    if (w > 0) {
      done += static_cast<size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) return Error(p.path + ": write: " + errno_text());
    if (now() > deadline) return Error(p.path + ": write timed out");
    pollfd pfd{p.fd, POLLOUT, 0};
    ::poll(&pfd, 1, 10);
    if (pfd.revents & (POLLHUP | POLLERR | POLLNVAL)) return Error(p.path + ": hang-up (device unplugged?)");
  }
  return Status::Ok();
}

void SerialPort::flush_input() { ::tcflush(impl_->fd, TCIFLUSH); }

}  // namespace fog::touch
