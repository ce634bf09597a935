#pragma once
// MAVLink over a TCP client connection (ArduPilot SITL's SERIAL0 on 5760, a MAVProxy or
// mavlink-router TCP port). open() connects with a bounded wait (non-blocking connect + poll);
// a closed or reset connection makes read() return −1 and the link reopens it later.
//
// Thread-bound to the link thread. Not copyable (owns a socket).
#include <string>

#include "companion/byte_link.h"

namespace deckhand::mavlink_link {

class TcpLink final : public companion::ByteLink {
 public:
  // `host`: a numeric IPv4 address.
  TcpLink(std::string host, int port, int connect_timeout_ms = 1000);
  ~TcpLink() override { close(); }
  TcpLink(const TcpLink&) = delete;
  TcpLink& operator=(const TcpLink&) = delete;

  bool open() noexcept override;
  void close() noexcept override;
  bool is_open() const noexcept override { return fd_ >= 0; }
  long read(std::span<std::uint8_t> out, int timeout_ms) noexcept override;
  bool write(std::span<const std::uint8_t> frame) noexcept override;
  const char* name() const noexcept override { return name_.c_str(); }
  int last_errno() const noexcept { return errno_; }

 private:
  std::string host_;
  int port_;
  int connect_timeout_ms_;
  std::string name_;
  int fd_ = -1;
  int errno_ = 0;
};

}  // namespace deckhand::mavlink_link
