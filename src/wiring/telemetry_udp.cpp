#include "wiring/telemetry_udp.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "core/clock.h"
#include "telemetry/nav_messages.h"

namespace deckhand::wiring {

UdpTelemetrySink::UdpTelemetrySink(const TelemetryConfig& config)
    : config_(config), encoder_(config.system_id, config.component_id) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(config.udp_port));
  const std::string where = config.udp_host + ":" + std::to_string(config.udp_port);
  if (inet_pton(AF_INET, config.udp_host.c_str(), &addr.sin_addr) != 1) {
    throw std::runtime_error("[telemetry] udp_host " + config.udp_host +
                             ": not a numeric IPv4 address");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    if (fd_ >= 0) {
      ::close(fd_);
    }
    throw std::runtime_error("[telemetry] UDP " + where + ": " + why);
  }
  start_ns_ = monotonic_ns();
}

UdpTelemetrySink::~UdpTelemetrySink() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

void UdpTelemetrySink::send_frame(std::size_t n) {
  if (n == 0) {
    return;
  }
  // A refused port (nobody listening yet) or a full buffer is not an error of ours: count it.
  if (::send(fd_, buffer_.data(), n, MSG_DONTWAIT) == static_cast<ssize_t>(n)) {
    ++sent_;
  } else {
    ++errors_;
  }
}

void UdpTelemetrySink::send(const pipeline::TelemetrySnapshot& s, std::int64_t now_ns) {
  const auto boot_ms = static_cast<std::uint32_t>((now_ns - start_ns_) / kNsPerMs);
  if (last_heartbeat_ns_ == 0 || now_ns - last_heartbeat_ns_ >= kNsPerS) {
    last_heartbeat_ns_ = now_ns;
    telemetry::Heartbeat hb;
    hb.custom_mode = static_cast<std::uint32_t>(s.mode);
    send_frame(encoder_.encode(hb, buffer_));
  }
  if (!have_mode_ || s.mode != last_mode_) {
    const std::string text = std::string("deckhand: ") + flight::to_string(s.mode);
    send_frame(encoder_.encode(telemetry::StatusText::make(5, text), buffer_));
    last_mode_ = s.mode;
    have_mode_ = true;
  }
  if (!s.nav.valid()) {
    return;
  }
  const auto usec = static_cast<std::uint64_t>(now_ns / kNsPerUs);
  const telemetry::LandingTarget lt =
      config_.landing_target == LandingTargetForm::kPx4
          ? telemetry::landing_target_px4(s.nav, config_, usec, Vec3::Zero())
          : telemetry::landing_target_ardupilot(s.nav, config_, usec);
  send_frame(encoder_.encode(lt, buffer_));
  send_frame(encoder_.encode(telemetry::attitude_message(s.nav, boot_ms), buffer_));
  send_frame(encoder_.encode(telemetry::local_position_message(s.nav, config_, boot_ms), buffer_));
}

}  // namespace deckhand::wiring
