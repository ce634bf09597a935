#pragma once
// Geodetic positions (1e-7 degree integers, as MAVLink carries them) → north/east/down metres
// from an origin, on the WGS-84 ellipsoid's local radii (exact to well under a millimetre over
// the few hundred metres a landing spans). The simulator's position from SIM_STATE, to the
// millimetre (SitlPositionDecoder), and its truth as a pose. Reentrant but for the decoder
// (thread-bound to its one caller).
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

// ArduPilot's SITL (libraries/SITL, AP_Common/Location at the commit shared/ardupilot/README.md
// names) turns the physics' offset from its origin O (north n, east e, down d) into the Location
// it reports: lat = O.lat + trunc(n · k), lng = O.lng + trunc(e · k / cos(O.lat + dlat/2)),
// k = 1e7 / (6378100 m · π/180) per metre (a sphere, not WGS-84), alt = trunc(O.alt_cm − 100 d)
// cm; SIM_STATE carries (int32_t)(lat · 1e-7 · 1e7), which the double round trip can put one
// unit toward zero, and the altitude in metres. So the integers alone are 1.1 cm north, 0.9 cm
// east and 1 cm down coarse, and biased toward the origin: a step a precision landing notices.
// The decoder recovers the cell each value allows and dead-reckons SIM_STATE's own velocity (the
// physics' truth) inside it; at each crossing of a cell boundary the position is exact, so in
// flight it follows the physics to the millimetre (never farther than the cell). The first
// SIM_STATE is taken as the vehicle at rest at the origin, as the SITL starts.
class SitlPositionDecoder {
 public:
  // Metres per 1e-7 degree of latitude in the SITL's model (LOCATION_SCALING_FACTOR).
  static constexpr double kMetresPerE7 = 0.011131884502145034;

  // One SIM_STATE and its time on the simulator's clock [s].
  void update(const telemetry::SimState& s, double t_s) noexcept;
  bool valid() const noexcept { return have_; }
  // NED [m] from the origin (its altitude: the first SIM_STATE's, to the centimetre).
  const Vec3& p_N() const noexcept { return p_; }
  // What the integers alone give (each cell's lower bound in magnitude), for comparison.
  const Vec3& raw_p_N() const noexcept { return raw_; }

 private:
  bool have_ = false;
  std::int32_t lat0_ = 0, lon0_ = 0, alt0_cm_ = 0;
  Vec3 p_ = Vec3::Zero(), raw_ = Vec3::Zero();
  Vec3 v_ = Vec3::Zero();
  double t_s_ = 0;
};

// The vehicle's true state from SIM_STATE, in NED from `origin`.
struct TruthState {
  Vec3 p_N = Vec3::Zero();  // body origin [m]
  Mat3 R_NB = Mat3::Identity();
  Vec3 v_N = Vec3::Zero();
  Vec3 omega_B = Vec3::Zero();  // [rad/s]
};
TruthState truth_from_sim_state(const telemetry::SimState& s, const GeoOrigin& origin);
// The same with the position from a SitlPositionDecoder (NED from the SITL's origin).
TruthState truth_from_sim_state(const telemetry::SimState& s, const Vec3& p_N);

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
