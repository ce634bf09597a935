#pragma once
// Geodetic positions (1e-7 degree integers, as MAVLink carries them) → north/east/down metres
// from an origin, on the WGS-84 ellipsoid's local radii (exact to well under a millimetre over
// the few hundred metres a landing spans). And the simulator's truth (SIM_STATE) as a pose.
// Reentrant.
#include <cstdint>

#include "geometry/pose.h"
#include "telemetry/mavlink_messages.h"

namespace deckhand::companion {

struct GeoOrigin {
  std::int32_t lat_e7 = 0;
  std::int32_t lon_e7 = 0;
  double alt_m = 0.0;  // AMSL; down is measured from here
};

Vec3 ned_from_geodetic(const GeoOrigin& origin, std::int32_t lat_e7, std::int32_t lon_e7,
                       double alt_m);

// The vehicle's true state from SIM_STATE, in NED from `origin`.
struct TruthState {
  Vec3 p_N = Vec3::Zero();  // body origin [m]
  Mat3 R_NB = Mat3::Identity();
  Vec3 v_N = Vec3::Zero();
  Vec3 omega_B = Vec3::Zero();  // [rad/s]
};
// `fix_NE` [m] is added to its north/east: the sub-quantum correction of TruthSmoother.
TruthState truth_from_sim_state(const telemetry::SimState& s, const GeoOrigin& origin,
                                const Vec2& fix_NE = Vec2::Zero());

// Where the landing target stands: its centre on the ground (NED from the origin) and the
// heading of its x axis.
struct TargetPlacement {
  Vec3 p_N = Vec3::Zero();
  double yaw_rad = 0.0;
};

// The body pose in the target frame T (SPEC §1: what a perfect vision estimator measures), and
// the same extrapolated by `dt_s` at the truth's velocity and body rate (motion blur).
Pose target_from_body(const TruthState& truth, const TargetPlacement& target);
Pose target_from_body_after(const TruthState& truth, const TargetPlacement& target, double dt_s);

}  // namespace deckhand::companion
