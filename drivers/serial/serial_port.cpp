#include "drivers/serial/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <utility>

#include "core/clock.h"
#include "drivers/serial/termios2.h"

namespace deckhand::serial {

const char* to_string(SerialStatus s) noexcept {
  switch (s) {
    case SerialStatus::kOk: return "ok";
    case SerialStatus::kTimeout: return "timeout";
    case SerialStatus::kDisconnected: return "disconnected";
    case SerialStatus::kNotOpen: return "not open";
    case SerialStatus::kNoDevice: return "no such device";
    case SerialStatus::kBusy: return "port busy (held by another process)";
    case SerialStatus::kPermission: return "permission denied";
    case SerialStatus::kNotATty: return "not a terminal device";
    case SerialStatus::kUnsupportedBaud: return "baud rate not supported";
    case SerialStatus::kBadSettings: return "bad serial settings";
    case SerialStatus::kIoError: return "I/O error";
  }
  return "?";
}

namespace {

bool is_disconnect_errno(int e) {
  return e == EIO || e == ENXIO || e == ENODEV || e == EPIPE || e == EBADF;
}

// Standard rates as termios speed codes; 0 = not standard (needs termios2/BOTHER).
speed_t standard_speed(std::uint32_t baud) {
  struct Entry {
    std::uint32_t baud;
    speed_t code;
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

tcflag_t char_size_flag(int bits) {
  switch (bits) {
    case 5: return CS5;
    case 6: return CS6;
    case 7: return CS7;
    default: return CS8;
  }
}

}  // namespace

SerialPort::SerialPort(SerialPort&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      last_errno_(other.last_errno_),
      actual_baud_(other.actual_baud_),
      settings_(other.settings_),
      effective_(other.effective_) {}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    last_errno_ = other.last_errno_;
    actual_baud_ = other.actual_baud_;
    settings_ = other.settings_;
    effective_ = other.effective_;
  }
  return *this;
}

void SerialPort::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);  // also drops the flock
    fd_ = -1;
  }
}

SerialStatus SerialPort::open(const char* path, const SerialSettings& settings) noexcept {
  close();
  settings_ = settings;
  actual_baud_ = 0;
  last_errno_ = 0;
  if (settings.data_bits < 5 || settings.data_bits > 8 ||
      (settings.stop_bits != 1 && settings.stop_bits != 2) || settings.baud == 0) {
    return SerialStatus::kBadSettings;
  }
  // O_NOCTTY: a serial device must never become our controlling terminal (a hang-up would
  // send SIGHUP to the daemon). O_NONBLOCK also keeps open() from waiting for carrier.
  const int fd = ::open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    last_errno_ = errno;
    switch (last_errno_) {
      case ENOENT:
      case ENXIO:
      case ENODEV: return SerialStatus::kNoDevice;
      case EACCES:
      case EPERM: return SerialStatus::kPermission;
      case EBUSY: return SerialStatus::kBusy;
      default: return SerialStatus::kIoError;
    }
  }
  fd_ = fd;
  if (!isatty(fd_)) {
    last_errno_ = ENOTTY;
    close();
    return SerialStatus::kNotATty;
  }
  if (settings.exclusive) {
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      last_errno_ = errno;
      close();
      return last_errno_ == EWOULDBLOCK ? SerialStatus::kBusy : SerialStatus::kIoError;
    }
    if (::ioctl(fd_, TIOCEXCL) != 0) {
      last_errno_ = errno;
      close();
      return SerialStatus::kIoError;
    }
  }
  const SerialStatus s = configure();
  if (s != SerialStatus::kOk) {
    close();
  }
  return s;
}

SerialStatus SerialPort::configure() noexcept {
  termios t{};
  if (tcgetattr(fd_, &t) != 0) {
    last_errno_ = errno;
    return SerialStatus::kIoError;
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
  t.c_cflag |= char_size_flag(settings_.data_bits);
  if (settings_.parity != Parity::kNone) {
    t.c_cflag |= PARENB;
    if (settings_.parity == Parity::kOdd) {
      t.c_cflag |= PARODD;
    }
    t.c_iflag |= INPCK;  // let the driver drop characters with parity errors
  }
  if (settings_.stop_bits == 2) {
    t.c_cflag |= CSTOPB;
  }
  if (settings_.hardware_flow_control) {
    t.c_cflag |= CRTSCTS;
  }
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // Non-blocking reads regardless of VMIN/VTIME (poll() does the waiting).
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  // A standard rate goes through the classic termios call, which every kernel and emulator
  // (qemu-user included) translates; only other rates need termios2/BOTHER.
  const speed_t code = standard_speed(settings_.baud);
  if (code != 0) {
    cfsetispeed(&t, code);
    cfsetospeed(&t, code);
  }
  if (tcsetattr(fd_, TCSANOW, &t) != 0) {
    last_errno_ = errno;
    return SerialStatus::kIoError;
  }
  if (code == 0) {
    if (const int e = detail::set_baud_termios2(fd_, settings_.baud); e != 0) {
      last_errno_ = e;
      return SerialStatus::kUnsupportedBaud;
    }
  }
  std::uint32_t in_baud = 0;
  std::uint32_t out_baud = 0;
  if (const int e = detail::get_baud_termios2(fd_, in_baud, out_baud); e != 0) {
    // No TCGETS2 (old kernel, emulator): a standard rate reads back through the old termios.
    termios back{};
    if (code == 0 || tcgetattr(fd_, &back) != 0 || cfgetospeed(&back) != code) {
      last_errno_ = e;
      return SerialStatus::kUnsupportedBaud;
    }
    out_baud = settings_.baud;
  }
  actual_baud_ = out_baud;
  // Real UARTs round to their divisor; more than 3 % off garbles 8-bit frames.
  const double ratio = static_cast<double>(out_baud) / static_cast<double>(settings_.baud);
  if (ratio < 0.97 || ratio > 1.03) {
    last_errno_ = EINVAL;
    return SerialStatus::kUnsupportedBaud;
  }
  termios back{};
  if (tcgetattr(fd_, &back) != 0) {
    last_errno_ = errno;
    return SerialStatus::kIoError;
  }
  effective_ = settings_;
  effective_.baud = out_baud;
  switch (back.c_cflag & CSIZE) {
    case CS5: effective_.data_bits = 5; break;
    case CS6: effective_.data_bits = 6; break;
    case CS7: effective_.data_bits = 7; break;
    default: effective_.data_bits = 8; break;
  }
  effective_.parity = (back.c_cflag & PARENB) == 0   ? Parity::kNone
                      : (back.c_cflag & PARODD) != 0 ? Parity::kOdd
                                                     : Parity::kEven;
  effective_.stop_bits = (back.c_cflag & CSTOPB) != 0 ? 2 : 1;
  effective_.hardware_flow_control = (back.c_cflag & CRTSCTS) != 0;
  tcflush(fd_, TCIOFLUSH);
  return SerialStatus::kOk;
}

IoResult SerialPort::read(std::span<std::uint8_t> buf, int timeout_ms) noexcept {
  IoResult r;
  if (fd_ < 0) {
    r.status = SerialStatus::kNotOpen;
    return r;
  }
  pollfd p{fd_, POLLIN, 0};
  const int n = ::poll(&p, 1, timeout_ms);
  if (n < 0) {
    r.sys_errno = errno;
    r.status = r.sys_errno == EINTR ? SerialStatus::kTimeout : SerialStatus::kIoError;
    return r;
  }
  if (n == 0) {
    r.status = SerialStatus::kTimeout;
    return r;
  }
  if ((p.revents & POLLNVAL) != 0) {
    r.status = SerialStatus::kDisconnected;
    r.sys_errno = EBADF;
    return r;
  }
  // Read before looking at POLLHUP: bytes that arrived before the hang-up are still good.
  const ssize_t got = ::read(fd_, buf.data(), buf.size());
  if (got > 0) {
    r.bytes = static_cast<std::size_t>(got);
    return r;
  }
  if (got == 0 || (p.revents & (POLLHUP | POLLERR)) != 0) {
    // A tty read returning 0 with O_NONBLOCK and VMIN=0 after POLLIN means hang-up.
    r.status = SerialStatus::kDisconnected;
    r.sys_errno = got == 0 ? 0 : errno;
    return r;
  }
  r.sys_errno = errno;
  if (r.sys_errno == EAGAIN || r.sys_errno == EINTR) {
    r.status = SerialStatus::kTimeout;
  } else if (is_disconnect_errno(r.sys_errno)) {
    r.status = SerialStatus::kDisconnected;
  } else {
    r.status = SerialStatus::kIoError;
  }
  return r;
}

IoResult SerialPort::write(std::span<const std::uint8_t> data, int timeout_ms) noexcept {
  IoResult r;
  if (fd_ < 0) {
    r.status = SerialStatus::kNotOpen;
    return r;
  }
  const std::int64_t deadline_ns =
      monotonic_ns() + static_cast<std::int64_t>(timeout_ms) * kNsPerMs;
  while (r.bytes < data.size()) {
    const ssize_t put = ::write(fd_, data.data() + r.bytes, data.size() - r.bytes);
    if (put > 0) {
      r.bytes += static_cast<std::size_t>(put);
      continue;
    }
    const int e = put < 0 ? errno : EAGAIN;
    if (e != EAGAIN && e != EINTR) {
      r.sys_errno = e;
      r.status = is_disconnect_errno(e) ? SerialStatus::kDisconnected : SerialStatus::kIoError;
      return r;
    }
    const std::int64_t left_ns = deadline_ns - monotonic_ns();
    if (left_ns <= 0) {
      r.status = SerialStatus::kTimeout;
      return r;
    }
    pollfd p{fd_, POLLOUT, 0};
    const int n = ::poll(&p, 1, static_cast<int>((left_ns + kNsPerMs - 1) / kNsPerMs));
    if (n > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
      r.status = SerialStatus::kDisconnected;
      return r;
    }
  }
  return r;
}

void SerialPort::discard_input() noexcept {
  if (fd_ >= 0) {
    tcflush(fd_, TCIFLUSH);
  }
}

SerialStatus SerialPort::drain_output() noexcept {
  if (fd_ < 0) {
    return SerialStatus::kNotOpen;
  }
  if (tcdrain(fd_) != 0) {
    last_errno_ = errno;
    return is_disconnect_errno(last_errno_) ? SerialStatus::kDisconnected : SerialStatus::kIoError;
  }
  return SerialStatus::kOk;
}

}  // namespace deckhand::serial
