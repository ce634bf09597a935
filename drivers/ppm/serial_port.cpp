#include "drivers/ppm/serial_port.h"

// termios2 lives in the kernel's header; glibc's <termios.h> would clash with it, so this file
// includes only the kernel's definitions.
#include <asm/termbits.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace deckhand {

int configure_serial_fd(int fd, const SerialSettings& s) noexcept {
  struct termios2 t {};
  if (::ioctl(fd, TCGETS2, &t) != 0) {
    return -errno;
  }
  t.c_iflag &= ~static_cast<tcflag_t>(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL |
                                      IXON | IXOFF | IXANY | INPCK);
  t.c_oflag &= ~static_cast<tcflag_t>(OPOST);
  t.c_lflag &= ~static_cast<tcflag_t>(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
  t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CBAUD | CRTSCTS |
                                      (CBAUD << IBSHIFT));
  t.c_cflag |= CS8 | CLOCAL | CREAD | BOTHER | (BOTHER << IBSHIFT);
  if (s.parity != Parity::kNone) {
    t.c_cflag |= PARENB;
    if (s.parity == Parity::kOdd) {
      t.c_cflag |= PARODD;
    }
  }
  if (s.stop_bits == 2) {
    t.c_cflag |= CSTOPB;
  }
  t.c_ispeed = s.baud;
  t.c_ospeed = s.baud;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (::ioctl(fd, TCSETS2, &t) != 0) {
    return -errno;
  }
  return 0;
}

int read_serial_settings(int fd, SerialSettings& out) noexcept {
  struct termios2 t {};
  if (::ioctl(fd, TCGETS2, &t) != 0) {
    return -errno;
  }
  out.baud = t.c_ospeed;
  out.parity = (t.c_cflag & PARENB) == 0   ? Parity::kNone
               : (t.c_cflag & PARODD) != 0 ? Parity::kOdd
                                           : Parity::kEven;
  out.stop_bits = (t.c_cflag & CSTOPB) != 0 ? 2 : 1;
  return 0;
}

std::unique_ptr<FdStream> open_serial_port(const std::string& path, const SerialSettings& s,
                                           std::string* error) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  auto fail = [&](int err) -> std::unique_ptr<FdStream> {
    if (error != nullptr) {
      *error = path + ": " + std::strerror(err);
    }
    return nullptr;
  };
  if (fd < 0) {
    return fail(errno);
  }
  auto stream = std::make_unique<FdStream>(fd);
  if (::ioctl(fd, TIOCEXCL) != 0) {
    return fail(errno);
  }
  if (const int rc = configure_serial_fd(fd, s); rc != 0) {
    return fail(-rc);
  }
  return stream;
}

}  // namespace deckhand
