#pragma once
// LANDING_TARGET from one camera frame's measurement, in the form the autopilot takes
// (docs/autopilot.md). `t_B` is the target's centre in the body frame (FRD) at the frame's
// capture time, `time_usec` that capture time in the autopilot's clock.
//
//   kArduPilot          BODY_FRD (12), position_valid 0: angle_x = atan2(y, z),
//                       angle_y = −atan2(x, z), distance = |t_B| (AC_PrecLand reads the line of
//                       sight as (−tan angle_y, tan angle_x, 1)); x/y/z filled as well.
//   kArduPilotPosition  BODY_FRD (12), position_valid 1: x/y/z = t_B, distance = |t_B|.
//   kPx4                LOCAL_NED (1), position_valid 1: x/y/z = the target in the autopilot's
//                       local frame = its local position + R_NB · t_B at the capture time
//                       (PX4's landing_target_estimator takes only this form).
//
// Reentrant.
#include <cstdint>

#include "geometry/pose.h"
#include "telemetry/mavlink_messages.h"
#include "telemetry/telemetry_config.h"

namespace deckhand::telemetry {

// The autopilot's own view of the vehicle at the capture time (PX4 form only).
struct VehicleInLocal {
  Mat3 R_NB = Mat3::Identity();
  Vec3 p_N = Vec3::Zero();
};

struct LandingTargetSettings {
  LandingTargetForm form = LandingTargetForm::kArduPilot;
  std::uint8_t target_num = 0;
  double target_size_m = 0.26;  // for size_x/size_y
};

// false (and `out` untouched) when t_B is not a usable target: not finite, or not below the
// camera (z ≤ 0: no autopilot accepts it).
bool make_landing_target(const Vec3& t_B, std::uint64_t time_usec, const LandingTargetSettings& c,
                         const VehicleInLocal& vehicle, LandingTarget& out) noexcept;

// The target's centre in the body frame from a vision pose (body in the target frame T).
inline Vec3 target_in_body(const Pose& target_from_body) {
  return target_from_body.R.transpose() * (-target_from_body.p);
}

}  // namespace deckhand::telemetry
