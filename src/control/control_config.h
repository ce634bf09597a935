#pragma once
// [control] section: loop gains with their units, limits, and the assumption about the
// vehicle's own stabilisation. SI units in the struct; degrees where a person reads them in the
// file. The reader is inline so deckhand_config needs no link dependency on this library.
// Value type; reentrant.
#include <cstdint>

#include "config/toml_reader.h"
#include "geometry/pose.h"

namespace deckhand {

// What the aircraft's own flight controller does with the roll/pitch sticks.
enum class Stabilisation : std::uint8_t {
  kRate,   // stick = body rate (gyro/acro mode): deckhand closes the attitude loop (K_θ, K_φ)
  kAngle,  // stick = attitude (self-levelling): the attitude loop is the vehicle's own
};

struct LeadGains {
  double gain = 0.0;        // DC gain K
  double zero_rad_s = 1.0;  // lead zero z
  double pole_rad_s = 1.0;  // lead pole p (> z)
};

struct ControlConfig {
  double loop_rate_hz = 200.0;  // the rate step() is called at (the IMU rate)
  Stabilisation stabilisation = Stabilisation::kRate;
  double hover_collective = 0.5;  // collective that holds altitude level
  double collective_min = 0.05;
  double collective_max = 0.95;
  double max_tilt_rad = deg_to_rad(15.0);          // roll/pitch set-point limit
  double stick_full_rate_rad_s = deg_to_rad(200);  // rate mode: full stick = this body rate
  double stick_full_angle_rad = deg_to_rad(30.0);  // angle mode: full stick = this angle
  double stick_full_yaw_rate_rad_s = deg_to_rad(150.0);
  double stick_slew_per_s = 8.0;       // roll/pitch/yaw stick travel per second (full = 1)
  double collective_slew_per_s = 2.0;  // collective travel per second

  // x–θ and y–φ: lead from position error [m] to acceleration [m/s²] ...
  LeadGains position{1.2, 0.6, 8.0};
  double max_horizontal_accel_m_s2 = 2.5;
  // Optional integral on the position error [(m/s²)/(m·s)]: off on a level target, where the
  // estimated attitude is vision's and level means level; on a moving deck the level frame
  // rests on the IMU's own attitude, whose offset of a few tenths of a degree the lead alone
  // would answer with a standing error of g·offset/K (≈ 5 cm at 0.35°).
  double xy_ki_per_s3 = 0.0;
  double xy_integral_limit_m_s2 = 0.5;
  // Feed the air's force forward (control/disturbance_observer.h): the accelerometer's body x/y
  // specific force is drag, cancelled as it comes instead of after it has moved the vehicle.
  bool xy_drag_feedforward = false;
  double xy_drag_cutoff_hz = 2.0;   // its low-pass
  double xy_drag_limit_m_s2 = 2.0;  // the most it answers
  // With no position to hold (FAILSAFE) but a velocity the estimator still vouches for (every
  // horizontal σ under failsafe_velocity_sigma_m_s): the velocity is damped at this rate [1/s]
  // (and the air's force fed forward with drag_feedforward) instead of flying level, which in
  // a 4 m/s wind blew the vehicle out of the camera's view for good. Off (0: level) by
  // default: with the default [ekf]'s noisy IMU the coasting velocity is 2–3σ wrong after a
  // second (target-loss.toml), and damping it flies the vehicle away; with a calibrated MEMS
  // unit (the campaign scenarios) it is within its σ.
  double failsafe_velocity_gain_per_s = 0.0;
  double failsafe_velocity_sigma_m_s = 0.15;
  // Lean into the wind with the camera on the target (needs drag_feedforward): holding station
  // in wind the vehicle tilts into it and its downward camera looks downwind, by h·tan(tilt) —
  // at 2.5 m in a 4.6 m/s wind 0.38 m, past the edge of cam-pelican's narrow axis for an H
  // there. The set-point moves upwind by h·a/g (a: the air's force, low-passed over
  // view_lean_tau_s) so the camera's axis, not the body's, points at the target; it shrinks to
  // nothing with the height.
  bool view_lean = false;
  double view_lean_tau_s = 2.0;
  // ... and (rate mode) lead from attitude error [rad] to body rate [rad/s].
  LeadGains attitude{8.0, 15.0, 60.0};

  // z: PID from altitude error [m] to vertical acceleration [m/s²]; closed-loop poles at
  // s = −2.5 (triple) on the double integrator, set-point pre-filtered (see the controller).
  double z_kp_per_s2 = 18.75;
  double z_ki_per_s3 = 15.6;
  double z_kd_per_s = 7.5;
  double z_integral_limit_m_s2 = 3.0;
  double max_vertical_accel_m_s2 = 4.0;

  // Yaw: PID from yaw error [rad] to yaw rate [rad/s].
  double yaw_kp_per_s = 2.5;
  double yaw_ki_per_s2 = 0.3;
  double yaw_kd = 0.0;
  double yaw_integral_limit_rad_s = deg_to_rad(20.0);
  double max_yaw_rate_rad_s = deg_to_rad(90.0);
};

namespace detail {
inline LeadGains read_lead(TableReader& t, const LeadGains& d, const char* gain_key) {
  LeadGains g;
  g.gain = t.number_or(gain_key, d.gain, 0.0, 1000.0);
  g.zero_rad_s = t.number_or("lead_zero_rad_s", d.zero_rad_s, 1e-3, 1000.0);
  g.pole_rad_s = t.number_or("lead_pole_rad_s", d.pole_rad_s, 1e-3, 1000.0);
  if (g.pole_rad_s < g.zero_rad_s) {
    t.fail("lead_pole_rad_s", "must not be below lead_zero_rad_s (that would be a lag)");
  }
  t.finish();
  return g;
}
}  // namespace detail

// Reads [control] (sub-tables [control.xy], [control.attitude], [control.z], [control.yaw]).
inline ControlConfig read_control_config(TableReader& t) {
  ControlConfig c;
  c.loop_rate_hz = t.number_or("loop_rate_hz", c.loop_rate_hz, 10.0, 2000.0);
  c.stabilisation = t.choice_or("stabilisation", "rate", {"rate", "angle"}) == "angle"
                        ? Stabilisation::kAngle
                        : Stabilisation::kRate;
  c.hover_collective = t.number_or("hover_collective", c.hover_collective, 0.05, 0.95);
  c.collective_min = t.number_or("collective_min", c.collective_min, 0.0, 1.0);
  c.collective_max = t.number_or("collective_max", c.collective_max, 0.0, 1.0);
  if (!(c.collective_min < c.hover_collective && c.hover_collective < c.collective_max)) {
    t.fail("hover_collective", "must lie strictly between collective_min and collective_max");
  }
  c.max_tilt_rad = deg_to_rad(t.number_or("max_tilt_deg", rad_to_deg(c.max_tilt_rad), 1.0, 45.0));
  c.stick_full_rate_rad_s = deg_to_rad(
      t.number_or("stick_full_rate_deg_s", rad_to_deg(c.stick_full_rate_rad_s), 10.0, 2000.0));
  c.stick_full_angle_rad = deg_to_rad(
      t.number_or("stick_full_angle_deg", rad_to_deg(c.stick_full_angle_rad), 5.0, 80.0));
  c.stick_full_yaw_rate_rad_s = deg_to_rad(t.number_or(
      "stick_full_yaw_rate_deg_s", rad_to_deg(c.stick_full_yaw_rate_rad_s), 10.0, 2000.0));
  c.stick_slew_per_s = t.number_or("stick_slew_per_s", c.stick_slew_per_s, 0.1, 1000.0);
  c.collective_slew_per_s =
      t.number_or("collective_slew_per_s", c.collective_slew_per_s, 0.1, 1000.0);
  if (auto xy = t.optional_table("xy")) {
    c.max_horizontal_accel_m_s2 =
        xy->number_or("max_accel_m_s2", c.max_horizontal_accel_m_s2, 0.1, 20.0);
    c.xy_ki_per_s3 = xy->number_or("ki_per_s3", c.xy_ki_per_s3, 0.0, 100.0);
    c.xy_integral_limit_m_s2 =
        xy->number_or("integral_limit_m_s2", c.xy_integral_limit_m_s2, 0.0, 5.0);
    c.xy_drag_feedforward = xy->boolean_or("drag_feedforward", c.xy_drag_feedforward);
    c.xy_drag_cutoff_hz = xy->number_or("drag_cutoff_hz", c.xy_drag_cutoff_hz, 0.05, 50.0);
    c.xy_drag_limit_m_s2 = xy->number_or("drag_limit_m_s2", c.xy_drag_limit_m_s2, 0.0, 10.0);
    c.view_lean = xy->boolean_or("view_lean", c.view_lean);
    c.view_lean_tau_s = xy->number_or("view_lean_tau_s", c.view_lean_tau_s, 0.05, 60.0);
    c.failsafe_velocity_gain_per_s =
        xy->number_or("failsafe_velocity_gain_per_s", c.failsafe_velocity_gain_per_s, 0.0, 10.0);
    c.failsafe_velocity_sigma_m_s =
        xy->number_or("failsafe_velocity_sigma_m_s", c.failsafe_velocity_sigma_m_s, 0.001, 10.0);
    c.position = detail::read_lead(*xy, c.position, "gain_per_s2");
  }
  if (auto at = t.optional_table("attitude")) {
    c.attitude = detail::read_lead(*at, c.attitude, "gain_per_s");
  }
  if (auto z = t.optional_table("z")) {
    c.z_kp_per_s2 = z->number_or("kp_per_s2", c.z_kp_per_s2, 0.0, 1000.0);
    c.z_ki_per_s3 = z->number_or("ki_per_s3", c.z_ki_per_s3, 0.0, 1000.0);
    c.z_kd_per_s = z->number_or("kd_per_s", c.z_kd_per_s, 0.0, 1000.0);
    c.z_integral_limit_m_s2 =
        z->number_or("integral_limit_m_s2", c.z_integral_limit_m_s2, 0.0, 20.0);
    c.max_vertical_accel_m_s2 =
        z->number_or("max_accel_m_s2", c.max_vertical_accel_m_s2, 0.1, 20.0);
    z->finish();
  }
  if (auto y = t.optional_table("yaw")) {
    c.yaw_kp_per_s = y->number_or("kp_per_s", c.yaw_kp_per_s, 0.0, 1000.0);
    c.yaw_ki_per_s2 = y->number_or("ki_per_s2", c.yaw_ki_per_s2, 0.0, 1000.0);
    c.yaw_kd = y->number_or("kd", c.yaw_kd, 0.0, 100.0);
    c.yaw_integral_limit_rad_s = deg_to_rad(
        y->number_or("integral_limit_deg_s", rad_to_deg(c.yaw_integral_limit_rad_s), 0.0, 1000.0));
    c.max_yaw_rate_rad_s =
        deg_to_rad(y->number_or("max_rate_deg_s", rad_to_deg(c.max_yaw_rate_rad_s), 1.0, 1000.0));
    y->finish();
  }
  t.finish();
  return c;
}

}  // namespace deckhand
