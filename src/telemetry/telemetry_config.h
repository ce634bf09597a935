#pragma once
// [telemetry] section: MAVLink identity and which LANDING_TARGET form to send. The UDP/serial
// sender (a non-real-time thread) comes with the daemon; these keys are its settings too.
// Inline reader (deckhand_config needs no link dependency on this library). Value type.
#include <cstdint>
#include <string>

#include "config/toml_reader.h"
#include "geometry/pose.h"

namespace deckhand {

enum class LandingTargetForm : std::uint8_t {
  kPx4,                // frame LOCAL_NED, position_valid = 1, x/y/z = target in the local frame
  kArduPilot,          // frame BODY_FRD, angles + distance (> 0), x/y/z = target in the body frame
  kArduPilotPosition,  // frame BODY_FRD, position_valid = 1, x/y/z = target in the body frame
};

inline LandingTargetForm read_landing_target_form(TableReader& t, const char* key) {
  const std::string f = t.choice_or(key, "ardupilot", {"ardupilot", "ardupilot-position", "px4"});
  return f == "px4"                  ? LandingTargetForm::kPx4
         : f == "ardupilot-position" ? LandingTargetForm::kArduPilotPosition
                                     : LandingTargetForm::kArduPilot;
}

inline const char* to_string(LandingTargetForm f) noexcept {
  switch (f) {
    case LandingTargetForm::kPx4: return "px4";
    case LandingTargetForm::kArduPilot: return "ardupilot";
    case LandingTargetForm::kArduPilotPosition: return "ardupilot-position";
  }
  return "?";
}

struct TelemetryConfig {
  bool enabled = false;
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
  LandingTargetForm landing_target = LandingTargetForm::kArduPilot;
  std::uint8_t target_num = 0;
  double target_size_m = 0.26;      // for size_x/size_y (MT-1 board; H-1: 0.60)
  double target_heading_rad = 0.0;  // PX4 form: heading of the target's x axis in local NED
  double rate_hz = 10.0;            // LANDING_TARGET/ATTITUDE/LOCAL_POSITION_NED (≥ 1 Hz)
  std::string udp_host = "127.0.0.1";
  int udp_port = 14550;
};

inline TelemetryConfig read_telemetry_config(TableReader& t) {
  TelemetryConfig c;
  c.enabled = t.boolean_or("enabled", c.enabled);
  c.system_id = static_cast<std::uint8_t>(t.integer_or("system_id", c.system_id, 1, 255));
  c.component_id = static_cast<std::uint8_t>(t.integer_or("component_id", c.component_id, 1, 255));
  c.landing_target = read_landing_target_form(t, "landing_target");
  c.target_num = static_cast<std::uint8_t>(t.integer_or("target_num", c.target_num, 0, 255));
  c.target_size_m = t.number_or("target_size_m", c.target_size_m, 0.01, 10.0);
  c.target_heading_rad = deg_to_rad(
      t.number_or("target_heading_deg", rad_to_deg(c.target_heading_rad), -360.0, 360.0));
  c.rate_hz = t.number_or("rate_hz", c.rate_hz, 1.0, 100.0);
  c.udp_host = t.string_or("udp_host", c.udp_host);
  c.udp_port = static_cast<int>(t.integer_or("udp_port", c.udp_port, 1, 65535));
  t.finish();
  return c;
}

}  // namespace deckhand
