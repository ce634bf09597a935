#include "drivers/can/can_socket.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "core/clock.h"

namespace deckhand::can {

const char* to_string(CanStatus s) noexcept {
  switch (s) {
    case CanStatus::kOk: return "ok";
    case CanStatus::kTimeout: return "timeout";
    case CanStatus::kNoInterface: return "no such CAN interface";
    case CanStatus::kNotCan: return "kernel has no SocketCAN (can, can-raw)";
    case CanStatus::kNetworkDown: return "network down (interface down or bus-off)";
    case CanStatus::kBufferFull: return "transmit queue full";
    case CanStatus::kBusOff: return "bus-off";
    case CanStatus::kNotOpen: return "not open";
    case CanStatus::kIoError: return "I/O error";
  }
  return "?";
}

CanSocket::CanSocket(CanSocket&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)), errno_(o.errno_), errors_(o.errors_) {}

CanSocket& CanSocket::operator=(CanSocket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = std::exchange(o.fd_, -1);
    errno_ = o.errno_;
    errors_ = o.errors_;
  }
  return *this;
}

void CanSocket::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

CanStatus CanSocket::open(const char* iface, std::span<const CanFilter> filters) noexcept {
  close();
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    errno_ = errno;
    return errno_ == EAFNOSUPPORT || errno_ == EPROTONOSUPPORT ? CanStatus::kNotCan
                                                               : CanStatus::kIoError;
  }
  fd_ = fd;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface, IFNAMSIZ - 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) != 0) {
    errno_ = errno;
    close();
    return CanStatus::kNoInterface;
  }
  // Every error class: they are counted, and bus-off drives the retry logic.
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
  if (!filters.empty()) {
    can_filter kf[16];
    const std::size_t n = std::min<std::size_t>(filters.size(), 16);
    for (std::size_t i = 0; i < n; ++i) {
      kf[i].can_id = filters[i].id | (filters[i].extended ? CAN_EFF_FLAG : 0u);
      kf[i].can_mask = filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kf,
                     static_cast<socklen_t>(n * sizeof(can_filter))) != 0) {
      errno_ = errno;
      close();
      return CanStatus::kIoError;
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    errno_ = errno;
    close();
    return errno_ == ENETDOWN ? CanStatus::kNetworkDown : CanStatus::kIoError;
  }
  return CanStatus::kOk;
}

void CanSocket::classify_error(std::uint32_t id, const std::uint8_t* data) noexcept {
  ++errors_.error_frames;
  if ((id & CAN_ERR_BUSOFF) != 0)
    ++errors_.bus_off;
  if ((id & CAN_ERR_CRTL) != 0)
    ++errors_.controller;
  if ((id & CAN_ERR_PROT) != 0)
    ++errors_.protocol;
  if ((id & CAN_ERR_ACK) != 0)
    ++errors_.no_ack;
  if ((id & CAN_ERR_LOSTARB) != 0)
    ++errors_.lost_arbitration;
  if ((id & CAN_ERR_RESTARTED) != 0)
    ++errors_.restarted;
  (void)data;  // details (which bit, which counter) are not needed to decide anything here
}

CanStatus CanSocket::receive(CanFrame& frame, int timeout_ms) noexcept {
  if (fd_ < 0) {
    return CanStatus::kNotOpen;
  }
  const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(timeout_ms) * kNsPerMs;
  for (;;) {
    can_frame kf{};
    const ssize_t n = ::read(fd_, &kf, sizeof kf);
    if (n == static_cast<ssize_t>(sizeof kf)) {
      if ((kf.can_id & CAN_ERR_FLAG) != 0) {
        classify_error(kf.can_id, kf.data);
        if ((kf.can_id & CAN_ERR_BUSOFF) != 0) {
          return CanStatus::kBusOff;
        }
        continue;
      }
      if ((kf.can_id & CAN_RTR_FLAG) != 0) {
        continue;  // remote frames have no place in DroneCAN
      }
      frame.extended = (kf.can_id & CAN_EFF_FLAG) != 0;
      frame.id = kf.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      frame.len = std::min<std::uint8_t>(kf.can_dlc, 8);
      std::copy_n(kf.data, frame.len, frame.data.begin());
      frame.t_ns = monotonic_ns();
      return CanStatus::kOk;
    }
    if (n >= 0) {
      return CanStatus::kIoError;  // short read: not a classic CAN frame
    }
    if (errno != EAGAIN && errno != EINTR) {
      errno_ = errno;
      return errno_ == ENETDOWN ? CanStatus::kNetworkDown : CanStatus::kIoError;
    }
    const std::int64_t left = deadline - monotonic_ns();
    if (left <= 0) {
      return CanStatus::kTimeout;
    }
    pollfd p{fd_, POLLIN, 0};
    ::poll(&p, 1, static_cast<int>((left + kNsPerMs - 1) / kNsPerMs));
  }
}

CanStatus CanSocket::send(const CanFrame& frame, int timeout_ms) noexcept {
  if (fd_ < 0) {
    return CanStatus::kNotOpen;
  }
  can_frame kf{};
  kf.can_id = frame.extended ? (frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG : frame.id & CAN_SFF_MASK;
  kf.can_dlc = std::min<std::uint8_t>(frame.len, 8);
  std::copy_n(frame.data.begin(), kf.can_dlc, kf.data);
  const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(timeout_ms) * kNsPerMs;
  for (;;) {
    const ssize_t n = ::write(fd_, &kf, sizeof kf);
    if (n == static_cast<ssize_t>(sizeof kf)) {
      return CanStatus::kOk;
    }
    const int e = n < 0 ? errno : EIO;
    const std::int64_t left = deadline - monotonic_ns();
    if (e == ENETDOWN) {
      errno_ = e;
      ++errors_.tx_dropped;
      return CanStatus::kNetworkDown;
    }
    if ((e == ENOBUFS || e == EAGAIN || e == EINTR) && left > 0) {
      // ENOBUFS does not wake poll() on every kernel; wait a little, bounded.
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, static_cast<int>(std::min<std::int64_t>(1, (left + kNsPerMs - 1) / kNsPerMs)));
      continue;
    }
    errno_ = e;
    ++errors_.tx_dropped;
    return e == ENOBUFS || e == EAGAIN ? CanStatus::kBufferFull
           : left <= 0                 ? CanStatus::kTimeout
                                       : CanStatus::kIoError;
  }
}

}  // namespace deckhand::can
