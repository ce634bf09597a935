#pragma once
// Small helpers the socket transports share: a numeric IPv4 address, a bounded poll() for
// input, and errno text. Reentrant.
#include <netinet/in.h>

#include <cstdint>
#include <string>

namespace deckhand::mavlink_link {

// false when `host` is not a numeric IPv4 address.
bool ipv4_address(const std::string& host, int port, sockaddr_in& out) noexcept;
// 1 readable, 0 timeout, −1 error or hang-up.
int wait_readable(int fd, int timeout_ms) noexcept;

}  // namespace deckhand::mavlink_link
