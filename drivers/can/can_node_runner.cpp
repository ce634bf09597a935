#include "drivers/can/can_node_runner.h"

#include <algorithm>
#include <array>
#include <cinttypes>

#include "core/clock.h"

namespace deckhand::can {

int run_can_node(const CanNodeRunOptions& o, std::FILE* out, std::FILE* err,
                 CanNodeSummary* summary) {
  CanNodeSummary local;
  CanNodeSummary& sum = summary != nullptr ? *summary : local;
  // Kernel-side filter: message frames of range_sensor.Measurement from any node.
  const CanFilter filters[] = {
      {static_cast<std::uint32_t>(dronecan::kRangeMeasurementId) << 8, 0xFFFFu << 8 | 0x80u, true}};
  CanSocket sock;
  sum.open_status = sock.open(o.config.iface.c_str(), filters);
  if (sum.open_status != CanStatus::kOk) {
    std::fprintf(err, "deckhand can: %s: %s\n", o.config.iface.c_str(), to_string(sum.open_status));
    return 2;
  }
  const std::int64_t start = monotonic_ns();
  dronecan::DroneCanNode node(o.config, start);
  dronecan::DaemonHealth health;
  health.initialising = false;
  health.imu_ok = true;  // the bench tool reports itself operational; the daemon sets real state
  health.vision_ok = true;
  node.set_health(health);
  std::fprintf(out, "%s\n", kRangeCsvHeader);
  std::fflush(out);

  const auto retry_ns = static_cast<std::int64_t>(o.config.bus_off_retry_ms * 1e6);
  std::int64_t sends_blocked_until = 0;
  std::array<dronecan::CanFrame, dronecan::kMaxFramesPerTransfer> tx;
  for (;;) {
    const std::int64_t now = monotonic_ns();
    if (o.duration_s > 0 && static_cast<double>(now - start) >= o.duration_s * 1e9) {
      break;
    }
    if (o.count > 0 && sum.ranges >= o.count) {
      break;
    }
    if (now >= sends_blocked_until) {
      const std::size_t n = node.poll_tx(now, tx);
      for (std::size_t i = 0; i < n; ++i) {
        const CanStatus s = sock.send(tx[i], 10);
        if (s != CanStatus::kOk) {
          ++sum.send_failures;
          std::fprintf(err, "deckhand can: %s: send failed: %s; retrying in %.0f ms\n",
                       o.config.iface.c_str(), to_string(s), o.config.bus_off_retry_ms);
          sends_blocked_until = now + retry_ns;
          break;
        }
      }
      sum.status_sent = node.stats().status_sent;
    }
    const std::int64_t wait_ns =
        std::clamp<std::int64_t>(node.next_status_ns() - now, 0, 100 * kNsPerMs);
    dronecan::CanFrame f;
    const CanStatus s = sock.receive(f, static_cast<int>(wait_ns / kNsPerMs));
    if (s == CanStatus::kOk) {
      dronecan::RangeMeasurement m;
      if (node.on_frame(f, m)) {
        ++sum.ranges;
        std::fprintf(out, "%" PRId64 ",%u,%u,%u,%u,%.4f,%.4f\n", m.t_ns, m.source_node_id,
                     m.sensor_id, static_cast<unsigned>(m.sensor_type),
                     static_cast<unsigned>(m.reading), m.range_m, m.field_of_view_rad);
        std::fflush(out);
      }
    } else if (s == CanStatus::kBusOff) {
      ++sum.bus_off_events;
      std::fprintf(err, "deckhand can: %s: controller bus-off; sends paused for %.0f ms\n",
                   o.config.iface.c_str(), o.config.bus_off_retry_ms);
      sends_blocked_until = monotonic_ns() + retry_ns;
    } else if (s == CanStatus::kNetworkDown || s == CanStatus::kIoError) {
      std::fprintf(err, "deckhand can: %s: receive: %s\n", o.config.iface.c_str(), to_string(s));
      return 1;
    }
  }
  const auto& rs = node.receiver_stats();
  std::fprintf(err,
               "deckhand can: %" PRIu64 " range readings, %" PRIu64
               " NodeStatus sent; rejected: %" PRIu64 " bad CRC, %" PRIu64 " bad toggle, %" PRIu64
               " missed start, %" PRIu64 " invalid readings; %" PRIu64 " error frames\n",
               sum.ranges, sum.status_sent, rs.bad_crc, rs.bad_toggle, rs.missed_start,
               node.stats().range_rejected, sock.error_stats().error_frames);
  return 0;
}

}  // namespace deckhand::can
