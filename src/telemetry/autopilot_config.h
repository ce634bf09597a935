#pragma once
// [autopilot] section: companion mode (docs/autopilot.md). deckhand beside a flight controller:
// camera in, LANDING_TARGET out over MAVLink, the autopilot's attitude and IMU in ([imu]
// protocol = "mavlink"). Companion mode and the PPM trainer-port output are alternatives: with
// [autopilot] enabled the daemon sends no PPM. Inline reader (deckhand_config links no codec).
// Value type; reentrant.
#include <cstdint>
#include <optional>
#include <string>

#include "config/toml_reader.h"
#include "telemetry/telemetry_config.h"

namespace deckhand {

enum class LinkKind : std::uint8_t { kUdpListen, kUdpOut, kTcp, kSerial };

// A MAVLink link, written the way MAVProxy and QGroundControl users write it:
//   tcp:HOST:PORT        TCP client (ArduPilot SITL: tcp:127.0.0.1:5760)
//   udp:ADDR:PORT        listen on ADDR:PORT, answer whoever sent last (the autopilot sends)
//   udpout:HOST:PORT     send to HOST:PORT, read the answers on the same socket
//   serial:DEVICE[:BAUD] a UART (BAUD default 921600; TELEM2 on a Pixhawk)
// HOST must be a numeric IPv4 address (the static binary has no name service).
struct LinkSpec {
  LinkKind kind = LinkKind::kTcp;
  std::string host = "127.0.0.1";
  int port = 5760;
  std::string device;
  std::uint32_t baud = 921600;
  std::string text;  // as written
};

// std::nullopt and `error` set ("why", without the option or key name, which the caller adds).
inline std::optional<LinkSpec> parse_link_spec(const std::string& text, std::string* error) {
  auto bad = [&](const std::string& why) -> std::optional<LinkSpec> {
    *error = "\"" + text + "\": " + why +
             " (tcp:HOST:PORT, udp:ADDR:PORT, udpout:HOST:PORT or serial:DEVICE[:BAUD])";
    return std::nullopt;
  };
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    return bad("no link kind");
  }
  LinkSpec s;
  s.text = text;
  const std::string kind = text.substr(0, colon);
  const std::string rest = text.substr(colon + 1);
  auto number = [](const std::string& v, long lo, long hi) -> long {
    if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos) {
      return -1;
    }
    const long n = std::stol(v);
    return n < lo || n > hi ? -1 : n;
  };
  if (kind == "serial") {
    const auto c = rest.rfind(':');
    s.kind = LinkKind::kSerial;
    s.device = rest;
    if (c != std::string::npos &&
        rest.find_first_not_of("0123456789", c + 1) == std::string::npos && c + 1 < rest.size()) {
      const long baud = number(rest.substr(c + 1), 1200, 12'000'000);
      if (baud < 0) {
        return bad("baud out of range 1200..12000000");
      }
      s.baud = static_cast<std::uint32_t>(baud);
      s.device = rest.substr(0, c);
    }
    if (s.device.empty()) {
      return bad("no serial device");
    }
    return s;
  }
  if (kind != "tcp" && kind != "udp" && kind != "udpout") {
    return bad("unknown link kind \"" + kind + "\"");
  }
  s.kind = kind == "tcp"   ? LinkKind::kTcp
           : kind == "udp" ? LinkKind::kUdpListen
                           : LinkKind::kUdpOut;
  const auto c = rest.rfind(':');
  if (c == std::string::npos) {
    return bad("no port");
  }
  s.host = rest.substr(0, c);
  const long port = number(rest.substr(c + 1), 1, 65535);
  if (port < 0) {
    return bad("port out of range 1..65535");
  }
  s.port = static_cast<int>(port);
  int parts = 0;
  for (std::size_t i = 0, start = 0; i <= s.host.size(); ++i) {
    if (i == s.host.size() || s.host[i] == '.') {
      if (number(s.host.substr(start, i - start), 0, 255) < 0) {
        return bad("host must be a numeric IPv4 address");
      }
      ++parts;
      start = i + 1;
    }
  }
  if (parts != 4) {
    return bad("host must be a numeric IPv4 address");
  }
  return s;
}

struct AutopilotConfig {
  bool enabled = false;
  LinkSpec link;
  std::uint8_t system_id = 1;       // ours: a companion shares the autopilot's system id
  std::uint8_t component_id = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
  std::uint8_t target_system = 1;   // the autopilot's
  std::uint8_t target_component = 1;
  LandingTargetForm landing_target = LandingTargetForm::kArduPilot;
  std::uint8_t target_num = 0;
  double target_size_m = 0.26;
  double heartbeat_timeout_s = 3.0;  // no HEARTBEAT from the autopilot this long: link lost
  double imu_rate_hz = 50.0;         // HIGHRES_IMU / ATTITUDE rate asked for
  double timesync_rate_hz = 2.0;     // TIMESYNC requests
  double max_sighting_age_s = 0.5;   // a frame older than this when its pose is ready: not sent
  double reconnect_s = 1.0;          // retry a lost transport after this long
  // The EKF's initial velocity 1σ in companion mode (at least; [ekf] init_velocity_sigma_m_s
  // is for a pilot's hover at engage): the autopilot flies the camera into view at its own
  // navigation speed (ArduCopter WPNAV_SPEED 5 m/s) — from zero at 0.3 m/s, an ArduCopter
  // SITL approach at ~1 m/s had every pose of its first second refused by the gate.
  double ekf_init_velocity_sigma_m_s = 3.0;
};

inline AutopilotConfig read_autopilot_config(TableReader& t) {
  AutopilotConfig c;
  c.enabled = t.boolean_or("enabled", c.enabled);
  const std::string link = t.string_or("link", "tcp:127.0.0.1:5760");
  std::string why;
  if (auto spec = parse_link_spec(link, &why)) {
    c.link = *spec;
  } else {
    t.fail("link", why);
  }
  c.system_id = static_cast<std::uint8_t>(t.integer_or("system_id", c.system_id, 1, 255));
  c.component_id = static_cast<std::uint8_t>(t.integer_or("component_id", c.component_id, 1, 255));
  c.target_system =
      static_cast<std::uint8_t>(t.integer_or("autopilot_system_id", c.target_system, 1, 255));
  c.target_component =
      static_cast<std::uint8_t>(t.integer_or("autopilot_component_id", c.target_component, 1, 255));
  c.landing_target = read_landing_target_form(t, "landing_target");
  c.target_num = static_cast<std::uint8_t>(t.integer_or("target_num", c.target_num, 0, 255));
  c.target_size_m = t.number_or("target_size_m", c.target_size_m, 0.01, 50.0);
  c.heartbeat_timeout_s = t.number_or("heartbeat_timeout_s", c.heartbeat_timeout_s, 0.5, 60.0);
  c.imu_rate_hz = t.number_or("imu_rate_hz", c.imu_rate_hz, 1.0, 400.0);
  c.timesync_rate_hz = t.number_or("timesync_rate_hz", c.timesync_rate_hz, 0.1, 50.0);
  c.max_sighting_age_s = t.number_or("max_sighting_age_s", c.max_sighting_age_s, 0.01, 1.0);
  c.reconnect_s = t.number_or("reconnect_s", c.reconnect_s, 0.05, 60.0);
  c.ekf_init_velocity_sigma_m_s =
      t.number_or("ekf_init_velocity_sigma_m_s", c.ekf_init_velocity_sigma_m_s, 0.01, 50.0);
  t.finish();
  return c;
}

}  // namespace deckhand
