#pragma once
// A checked frame (mavlink_parser.h) → the message it carries, as a value (std::variant: no
// allocation). Reentrant.
#include <variant>

#include "telemetry/mavlink_messages.h"
#include "telemetry/mavlink_parser.h"

namespace deckhand::telemetry {

using Message =
    std::variant<std::monostate, Heartbeat, SysStatus, Attitude, AttitudeQuaternion, HighresImu,
                 ScaledImu, LocalPositionNed, GlobalPositionInt, DistanceSensor, EkfStatusReport,
                 StatusText, SimState, CommandAck, Timesync, ExtendedSysState, LandingTarget,
                 CommandLong, SetPositionTargetLocalNed, ParamSet>;

// std::monostate for a message deckhand knows the checksum of but does not read (SYSTEM_TIME).
Message decode(const Frame& frame) noexcept;

// One message from its zero-filled payload (at least M::kInfo.length bytes).
template <class M>
M decode_as(std::span<const std::uint8_t> payload) noexcept {
  M m{};
  PayloadReader r(payload);
  m.fields(r);
  return m;
}

}  // namespace deckhand::telemetry
