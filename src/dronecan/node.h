#pragma once
// A minimal DroneCAN node without I/O (the socket loop lives in drivers/can): publishes
// NodeStatus every status period with health and mode derived from the daemon's state, and
// turns received range_sensor.Measurement transfers into SI readings for the EKF, rejecting
// and counting what cannot be used. Never allocates. Thread-bound to the CAN thread.
#include <cstdint>
#include <span>

#include "dronecan/can_config.h"
#include "dronecan/can_frame.h"
#include "dronecan/messages.h"
#include "dronecan/transfer.h"

namespace deckhand::dronecan {

// What the node reports about the daemon. Why this mapping: a failsafe is the one state in
// which the rest of the vehicle must act at once (CRITICAL); no IMU means no control at all
// (ERROR); no vision fix is a degraded but flyable state (WARNING).
struct DaemonHealth {
  bool initialising = true;
  bool imu_ok = false;
  bool vision_ok = false;
  bool failsafe = false;
};
NodeStatus node_status_for(const DaemonHealth& h, std::uint32_t uptime_sec) noexcept;

struct NodeStats {
  std::uint64_t status_sent = 0;
  std::uint64_t range_received = 0;
  std::uint64_t range_rejected = 0;      // invalid reading type, non-finite or ≤ 0 range
  std::uint64_t range_other_sensor = 0;  // filtered out by sensor_id
  std::uint64_t range_short = 0;         // payload shorter than the DSDL layout
};

class DroneCanNode {
 public:
  explicit DroneCanNode(const CanConfig& config, std::int64_t start_ns) noexcept;

  void set_health(const DaemonHealth& h) noexcept { health_ = h; }
  // Frames to send at now_ns (a NodeStatus when one is due); returns how many.
  std::size_t poll_tx(std::int64_t now_ns, std::span<CanFrame> out) noexcept;
  // One received frame; true when it completed a usable range measurement.
  bool on_frame(const CanFrame& frame, RangeMeasurement& out) noexcept;

  const NodeStats& stats() const noexcept { return stats_; }
  const ReceiverStats& receiver_stats() const noexcept { return rx_.stats(); }
  std::int64_t next_status_ns() const noexcept { return next_status_ns_; }

 private:
  CanConfig config_;
  std::int64_t start_ns_;
  std::int64_t next_status_ns_;
  std::int64_t period_ns_;
  std::uint8_t status_tid_ = 0;
  DaemonHealth health_;
  TransferReceiver rx_;
  NodeStats stats_;
};

}  // namespace deckhand::dronecan
