#include "drivers/mavlink/tcp_link.h"

#include <fcntl.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include "drivers/mavlink/socket_util.h"

namespace deckhand::mavlink_link {

TcpLink::TcpLink(std::string host, int port, int connect_timeout_ms)
    : host_(std::move(host)),
      port_(port),
      connect_timeout_ms_(connect_timeout_ms),
      name_("tcp:" + host_ + ":" + std::to_string(port)) {}

bool TcpLink::open() noexcept {
  close();
  sockaddr_in addr{};
  if (!ipv4_address(host_, port_, addr)) {
    errno_ = EINVAL;
    return false;
  }
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    errno_ = errno;
    return false;
  }
  const int one = 1;
  (void)::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // frames go out now
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    if (errno != EINPROGRESS) {
      errno_ = errno;
      close();
      return false;
    }
    pollfd p{fd_, POLLOUT, 0};
    int r = 0;
    do {
      r = ::poll(&p, 1, connect_timeout_ms_);
    } while (r < 0 && errno == EINTR);
    int err = r == 0 ? ETIMEDOUT : 0;
    socklen_t len = sizeof err;
    if (r > 0) {
      (void)::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len);
    }
    if (r < 0 || err != 0) {
      errno_ = r < 0 ? errno : err;
      close();
      return false;
    }
  }
  errno_ = 0;
  return true;
}

void TcpLink::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

long TcpLink::read(std::span<std::uint8_t> out, int timeout_ms) noexcept {
  if (fd_ < 0) {
    return -1;
  }
  const int w = wait_readable(fd_, timeout_ms);
  if (w == 0) {
    return 0;
  }
  ssize_t n = -1;
  if (w > 0) {
    do {
      n = ::recv(fd_, out.data(), out.size(), MSG_DONTWAIT);
    } while (n < 0 && errno == EINTR);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      return 0;
    }
  }
  if (n <= 0) {  // 0: the peer closed; < 0: reset
    errno_ = n == 0 ? ECONNRESET : errno;
    close();
    return -1;
  }
  return static_cast<long>(n);
}

bool TcpLink::write(std::span<const std::uint8_t> frame) noexcept {
  if (fd_ < 0) {
    return false;
  }
  // A frame is small against the socket buffer: it goes whole or (buffer full) not at all, so
  // the stream never carries half a frame. MSG_NOSIGNAL: a closed peer is an error, not SIGPIPE.
  ssize_t n = -1;
  do {
    n = ::send(fd_, frame.data(), frame.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  } while (n < 0 && errno == EINTR);
  if (n == static_cast<ssize_t>(frame.size())) {
    return true;
  }
  if (n > 0) {
    // A partial write would corrupt the stream for the reader: finish it with a short wait.
    std::size_t done = static_cast<std::size_t>(n);
    for (int tries = 0; done < frame.size() && tries < 20; ++tries) {
      pollfd p{fd_, POLLOUT, 0};
      (void)::poll(&p, 1, 5);
      const ssize_t m =
          ::send(fd_, frame.data() + done, frame.size() - done, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (m > 0) {
        done += static_cast<std::size_t>(m);
      }
    }
    return done == frame.size();
  }
  errno_ = errno;
  return false;
}

}  // namespace deckhand::mavlink_link
