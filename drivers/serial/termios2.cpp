#include "drivers/serial/termios2.h"

#include <asm/termbits.h>
#include <sys/ioctl.h>

#include <cerrno>

namespace deckhand::serial::detail {
namespace {

tcflag_t standard_code(std::uint32_t baud) {
  struct Entry {
    std::uint32_t baud;
    tcflag_t code;
  };
  static constexpr Entry kTable[] = {{1200, B1200},       {2400, B2400},       {4800, B4800},
                                     {9600, B9600},       {19200, B19200},     {38400, B38400},
                                     {57600, B57600},     {115200, B115200},   {230400, B230400},
                                     {460800, B460800},   {500000, B500000},   {576000, B576000},
                                     {921600, B921600},   {1000000, B1000000}, {1500000, B1500000},
                                     {2000000, B2000000}, {3000000, B3000000}, {4000000, B4000000}};
  for (const Entry& e : kTable) {
    if (e.baud == baud) {
      return e.code;
    }
  }
  return 0;
}

}  // namespace

int set_baud_termios2(int fd, std::uint32_t baud) noexcept {
  struct termios2 t {};
  if (ioctl(fd, TCGETS2, &t) != 0) {
    return errno;
  }
  // A standard rate goes in as its Bxxx code, so tools reading the old termios (stty, glibc's
  // cfgetospeed before 2.42) still see it; any other rate as BOTHER with the number itself.
  // The kernel recomputes c_ispeed/c_ospeed from the flags either way, so reading back tells us
  // what the driver kept.
  t.c_cflag &= ~static_cast<tcflag_t>(CBAUD | (CBAUD << IBSHIFT));
  const tcflag_t code = standard_code(baud);
  t.c_cflag |= code != 0 ? code : static_cast<tcflag_t>(BOTHER);
  t.c_ispeed = baud;
  t.c_ospeed = baud;
  if (ioctl(fd, TCSETS2, &t) != 0) {
    return errno;
  }
  return 0;
}

int get_baud_termios2(int fd, std::uint32_t& in_baud, std::uint32_t& out_baud) noexcept {
  struct termios2 t {};
  if (ioctl(fd, TCGETS2, &t) != 0) {
    return errno;
  }
  in_baud = t.c_ispeed;
  out_baud = t.c_ospeed;
  return 0;
}

}  // namespace deckhand::serial::detail
