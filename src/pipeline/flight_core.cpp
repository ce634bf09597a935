#include "pipeline/flight_core.h"

#include <algorithm>

namespace deckhand::pipeline {

using flight::FlightMode;

FlightCore::FlightCore(const DaemonConfig& config, LogChannel* log)
    : flight_config_(config.flight),
      state_(config.ekf, log),
      modes_(config.flight, config.realtime.bench_mode, log),
      controller_(config.control),
      pilot_(config.pilot, config.ppm),
      last_sticks_(StickCommand::neutral(config.control.hover_collective)) {}

void FlightCore::add_imu(const est::ImuSample& s) noexcept {
  newest_imu_ns_ = std::max(newest_imu_ns_, s.t_ns);
  state_.add_imu(s);
}

bool FlightCore::add_vision(const VisionMeasurement& m) noexcept {
  state_.add_vision(m);
  if (!m.ok()) {
    return false;
  }
  newest_capture_ns_ = m.t_capture_ns;
  return true;
}

bool FlightCore::flying(FlightMode mode) noexcept {
  return mode == FlightMode::kHover || mode == FlightMode::kDescend || mode == FlightMode::kLand ||
         mode == FlightMode::kTargetLost || mode == FlightMode::kFailsafe;
}

control::Setpoint FlightCore::setpoint_for(FlightMode mode, std::int64_t now_ns) noexcept {
  const double dt =
      last_setpoint_ns_ > 0 ? static_cast<double>(now_ns - last_setpoint_ns_) * 1e-9 : 0.0;
  last_setpoint_ns_ = now_ns;
  const FlightConfig& f = flight_config_;
  control::Setpoint sp;
  sp.yaw_rad = 0.0;
  switch (mode) {
    case FlightMode::kHover:
      descent_z_m_ = -f.hover_height_m;
      sp.p_T = Vec3(0.0, 0.0, descent_z_m_);
      break;
    case FlightMode::kDescend:
      descent_z_m_ = std::min(descent_z_m_ + f.descent_speed_m_s * dt, -f.land_height_m);
      sp.p_T = Vec3(0.0, 0.0, descent_z_m_);
      sp.vz_m_s = descent_z_m_ < -f.land_height_m ? f.descent_speed_m_s : 0.0;
      break;
    case FlightMode::kLand:
      descent_z_m_ = std::min(descent_z_m_ + f.land_speed_m_s * dt, 0.0);
      sp.p_T = Vec3(0.0, 0.0, descent_z_m_);
      sp.vz_m_s = f.land_speed_m_s;
      break;
    case FlightMode::kTargetLost:  // coast: the set-point stays where it was
      sp.p_T = Vec3(0.0, 0.0, descent_z_m_);
      break;
    case FlightMode::kFailsafe:
      sp.hold_position = false;
      if (f.failsafe == FailsafeAction::kClimb) {
        descent_z_m_ =
            std::max(descent_z_m_ - f.climb_speed_m_s * dt, -(f.hover_height_m + f.climb_height_m));
      }
      sp.p_T = Vec3(0.0, 0.0, descent_z_m_);
      break;
    default: break;
  }
  return sp;
}

CoreCommand FlightCore::step(std::int64_t now_ns, const flight::PilotFrame* pilot,
                             OperatorRequests ops, bool realtime_ok) noexcept {
  const est::NavState& nav = state_.nav();
  flight::FlightInputs in;
  in.t_ns = now_ns;
  if (pilot != nullptr) {
    pilot_.apply(*pilot, now_ns, last_sticks_, was_flying_, in);
  } else {
    in.arm_request = ops.arm;
    in.engage_request = ops.engage;
    in.land_request = ops.land;
  }
  in.realtime_ok = realtime_ok;
  in.imu_age_ns = std::max<std::int64_t>(0, now_ns - newest_imu_ns_);
  modes_.step(in, nav);

  CoreCommand out;
  out.mode = modes_.mode();
  if (flying(out.mode)) {
    if (!was_flying_) {
      controller_.reset(nav, last_sticks_);  // bumpless from the hover collective
      last_setpoint_ns_ = 0;
      descent_z_m_ = -flight_config_.hover_height_m;
    }
    last_sticks_ = controller_.step(nav, setpoint_for(out.mode, now_ns));
    out.valid = true;
    out.sticks =
        Sticks{last_sticks_.collective, last_sticks_.roll, last_sticks_.pitch, last_sticks_.yaw};
  }
  was_flying_ = flying(out.mode);
  return out;
}

}  // namespace deckhand::pipeline
