#pragma once
// One DroneCAN node on a SocketCAN interface, stepped by its owner: NodeStatus out at its period
// (paused for bus_off_retry_ms after a failed send or a bus-off), range_sensor.Measurement
// transfers in. `deckhand can node` prints what step() returns; the daemon's dh-can thread turns
// it into range samples for the EKF. After open(), step() does not allocate, lock or block
// beyond its timeout. Thread-bound; not copyable (owns the socket).
#include <array>
#include <cstdint>
#include <optional>

#include "drivers/can/can_socket.h"
#include "dronecan/can_config.h"
#include "dronecan/node.h"

namespace deckhand::can {

enum class CanLinkEvent : std::uint8_t {
  kNone,           // nothing within the timeout (or a frame that completed nothing)
  kRange,          // `range` holds a usable measurement
  kSendFailed,     // a NodeStatus could not be sent: sends paused
  kBusOff,         // the controller went bus-off: sends paused
  kReceiveFailed,  // the interface went down (status kNetworkDown) or the socket failed
};

struct CanLinkStep {
  CanLinkEvent event = CanLinkEvent::kNone;
  CanStatus status = CanStatus::kOk;  // of the failed call
  dronecan::RangeMeasurement range;
};

class CanRangeLink {
 public:
  explicit CanRangeLink(const dronecan::CanConfig& config) noexcept;
  CanRangeLink(const CanRangeLink&) = delete;
  CanRangeLink& operator=(const CanRangeLink&) = delete;

  // Opens the interface with a filter for range measurements; the node's uptime starts now.
  // step() before a successful open() returns kReceiveFailed / kNotOpen.
  CanStatus open(std::int64_t now_ns);
  void set_health(const dronecan::DaemonHealth& h) noexcept {
    if (node_) {
      node_->set_health(h);
    }
  }
  // Sends what is due, then waits up to `max_wait_ms` (less when a NodeStatus falls due) for one
  // frame.
  CanLinkStep step(std::int64_t now_ns, int max_wait_ms) noexcept;

  const dronecan::CanConfig& config() const noexcept { return config_; }
  // Valid after a successful open().
  const dronecan::NodeStats& node_stats() const noexcept { return node_->stats(); }
  const dronecan::ReceiverStats& receiver_stats() const noexcept { return node_->receiver_stats(); }
  const CanErrorStats& error_stats() const noexcept { return socket_.error_stats(); }
  std::uint64_t send_failures() const noexcept { return send_failures_; }
  // Frames the socket accepted (node_stats().status_sent counts the transfers the node made,
  // sent or not).
  std::uint64_t frames_sent() const noexcept { return frames_sent_; }

 private:
  dronecan::CanConfig config_;
  CanSocket socket_;
  std::optional<dronecan::DroneCanNode> node_;  // made at open(): its uptime starts then
  std::int64_t sends_blocked_until_ = 0;
  std::uint64_t send_failures_ = 0;
  std::uint64_t frames_sent_ = 0;
  std::array<dronecan::CanFrame, dronecan::kMaxFramesPerTransfer> tx_{};
};

}  // namespace deckhand::can
