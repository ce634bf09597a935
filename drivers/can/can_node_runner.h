#pragma once
// The DroneCAN node's socket loop: NodeStatus out at its period, range measurements in, bus-off
// and interface-down handled by backing off the sends (reported, retried) while still
// receiving. Used by `deckhand can node` (printing CSV) and, later, by the daemon's CAN thread
// (handing readings to the EKF through `on_range`). Thread-bound.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

#include "drivers/can/can_socket.h"
#include "dronecan/can_config.h"
#include "dronecan/node.h"

namespace deckhand::can {

struct CanNodeRunOptions {
  dronecan::CanConfig config;
  std::uint64_t count = 0;  // stop after this many valid range measurements (0: no limit)
  double duration_s = 0;    // stop after this long (0: no limit)
};

struct CanNodeSummary {
  std::uint64_t ranges = 0;
  std::uint64_t status_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t bus_off_events = 0;
  CanStatus open_status = CanStatus::kOk;
};

inline constexpr const char* kRangeCsvHeader =
    "t_ns,source_node,sensor_id,sensor_type,reading,range_m,field_of_view_rad";

// Runs until count/duration; `out` gets the CSV (header first), `err` one line per problem.
// Exit status: 0 done, 1 bus problem, 2 cannot open the interface.
int run_can_node(const CanNodeRunOptions& o, std::FILE* out, std::FILE* err,
                 CanNodeSummary* summary = nullptr);

}  // namespace deckhand::can
