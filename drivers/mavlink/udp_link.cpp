#include "drivers/mavlink/udp_link.h"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include "drivers/mavlink/socket_util.h"

namespace deckhand::mavlink_link {

UdpLink::UdpLink(std::string host, int port, bool listen)
    : host_(std::move(host)),
      port_(port),
      listen_(listen),
      name_((listen ? "udp:" : "udpout:") + host_ + ":" + std::to_string(port)) {}

bool UdpLink::open() noexcept {
  close();
  sockaddr_in addr{};
  if (!ipv4_address(host_, port_, addr)) {
    errno_ = EINVAL;
    return false;
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    errno_ = errno;
    return false;
  }
  if (listen_) {
    const int one = 1;
    (void)::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      errno_ = errno;
      close();
      return false;
    }
    have_peer_ = false;
  } else {
    peer_ = addr;
    have_peer_ = true;
  }
  errno_ = 0;
  return true;
}

void UdpLink::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

int UdpLink::local_port() const noexcept {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (fd_ < 0 || ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    return -1;
  }
  return ntohs(a.sin_port);
}

long UdpLink::read(std::span<std::uint8_t> out, int timeout_ms) noexcept {
  if (fd_ < 0) {
    return -1;
  }
  const int w = wait_readable(fd_, timeout_ms);
  if (w <= 0) {
    return w == 0 ? 0 : (close(), -1);
  }
  std::size_t total = 0;
  // Drain what is queued (a datagram is never split: each recv takes one whole).
  while (out.size() - total >= 280) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, out.data() + total, out.size() - total, MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
        break;
      }
      // ECONNREFUSED after sending to a port nobody listens on: not fatal for UDP.
      if (errno == ECONNREFUSED) {
        break;
      }
      errno_ = errno;
      close();
      return -1;
    }
    if (listen_) {
      peer_ = from;  // answer whoever spoke last
      have_peer_ = true;
    }
    total += static_cast<std::size_t>(n);
  }
  return static_cast<long>(total);
}

bool UdpLink::write(std::span<const std::uint8_t> frame) noexcept {
  if (fd_ < 0 || !have_peer_) {
    return false;
  }
  const ssize_t n = ::sendto(fd_, frame.data(), frame.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
  if (n != static_cast<ssize_t>(frame.size())) {
    errno_ = errno;
    return false;
  }
  return true;
}

}  // namespace deckhand::mavlink_link
