#pragma once
// MAVLink over a UART (a flight controller's TELEM port: SERIALn_PROTOCOL 2 on ArduPilot,
// MAV_n_CONFIG on PX4), 8N1 at any baud rate, through the project's SerialPort (raw mode,
// termios2, exclusive, non-blocking). A hang-up (USB adapter unplugged) makes read() return −1;
// the link reopens the device later.
//
// Thread-bound to the link thread. Not copyable (owns the port).
#include <cstdint>
#include <string>

#include "companion/byte_link.h"
#include "drivers/serial/serial_port.h"

namespace deckhand::mavlink_link {

class SerialMavlinkLink final : public companion::ByteLink {
 public:
  SerialMavlinkLink(std::string device, std::uint32_t baud);

  bool open() noexcept override;
  void close() noexcept override { port_.close(); }
  bool is_open() const noexcept override { return port_.is_open(); }
  long read(std::span<std::uint8_t> out, int timeout_ms) noexcept override;
  bool write(std::span<const std::uint8_t> frame) noexcept override;
  const char* name() const noexcept override { return name_.c_str(); }
  serial::SerialStatus last_status() const noexcept { return status_; }

 private:
  std::string device_;
  serial::SerialSettings settings_;
  std::string name_;
  serial::SerialPort port_;
  serial::SerialStatus status_ = serial::SerialStatus::kNotOpen;
};

}  // namespace deckhand::mavlink_link
