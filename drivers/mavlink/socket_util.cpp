#include "drivers/mavlink/socket_util.h"

#include <arpa/inet.h>
#include <poll.h>

#include <cerrno>

namespace deckhand::mavlink_link {

bool ipv4_address(const std::string& host, int port, sockaddr_in& out) noexcept {
  out = sockaddr_in{};
  out.sin_family = AF_INET;
  out.sin_port = htons(static_cast<std::uint16_t>(port));
  return inet_pton(AF_INET, host.c_str(), &out.sin_addr) == 1;
}

int wait_readable(int fd, int timeout_ms) noexcept {
  pollfd p{fd, POLLIN, 0};
  int r = 0;
  do {
    r = ::poll(&p, 1, timeout_ms);
  } while (r < 0 && errno == EINTR);
  if (r < 0) {
    return -1;
  }
  if (r == 0) {
    return 0;
  }
  if ((p.revents & POLLIN) != 0) {
    return 1;  // read() tells a hang-up with data still buffered apart
  }
  return (p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 ? -1 : 0;
}

}  // namespace deckhand::mavlink_link
