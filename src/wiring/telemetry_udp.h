#pragma once
// MAVLink v2 over UDP from the dh-log thread (docs/links.md has the messages): HEARTBEAT once a
// second, LANDING_TARGET in the configured form (PX4 LOCAL_NED or ArduPilot BODY_FRD), ATTITUDE
// and LOCAL_POSITION_NED at [telemetry].rate_hz while the estimate is valid, STATUSTEXT on every
// flight-mode change. udp_host must be a numeric IPv4 address (the static binary has no NSS).
//
// Thread-bound to the telemetry/log thread (not real-time; sendto is non-blocking, a full
// socket buffer drops the datagram and counts it).
#include <cstdint>
#include <memory>
#include <string>

#include "config/daemon_config.h"
#include "pipeline/pipeline.h"
#include "telemetry/mavlink.h"

namespace deckhand::wiring {

class UdpTelemetrySink final : public pipeline::TelemetrySink {
 public:
  // Throws std::runtime_error naming the address when the socket cannot be set up.
  explicit UdpTelemetrySink(const TelemetryConfig& config);
  ~UdpTelemetrySink() override;
  UdpTelemetrySink(const UdpTelemetrySink&) = delete;
  UdpTelemetrySink& operator=(const UdpTelemetrySink&) = delete;
  void send(const pipeline::TelemetrySnapshot& snapshot, std::int64_t now_ns) override;
  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t send_errors() const noexcept { return errors_; }

 private:
  void send_frame(std::size_t n);
  TelemetryConfig config_;
  telemetry::MavlinkEncoder encoder_;
  int fd_ = -1;
  std::int64_t start_ns_ = 0;
  std::int64_t last_heartbeat_ns_ = 0;
  flight::FlightMode last_mode_ = flight::FlightMode::kDisarmed;
  bool have_mode_ = false;
  std::array<std::uint8_t, 300> buffer_{};
  std::uint64_t sent_ = 0;
  std::uint64_t errors_ = 0;
};

}  // namespace deckhand::wiring
