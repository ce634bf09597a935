#pragma once
// The SITL's truth position below SIM_STATE's 1e-7° quantum. SIM_STATE carries the position as
// lat_int/lon_int, ArduPilot's (int32_t)(degrees · 1e7): truncated toward zero, 1.11 cm of
// latitude and 0.91 cm of longitude at Canberra (its float lat/lon are coarser still). A camera
// rendered from it jumps by a centimetre at a time while the vehicle glides — the vision then
// "measures" steps the IMU does not see (the companion EKF refused such poses, NIS 20–50) — and
// sits half a quantum off the truth on average (north of it and west of it there), which every
// touchdown figure carried. Its velocity (vn, ve) is exact: the smoother integrates it
// (trapezoid, on the autopilot's clock) and pins the integral to the centres of the cells the
// samples name by an exponentially weighted mean of their difference over kTauS — the cells'
// rounding averages out as the vehicle crosses them, and at rest the estimate settles on the
// cell's centre — never more than half a quantum outside the sample's own cell. A gap or a clock
// step starts over. Allocation-free.
#include <cstdint>

#include "companion/geodetic.h"
#include "geometry/pose.h"
#include "telemetry/mavlink_messages.h"

namespace deckhand::companion {

class TruthSmoother {
 public:
  static constexpr double kTauS = 2.0;     // the weighted mean's time constant
  static constexpr double kMaxGapS = 0.5;  // a longer gap (or a clock step) starts over

  // One SIM_STATE at `t_remote_ns` (the autopilot's clock; 0 or non-increasing: start over).
  // Returns the correction [m, north and east] to add to its truncated position.
  Vec2 add(const telemetry::SimState& s, std::int64_t t_remote_ns) noexcept;
  void reset() noexcept { have_ = false; }
  Vec2 correction() const noexcept { return correction_; }

 private:
  bool have_ = false;
  GeoOrigin origin_;
  std::int64_t t_prev_ns_ = 0;
  Vec2 v_prev_ = Vec2::Zero();
  Vec2 integral_ = Vec2::Zero();  // ∫ v dt since the start
  Vec2 offset_ = Vec2::Zero();    // weighted mean of (cell centre − integral)
  Vec2 correction_ = Vec2::Zero();
};

}  // namespace deckhand::companion
