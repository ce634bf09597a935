#include "pipeline/flight_core.h"

#include <algorithm>
#include <cmath>

namespace deckhand::pipeline {

using flight::FlightMode;

namespace {
constexpr double kPressBelowDeckM = 0.3;  // how far below the estimated deck LAND keeps going
constexpr double kDescendPastLandHeightM = 0.03;
// LAND's set-point leads the vehicle down by at most this long at land speed (or this far).
constexpr double kLandLeadS = 1.5;
constexpr double kLandLeadMinM = 0.15;
constexpr double kTrimTauS = 1.0;           // the hover-collective trim's low-pass
constexpr double kSpecificForceTauS = 0.1;  // the accelerometer's stillness low-pass
// Resting: the specific force within this fraction of g. A flying vehicle at the "pressing"
// collective (touchdown_collective_drop under its trim, ~25 % less thrust) reads ~0.75 g.
constexpr double kRestingForceFraction = 0.08;
// LAND's blind cap sinks this much collective a second below the trim, down to this far below
// the land detector's "pressing" line.
constexpr double kBlindCapSinkPerS = 0.02;
constexpr double kBlindCapBelowPressing = 0.03;

double lowpass_step(double y, double x, std::int64_t dt_ns, double tau_s) noexcept {
  const double dt = std::clamp(static_cast<double>(dt_ns) * 1e-9, 0.0, tau_s);
  return y + (x - y) * (dt / tau_s);
}
}  // namespace

FlightCore::FlightCore(const DaemonConfig& config, LogChannel* log)
    : flight_config_(config.flight),
      deck_config_(config.deck_motion),
      gravity_m_s2_(config.ekf.gravity_m_s2),
      failsafe_velocity_sigma_m_s_(config.control.failsafe_velocity_sigma_m_s),
      trim_collective_(config.control.hover_collective),
      specific_force_lp_m_s2_(config.ekf.gravity_m_s2),
      state_(config.ekf, log),
      deck_(config.deck_motion),
      modes_(config.flight, config.realtime.bench_mode, log),
      controller_(config.control),
      drag_(config.control.xy_drag_cutoff_hz, config.control.xy_drag_limit_m_s2),
      drag_feedforward_(config.control.xy_drag_feedforward),
      view_lean_(config.control.view_lean && config.control.xy_drag_feedforward),
      view_lean_tau_s_(config.control.view_lean_tau_s),
      bias_in_target_axes_(config.ekf.filter == FilterKind::kPerAxis),
      pilot_(config.pilot, config.ppm),
      last_sticks_(StickCommand::neutral(config.control.hover_collective)) {}

void FlightCore::add_imu(const est::ImuSample& s) noexcept {
  newest_imu_ns_ = std::max(newest_imu_ns_, s.t_ns);
  if (std::isfinite(s.accel_m_s2.squaredNorm()) && s.t_ns > last_imu_lp_ns_) {
    const std::int64_t dt = last_imu_lp_ns_ == 0 ? 0 : s.t_ns - last_imu_lp_ns_;
    specific_force_lp_m_s2_ =
        lowpass_step(specific_force_lp_m_s2_, s.accel_m_s2.norm(), dt, kSpecificForceTauS);
    last_imu_lp_ns_ = s.t_ns;
  }
  if (s.has_attitude) {
    deck_.add_attitude(s.t_ns, s.attitude);
  }
  state_.add_imu(s);
  const est::NavState& nav = state_.nav();
  if (drag_feedforward_ && nav.valid()) {
    const Vec3 bias_B =
        bias_in_target_axes_ ? Vec3(nav.R_TB.transpose() * nav.accel_bias) : nav.accel_bias;
    drag_.add(s.t_ns, s.accel_m_s2, bias_B, nav.R_TB);
  }
}

bool FlightCore::add_vision(const VisionMeasurement& m) noexcept {
  if (!deck_config_.moving || !m.ok()) {
    state_.add_vision(m);
  } else {
    VisionMeasurement level;
    if (!deck_.level(m, level)) {
      ++vision_unlevelled_;
      return false;
    }
    state_.add_vision(level);
  }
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
  const double step_m = f.approach_speed_m_s * dt;
  if (mode != FlightMode::kTargetLost && mode != FlightMode::kFailsafe) {
    const double off = setpoint_xy_.norm();
    setpoint_xy_ = off <= step_m ? Vec2::Zero() : Vec2(setpoint_xy_ * (1.0 - step_m / off));
  }
  switch (mode) {
    case FlightMode::kHover:  // back down to the hover height after a climb, as fast as across
      descent_z_m_ = descent_z_m_ < -f.hover_height_m
                         ? std::min(descent_z_m_ + step_m, -f.hover_height_m)
                         : -f.hover_height_m;
      break;
    case FlightMode::kDescend: {
      // A little past the land height: a set-point stopping exactly on it leaves the vehicle
      // creeping toward the threshold for seconds before LAND.
      const double floor_z = -(f.land_height_m - kDescendPastLandHeightM);
      descent_z_m_ = std::min(descent_z_m_ + f.descent_speed_m_s * dt, floor_z);
      sp.vz_m_s = descent_z_m_ < floor_z ? f.descent_speed_m_s : 0.0;
      break;
    }
    case FlightMode::kLand:
      // On a moving deck the final descent waits, at the height it reached, for a lull that
      // will outlast it; once begun it is not stopped (hovering low over a deck that pitches up
      // is worse than arriving).
      if (!final_descent_ && (!deck_config_.moving || lull_ahead(now_ns, -descent_z_m_))) {
        final_descent_ = true;
      }
      if (final_descent_) {
        // On past the deck the estimate believes in: the last decimetres are blind, and a
        // set-point that stops at the estimated surface would hover on a wrong estimate instead
        // of pressing on (which is what the land detector recognises).
        descent_z_m_ = std::min(descent_z_m_ + f.land_speed_m_s * dt, kPressBelowDeckM);
        // ... but, while the height is measured, never far below the vehicle: where it did not
        // follow (a deck that heaved away under a blind descent), a set-point left a metre
        // below would drive it down hard the moment the marker is seen again.
        // Blind (the estimate coasting on the IMU), the set-point rides that lead below the
        // estimate: a steady descent at land speed whatever the estimate's drift, down to the
        // contact the land detector recognises.
        const double lead_m = std::max(kLandLeadMinM, f.land_speed_m_s * kLandLeadS);
        const double led_z = state_.nav().p_TB.z() + lead_m;
        descent_z_m_ = height_measured(state_.nav()) ? std::min(descent_z_m_, led_z) : led_z;
        sp.vz_m_s = f.land_speed_m_s;
      }
      break;
    case FlightMode::kTargetLost: break;  // coast: the set-point stays where it was
    case FlightMode::kFailsafe: {
      sp.hold_position = false;
      const est::NavState& nav = state_.nav();
      sp.damp_velocity = nav.valid() && std::max(nav.sigma_v_m_s.x(), nav.sigma_v_m_s.y()) <=
                                            failsafe_velocity_sigma_m_s_;
      // Reacquired, the approach starts from where the vehicle is, not from the centre.
      setpoint_xy_ = state_.nav().p_TB.head<2>();
      if (f.failsafe == FailsafeAction::kClimb) {
        descent_z_m_ =
            std::max(descent_z_m_ - f.climb_speed_m_s * dt, -(f.hover_height_m + f.climb_height_m));
      }
      break;
    }
    default: break;
  }
  sp.p_T = Vec3(setpoint_xy_.x(), setpoint_xy_.y(), descent_z_m_);
  if (drag_feedforward_ && (sp.hold_position || sp.damp_velocity)) {
    sp.accel_ff_T = -drag_.estimate_T();
  }
  if (view_lean_) {
    // The wind's lean, not the gusts': the set-point would follow every gust at h/g.
    const double k = std::clamp(dt / view_lean_tau_s_, 0.0, 1.0);
    lean_accel_T_ += k * (-drag_.estimate_T() - lean_accel_T_);
    if (sp.hold_position) {
      // Upwind by h·tan(tilt) ≈ h·a/g: the camera, tilted downwind with the body, then looks
      // at the target. At the deck the lean is gone.
      const double h = std::max(0.0, -state_.nav().p_TB.z());
      sp.p_T.head<2>() += (h / gravity_m_s2_) * lean_accel_T_;
    }
  }
  return sp;
}

bool FlightCore::lull_ahead(std::int64_t now_ns, double height_m) const noexcept {
  const double descent_s =
      std::max(0.0, height_m) / flight_config_.land_speed_m_s + deck_config_.lull_margin_s;
  // The bound grows with the wait in LAND (DeckMotionConfig::lull_patience_s).
  const double waited_s = 1e-9 * static_cast<double>(now_ns - modes_.mode_since_ns());
  const double p = deck_config_.lull_patience_s;
  const double growth = p > 0.0 ? std::clamp((waited_s - p) / p, 0.0, 1.0) : 0.0;
  return deck_.predicted_max_tilt_rad(now_ns, descent_s) <=
         deck_config_.touchdown_max_tilt_rad * (1.0 + growth);
}

bool FlightCore::height_measured(const est::NavState& nav) const noexcept {
  return nav.status == est::NavStatus::kTracking ||
         nav.since_deck_s() <= flight_config_.touchdown_time_s;
}

// The land detector: LAND ends when the vehicle has been still for touchdown_time_s, either
// where a measured estimate (vision or the deck plane) puts the deck or — the estimate having
// coasted through the blind last decimetres, on a deck that heaves — pressing on something the
// set-point says is further down.
bool FlightCore::touched_down(const est::NavState& nav, std::int64_t now_ns) noexcept {
  const FlightConfig& f = flight_config_;
  if (modes_.mode() != FlightMode::kLand || !final_descent_ || !nav.valid()) {
    touchdown_since_ns_ = -1;
    return false;
  }
  const bool still = std::abs(nav.v_T.z()) <= f.touchdown_speed_m_s;
  // Low where a measured height says so: a coasting estimate may put the deck where it is not
  // (a heaving deck moves under an IMU-only estimate: the vehicle was disarmed 16 cm above one
  // and fell), and then only contact counts.
  const bool low = height_measured(nav) && -nav.p_TB.z() <= f.touchdown_height_m;
  // Pressing: the height loop this far under hover collective cannot hold a flying vehicle up,
  // even in ground effect, so one that is not going down is resting on something. Only
  // descent counts against it — a coasting estimate that drifts up while the thrust is that
  // low is the estimate's error, not a climb.
  // Not going down: the estimate says so, or — a coasting estimate drifts with the
  // accelerometer's bias once the vision has gone, and on the deck it may drift down faster
  // than touchdown_speed — the accelerometer reads g, which a vehicle flying on that little
  // thrust cannot.
  const bool resting =
      std::abs(specific_force_lp_m_s2_ - gravity_m_s2_) <= kRestingForceFraction * gravity_m_s2_;
  const bool pressing = last_sticks_.collective <= trim_collective_ - f.touchdown_collective_drop &&
                        descent_z_m_ >= nav.p_TB.z() + f.touchdown_height_m &&
                        (nav.v_T.z() <= f.touchdown_speed_m_s || resting);
  if (!((still && low) || pressing)) {
    touchdown_since_ns_ = -1;
    return false;
  }
  if (touchdown_since_ns_ < 0) {
    touchdown_since_ns_ = now_ns;
  }
  return static_cast<double>(now_ns - touchdown_since_ns_) * 1e-9 >= f.touchdown_time_s;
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
  in.touchdown = in.touchdown || touched_down(nav, now_ns);
  in.imu_age_ns = std::max<std::int64_t>(0, now_ns - newest_imu_ns_);
  modes_.step(in, nav);

  CoreCommand out;
  out.mode = modes_.mode();
  if (flying(out.mode)) {
    if (!was_flying_) {
      controller_.reset(nav, last_sticks_);  // bumpless from the hover collective
      last_setpoint_ns_ = 0;
      descent_z_m_ = -flight_config_.hover_height_m;
      setpoint_xy_ = nav.p_TB.head<2>();
      final_descent_ = false;
      lean_accel_T_ = -drag_.estimate_T();  // the air as it is now, not from calm
    }
    last_sticks_ = controller_.step(nav, setpoint_for(out.mode, now_ns));
    const bool measured = height_measured(nav);
    if (out.mode != FlightMode::kLand || measured) {
      blind_since_ns_ = -1;
    }
    if (out.mode == FlightMode::kLand && !measured) {
      // No blind climb: an IMU-only estimate that has drifted below the deck asks the height
      // loop for a climb the vehicle does not need (a campaign run flew away at full collective
      // from a heaving deck). The last of the descent is held at most at the trim — this
      // vehicle's own hover collective: capped at the configured one, a vehicle 10 % heavier
      // than configured fell the blind last 0.3 m at 0.5 m/s (campaign-h1 runs 76 and 144).
      // And the cap sinks while blind (kBlindCapSinkPerS), to pressing and no further: a trim
      // learnt 1 % high, or ground effect under a heaving deck's blind descent, held a vehicle
      // whose estimate had drifted (the deck's heave rate frozen into it) hovering, then
      // climbing to 1.2 m in LAND (campaign-deck seed 1 run 8).
      if (blind_since_ns_ < 0) {
        blind_since_ns_ = now_ns;
      }
      const double blind_s = static_cast<double>(now_ns - blind_since_ns_) * 1e-9;
      const double cap = std::max(
          trim_collective_ - kBlindCapSinkPerS * blind_s,
          trim_collective_ - flight_config_.touchdown_collective_drop - kBlindCapBelowPressing);
      last_sticks_.collective = std::min(last_sticks_.collective, cap);
    } else if (measured && (out.mode == FlightMode::kHover || out.mode == FlightMode::kDescend)) {
      // Learnt in the air only: in LAND the height loop presses on the deck.
      const EulerZyx& att = nav.attitude;
      const double level =
          last_sticks_.collective * std::max(std::cos(att.roll_rad) * std::cos(att.pitch_rad), 0.5);
      trim_collective_ = lowpass_step(trim_collective_, level,
                                      last_trim_ns_ == 0 ? 0 : now_ns - last_trim_ns_, kTrimTauS);
    }
    last_trim_ns_ = now_ns;
    out.valid = true;
    out.sticks =
        Sticks{last_sticks_.collective, last_sticks_.roll, last_sticks_.pitch, last_sticks_.yaw};
  }
  was_flying_ = flying(out.mode);
  return out;
}

}  // namespace deckhand::pipeline
