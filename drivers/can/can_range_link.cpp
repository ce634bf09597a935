#include "drivers/can/can_range_link.h"

#include <algorithm>

#include "core/clock.h"

namespace deckhand::can {

CanRangeLink::CanRangeLink(const dronecan::CanConfig& config) noexcept : config_(config) {}

CanStatus CanRangeLink::open(std::int64_t now_ns) {
  const CanFilter filters[] = {
      {static_cast<std::uint32_t>(dronecan::kRangeMeasurementId) << 8, 0xFFFFu << 8 | 0x80u, true}};
  const CanStatus s = socket_.open(config_.iface.c_str(), filters);
  if (s == CanStatus::kOk) {
    node_.emplace(config_, now_ns);
  }
  return s;
}

CanLinkStep CanRangeLink::step(std::int64_t now_ns, int max_wait_ms) noexcept {
  CanLinkStep r;
  if (!node_) {
    r.event = CanLinkEvent::kReceiveFailed;
    r.status = CanStatus::kNotOpen;
    return r;
  }
  if (now_ns >= sends_blocked_until_) {
    const std::size_t n = node_->poll_tx(now_ns, tx_);
    for (std::size_t i = 0; i < n; ++i) {
      const CanStatus s = socket_.send(tx_[i], 10);
      if (s != CanStatus::kOk) {
        ++send_failures_;
        sends_blocked_until_ = now_ns + static_cast<std::int64_t>(config_.bus_off_retry_ms * 1e6);
        r.event = CanLinkEvent::kSendFailed;
        r.status = s;
        return r;
      }
      ++frames_sent_;
    }
  }
  const std::int64_t wait_ns = std::clamp<std::int64_t>(node_->next_status_ns() - now_ns, 0,
                                                        std::int64_t{max_wait_ms} * kNsPerMs);
  dronecan::CanFrame f;
  const CanStatus s = socket_.receive(f, static_cast<int>(wait_ns / kNsPerMs));
  if (s == CanStatus::kOk) {
    if (node_->on_frame(f, r.range)) {
      r.event = CanLinkEvent::kRange;
    }
  } else if (s == CanStatus::kBusOff) {
    sends_blocked_until_ =
        monotonic_ns() + static_cast<std::int64_t>(config_.bus_off_retry_ms * 1e6);
    r.event = CanLinkEvent::kBusOff;
    r.status = s;
  } else if (s == CanStatus::kNetworkDown || s == CanStatus::kIoError) {
    r.event = CanLinkEvent::kReceiveFailed;
    r.status = s;
  }
  return r;
}

}  // namespace deckhand::can
