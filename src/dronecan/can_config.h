#pragma once
// [can] section of the daemon config. Header-only so deckhand_config reads it without linking
// the codec (no library cycle). Value type; reentrant.
#include <cstdint>
#include <string>

#include "config/toml_reader.h"

namespace deckhand::dronecan {

struct CanConfig {
  bool enabled = false;
  std::string iface = "can0";
  std::uint8_t node_id = 42;          // 1..127, unique on the bus
  std::uint8_t status_priority = 24;  // NodeStatus priority, 0 (highest) .. 31
  double status_period_ms = 1000.0;   // DSDL: 2..1000 ms
  // Only range readings from this sensor_id are used; -1 = any.
  int range_sensor_id = -1;
  double range_timeout_ms = 500.0;   // older readings are stale for the EKF
  double bus_off_retry_ms = 1000.0;  // after bus-off / ENETDOWN, retry sending after this
};

inline CanConfig read_can_config(TableReader& t) {
  CanConfig c;
  c.enabled = t.boolean_or("enabled", c.enabled);
  c.iface = t.string_or("iface", c.iface);
  if (c.iface.empty() || c.iface.size() > 15) {
    t.fail("iface", "interface name must be 1..15 characters");
  }
  c.node_id = static_cast<std::uint8_t>(t.integer_or("node_id", c.node_id, 1, 127));
  c.status_priority =
      static_cast<std::uint8_t>(t.integer_or("status_priority", c.status_priority, 0, 31));
  c.status_period_ms = t.number_or("status_period_ms", c.status_period_ms, 2.0, 1000.0);
  c.range_sensor_id = static_cast<int>(t.integer_or("range_sensor_id", c.range_sensor_id, -1, 255));
  c.range_timeout_ms = t.number_or("range_timeout_ms", c.range_timeout_ms, 1.0, 60000.0);
  c.bus_off_retry_ms = t.number_or("bus_off_retry_ms", c.bus_off_retry_ms, 10.0, 60000.0);
  t.finish();
  return c;
}

}  // namespace deckhand::dronecan
