#pragma once
// MAVLink over UDP, both ways on one socket, in the two usual set-ups:
//   listen (udp:ADDR:PORT)  bind ADDR:PORT and answer the address the last datagram came from
//                           (an autopilot or router that sends to us, e.g. ArduPilot's
//                           SERIALn_PROTOCOL 2 over a network bridge, mavlink-router's
//                           "Mode = Normal" endpoint); nothing is sent before the first datagram.
//   send (udpout:HOST:PORT) send to HOST:PORT from an ephemeral port and read the answers there
//                           (PX4 SITL's onboard port 14580, a router's "Mode = Server").
// One datagram per frame written; a read may return several frames (a datagram each).
//
// Thread-bound to the link thread. Not copyable (owns a socket).
#include <netinet/in.h>

#include <string>

#include "companion/byte_link.h"

namespace deckhand::mavlink_link {

class UdpLink final : public companion::ByteLink {
 public:
  // `listen`: bind to host:port; otherwise send to host:port.
  UdpLink(std::string host, int port, bool listen);
  ~UdpLink() override { close(); }
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  bool open() noexcept override;
  void close() noexcept override;
  bool is_open() const noexcept override { return fd_ >= 0; }
  long read(std::span<std::uint8_t> out, int timeout_ms) noexcept override;
  bool write(std::span<const std::uint8_t> frame) noexcept override;
  const char* name() const noexcept override { return name_.c_str(); }
  int last_errno() const noexcept { return errno_; }
  // The local port (listen: the one bound; send: the ephemeral one), after open().
  int local_port() const noexcept;

 private:
  std::string host_;
  int port_;
  bool listen_;
  std::string name_;
  int fd_ = -1;
  int errno_ = 0;
  sockaddr_in peer_{};
  bool have_peer_ = false;
};

}  // namespace deckhand::mavlink_link
