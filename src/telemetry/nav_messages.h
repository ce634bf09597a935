#pragma once
// The estimate as MAVLink messages. Frames: deckhand's T is NED-like (z down); LOCAL_NED
// messages rotate it by the target's heading in the autopilot's local frame
// (telemetry.target_heading_deg). Reentrant.
#include "estimation/nav_state.h"
#include "telemetry/mavlink.h"
#include "telemetry/telemetry_config.h"

namespace deckhand::telemetry {

// PX4: LOCAL_NED, position_valid = 1, x/y/z = target position in the local frame, i.e. the
// vehicle's local position (from the autopilot; zero when unknown, then x/y/z are relative)
// plus the vehicle→target vector rotated into local NED.
LandingTarget landing_target_px4(const est::NavState& nav, const TelemetryConfig& c,
                                 std::uint64_t time_usec, const Vec3& vehicle_local_ned);
// ArduPilot: BODY_FRD, angle_x/angle_y as AC_PrecLand reads them (angle_x about the image x
// axis = body y, angle_y = body −x), distance = |target in body| > 0, x/y/z in BODY_FRD.
LandingTarget landing_target_ardupilot(const est::NavState& nav, const TelemetryConfig& c,
                                       std::uint64_t time_usec);
Attitude attitude_message(const est::NavState& nav, std::uint32_t time_boot_ms);
LocalPositionNed local_position_message(const est::NavState& nav, const TelemetryConfig& c,
                                        std::uint32_t time_boot_ms);

}  // namespace deckhand::telemetry
