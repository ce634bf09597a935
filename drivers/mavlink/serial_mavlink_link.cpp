#include "drivers/mavlink/serial_mavlink_link.h"

namespace deckhand::mavlink_link {

SerialMavlinkLink::SerialMavlinkLink(std::string device, std::uint32_t baud)
    : device_(std::move(device)), name_("serial:" + device_ + ":" + std::to_string(baud)) {
  settings_.baud = baud;
}

bool SerialMavlinkLink::open() noexcept {
  port_.close();
  status_ = port_.open(device_.c_str(), settings_);
  return status_ == serial::SerialStatus::kOk;
}

long SerialMavlinkLink::read(std::span<std::uint8_t> out, int timeout_ms) noexcept {
  if (!port_.is_open()) {
    return -1;
  }
  const serial::IoResult r = port_.read(out, timeout_ms);
  if (r.status == serial::SerialStatus::kOk) {
    return static_cast<long>(r.bytes);
  }
  if (r.status == serial::SerialStatus::kTimeout) {
    return 0;
  }
  status_ = r.status;
  port_.close();
  return -1;
}

bool SerialMavlinkLink::write(std::span<const std::uint8_t> frame) noexcept {
  if (!port_.is_open()) {
    return false;
  }
  // A frame at 57600 baud takes ≤ 50 ms; wait at most that for room, never longer.
  const serial::IoResult r = port_.write(frame, 50);
  return r.status == serial::SerialStatus::kOk && r.bytes == frame.size();
}

}  // namespace deckhand::mavlink_link
