// termios2 rate handling (see termios2.hpp).
#include "lms200/termios2.hpp"

#include <asm/termbits.h>
#include <sys/ioctl.h>

namespace fog::touch::detail {
namespace {

struct RateCode {
  unsigned code;
  int baud;
};
constexpr RateCode kRates[] = {{B9600, 9600},     {B19200, 19200},   {B38400, 38400},
                               {B57600, 57600},   {B115200, 115200}, {B230400, 230400},
                               {B460800, 460800}, {B500000, 500000}, {B921600, 921600}};

}  // namespace

bool set_baud_termios2(int fd, int baud) {
  termios2 tio{};
  if (ioctl(fd, TCGETS2, &tio) != 0) return false;
  tio.c_cflag &= ~static_cast<tcflag_t>(CBAUD);
  tio.c_cflag |= BOTHER;
  tio.c_cflag &= ~static_cast<tcflag_t>(CBAUD << IBSHIFT);
  tio.c_cflag |= BOTHER << IBSHIFT;
  tio.c_ispeed = static_cast<speed_t>(baud);
  tio.c_ospeed = static_cast<speed_t>(baud);
  if (ioctl(fd, TCSETS2, &tio) != 0) return false;
  termios2 check{};
  return ioctl(fd, TCGETS2, &check) == 0 && check.c_ospeed == static_cast<speed_t>(baud);
}

int get_baud_termios2(int fd) {
  termios2 tio{};
  if (ioctl(fd, TCGETS2, &tio) != 0) return 0;
  const unsigned code = tio.c_cflag & CBAUD;
  if (code == BOTHER) return static_cast<int>(tio.c_ospeed);
  for (const auto& r : kRates) {
    if (r.code == code) return r.baud;
  }
  return static_cast<int>(tio.c_ospeed);
}

}  // namespace fog::touch::detail
