#pragma once
// [pilot]: the pilot's RC receiver read back over SBUS (flight/pilot_input.h says what the
// channels mean). Inline reader (deckhand_config needs no link dependency on this library).
// Value type; reentrant.
#include <string>

#include "config/toml_reader.h"

namespace deckhand::flight {

struct PilotConfig {
  bool enabled = false;
  std::string device = "/dev/ttyAMA1";  // the receiver's SBUS output (inverted by hardware)
  int arm_channel = 5;                  // 1-based receiver channels; 0 = not used
  int engage_channel = 6;
  int land_channel = 7;
  double switch_high_us = 1700.0;
  double override_threshold = 0.2;  // normalised stick units (full throw = 1)
  double override_time_s = 0.2;
  double timeout_ms = 200.0;
};

inline PilotConfig read_pilot_config(TableReader& t) {
  PilotConfig c;
  c.enabled = t.boolean_or("enabled", c.enabled);
  c.device = t.string_or("device", c.device);
  if (c.device.empty()) {
    t.fail("device", "must name the receiver's serial port");
  }
  c.arm_channel = static_cast<int>(t.integer_or("arm_channel", c.arm_channel, 0, 16));
  c.engage_channel = static_cast<int>(t.integer_or("engage_channel", c.engage_channel, 0, 16));
  c.land_channel = static_cast<int>(t.integer_or("land_channel", c.land_channel, 0, 16));
  if (c.engage_channel == 0) {
    t.fail("engage_channel", "the pilot needs an engage switch (1..16)");
  }
  c.switch_high_us = t.number_or("switch_high_us", c.switch_high_us, 900.0, 2100.0);
  c.override_threshold = t.number_or("override_threshold", c.override_threshold, 0.01, 2.0);
  c.override_time_s = t.number_or("override_time_s", c.override_time_s, 0.0, 5.0);
  c.timeout_ms = t.number_or("timeout_ms", c.timeout_ms, 20.0, 5000.0);
  t.finish();
  return c;
}

}  // namespace deckhand::flight
