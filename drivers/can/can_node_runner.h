#pragma once
// `deckhand can node`: CanRangeLink (the node the daemon's dh-can runs too) stepped until a count
// or a duration, printing each range measurement as CSV and each bus problem as a line.
// Thread-bound.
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
  std::uint64_t status_sent = 0;  // NodeStatus transfers made
  std::uint64_t frames_sent = 0;  // frames the socket accepted
  std::uint64_t send_failures = 0;
  std::uint64_t bus_off_events = 0;
  std::uint64_t link_down_events = 0;  // the interface went down (ENETDOWN); the node waits
  CanStatus open_status = CanStatus::kOk;
};

inline constexpr const char* kRangeCsvHeader =
    "t_ns,source_node,sensor_id,sensor_type,reading,range_m,field_of_view_rad";

// Runs until count/duration; `out` gets the CSV (header first), `err` one line per problem.
// Exit status: 0 done, 1 socket failure, 2 cannot open the interface. Bus-off, error frames and
// the interface going down are reported and lived through.
int run_can_node(const CanNodeRunOptions& o, std::FILE* out, std::FILE* err,
                 CanNodeSummary* summary = nullptr);

}  // namespace deckhand::can
