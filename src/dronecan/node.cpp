#include "dronecan/node.h"

namespace deckhand::dronecan {

NodeStatus node_status_for(const DaemonHealth& h, std::uint32_t uptime_sec) noexcept {
  NodeStatus s;
  s.uptime_sec = uptime_sec;
  s.mode = h.initialising ? NodeMode::kInitialization : NodeMode::kOperational;
  if (h.failsafe) {
    s.health = NodeHealth::kCritical;
  } else if (!h.imu_ok) {
    s.health = NodeHealth::kError;
  } else if (!h.vision_ok) {
    s.health = NodeHealth::kWarning;
  } else {
    s.health = NodeHealth::kOk;
  }
  return s;
}

DroneCanNode::DroneCanNode(const CanConfig& config, std::int64_t start_ns) noexcept
    : config_(config),
      start_ns_(start_ns),
      next_status_ns_(start_ns),
      period_ns_(static_cast<std::int64_t>(config.status_period_ms * 1e6)) {
  rx_.subscribe(kRangeMeasurementId, kRangeMeasurementSignature);
}

std::size_t DroneCanNode::poll_tx(std::int64_t now_ns, std::span<CanFrame> out) noexcept {
  if (now_ns < next_status_ns_ || out.empty()) {
    return 0;
  }
  // Keep the 1 Hz grid; after a long gap, skip the missed slots instead of bursting.
  next_status_ns_ += period_ns_;
  if (next_status_ns_ <= now_ns) {
    next_status_ns_ = now_ns + period_ns_;
  }
  const auto uptime = static_cast<std::uint32_t>((now_ns - start_ns_) / 1'000'000'000);
  std::uint8_t payload[kNodeStatusBytes];
  encode_node_status(node_status_for(health_, uptime), payload);
  const MessageId id{config_.status_priority, kNodeStatusId, config_.node_id};
  const std::size_t n =
      encode_message_transfer(id, kNodeStatusSignature, status_tid_, payload, out);
  status_tid_ = static_cast<std::uint8_t>((status_tid_ + 1) & 0x1F);
  stats_.status_sent += n > 0 ? 1 : 0;
  return n;
}

bool DroneCanNode::on_frame(const CanFrame& frame, RangeMeasurement& out) noexcept {
  Transfer t;
  if (!rx_.accept(frame, t) || t.id.data_type_id != kRangeMeasurementId) {
    return false;
  }
  ++stats_.range_received;
  if (!decode_range_measurement(t.payload, out)) {
    ++stats_.range_short;
    return false;
  }
  out.t_ns = t.t_ns;
  out.source_node_id = t.id.source_node_id;
  if (config_.range_sensor_id >= 0 && out.sensor_id != config_.range_sensor_id) {
    ++stats_.range_other_sensor;
    return false;
  }
  if (!out.valid_for_ekf()) {
    ++stats_.range_rejected;
    return false;
  }
  return true;
}

}  // namespace deckhand::dronecan
