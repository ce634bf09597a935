#pragma once
// can-utils' log format (candump -L, read by canplayer and log2long):
//   (1700000000.123456) vcan0 1C0A5A2A#0102030405
// extended IDs as 8 hex digits, standard ones as 3; data as hex pairs. Reentrant.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "dronecan/can_frame.h"

namespace deckhand::dronecan {

std::string format_candump_line(const CanFrame& f, double t_s, std::string_view iface);
// Parses one line; on failure returns nullopt and sets `error` to what is wrong (with the
// column), so callers can report FILE:LINE.
std::optional<CanFrame> parse_candump_line(std::string_view line, std::string& error);
// The "ID#DATA" part alone, as cansend takes it.
std::string format_cansend_arg(const CanFrame& f);

}  // namespace deckhand::dronecan
