#include "control/landing_controller.h"

#include <cmath>

namespace deckhand::control {

LandingController::LandingController(const ControlConfig& c) : config_(c) {
  const double fs = c.loop_rate_hz;
  const double a_max = c.max_horizontal_accel_m_s2;
  lead_x_ = LeadCompensator(c.position.gain, c.position.zero_rad_s, c.position.pole_rad_s, fs,
                            -a_max, a_max);
  lead_y_ = lead_x_;
  const double rate_max = c.stick_full_rate_rad_s;
  lead_theta_ = LeadCompensator(c.attitude.gain, c.attitude.zero_rad_s, c.attitude.pole_rad_s, fs,
                                -rate_max, rate_max);
  lead_phi_ = lead_theta_;
  pid_z_ = Pid({c.z_kp_per_s2, c.z_ki_per_s3, c.z_kd_per_s, c.z_integral_limit_m_s2,
                -c.max_vertical_accel_m_s2, c.max_vertical_accel_m_s2},
               fs);
  pid_yaw_ = Pid({c.yaw_kp_per_s, c.yaw_ki_per_s2, c.yaw_kd, c.yaw_integral_limit_rad_s,
                  -c.max_yaw_rate_rad_s, c.max_yaw_rate_rad_s},
                 fs);
  z_setpoint_filter_ = LowPass(c.z_ki_per_s3 > 0.0 ? c.z_kp_per_s2 / c.z_ki_per_s3 : 0.0, fs);
  slew_collective_ = SlewLimiter(c.collective_slew_per_s, fs);
  slew_roll_ = SlewLimiter(c.stick_slew_per_s, fs);
  slew_pitch_ = SlewLimiter(c.stick_slew_per_s, fs);
  slew_yaw_ = SlewLimiter(c.stick_slew_per_s, fs);
}

void LandingController::reset(const est::NavState& nav, const StickCommand& current) {
  z_setpoint_filter_.reset(nav.p_TB(2));
  z_filter_primed_ = true;
  lead_x_.reset(0.0);
  lead_y_.reset(0.0);
  xy_integral_T_.setZero();
  lead_theta_.reset(0.0);
  lead_phi_.reset(0.0);
  pid_z_.reset();
  pid_yaw_.reset();
  slew_collective_.reset(current.collective);
  slew_roll_.reset(current.roll);
  slew_pitch_.reset(current.pitch);
  slew_yaw_.reset(current.yaw);
}

StickCommand LandingController::step(const est::NavState& nav, const Setpoint& sp) {
  const ControlConfig& c = config_;
  const EulerZyx& att = nav.attitude;
  const double cy = std::cos(att.yaw_rad), sy = std::sin(att.yaw_rad);

  // Horizontal: position error rotated into the heading frame (x forward, y right, level).
  double roll_ref = 0.0, pitch_ref = 0.0;
  if (sp.hold_position) {
    const double ex = sp.p_T(0) - nav.p_TB(0), ey = sp.p_T(1) - nav.p_TB(1);
    if (c.xy_ki_per_s3 > 0.0) {
      xy_integral_T_ += c.xy_ki_per_s3 / c.loop_rate_hz * Vec2(ex, ey);
      const double n = xy_integral_T_.norm();
      if (n > c.xy_integral_limit_m_s2) {
        xy_integral_T_ *= c.xy_integral_limit_m_s2 / n;
      }
    }
    const Vec2& i_T = xy_integral_T_;  // frozen while the position is not held
    // The leads filter the error in the target's axes, where the position dynamics are; the
    // command is turned into the heading frame after. (Filtered in the heading frame, a yaw
    // turn during the approach rotates the leads' memory with it: a 90° turn at the yaw rate
    // limit threw the lateral loop into a 40 cm overshoot.)
    const double ax_T = lead_x_.step(ex) + i_T.x() + sp.accel_ff_T.x();
    const double ay_T = lead_y_.step(ey) + i_T.y() + sp.accel_ff_T.y();
    const double ax = cy * ax_T + sy * ay_T;
    const double ay = -sy * ax_T + cy * ay_T;
    diag_.accel_cmd_H(0) = ax;
    diag_.accel_cmd_H(1) = ay;
    pitch_ref = std::clamp(-ax / g_, -c.max_tilt_rad, c.max_tilt_rad);
    roll_ref = std::clamp(ay / g_, -c.max_tilt_rad, c.max_tilt_rad);
  } else {
    lead_x_.reset(0.0);
    lead_y_.reset(0.0);
    diag_.accel_cmd_H(0) = diag_.accel_cmd_H(1) = 0.0;
    if (sp.damp_velocity && c.failsafe_velocity_gain_per_s > 0.0) {
      // No position, a velocity: stop where the vehicle is rather than go where the air takes
      // it (the air's force cancelled as it comes, the rest of the velocity damped).
      const Vec2 a_T = -c.failsafe_velocity_gain_per_s * nav.v_T.head<2>() + sp.accel_ff_T;
      const double ax = cy * a_T.x() + sy * a_T.y();
      const double ay = -sy * a_T.x() + cy * a_T.y();
      diag_.accel_cmd_H(0) = ax;
      diag_.accel_cmd_H(1) = ay;
      pitch_ref = std::clamp(-ax / g_, -c.max_tilt_rad, c.max_tilt_rad);
      roll_ref = std::clamp(ay / g_, -c.max_tilt_rad, c.max_tilt_rad);
    }
  }
  diag_.pitch_ref_rad = pitch_ref;
  diag_.roll_ref_rad = roll_ref;

  StickCommand u;
  if (c.stabilisation == Stabilisation::kRate) {
    const double q_cmd = lead_theta_.step(pitch_ref - att.pitch_rad);
    const double p_cmd = lead_phi_.step(roll_ref - att.roll_rad);
    u.pitch = -q_cmd / c.stick_full_rate_rad_s;
    u.roll = p_cmd / c.stick_full_rate_rad_s;
  } else {
    u.pitch = -pitch_ref / c.stick_full_angle_rad;
    u.roll = roll_ref / c.stick_full_angle_rad;
  }

  // Vertical (z down): a_z > 0 accelerates downward, i.e. less thrust.
  if (!z_filter_primed_) {
    z_setpoint_filter_.reset(sp.p_T(2));
    z_filter_primed_ = true;
  }
  const double ez = z_setpoint_filter_.step(sp.p_T(2)) - nav.p_TB(2);
  const double az = pid_z_.step(ez, sp.vz_m_s - nav.v_T(2));
  diag_.accel_cmd_H(2) = az;
  diag_.z_saturated = pid_z_.saturated();
  const double tilt = std::max(std::cos(att.roll_rad) * std::cos(att.pitch_rad), 0.5);
  u.collective = c.hover_collective * (1.0 - az / g_) / tilt;

  // Yaw: the error's rate is minus the yaw rate (ψ̇ from the body rates, ZYX kinematics).
  const double yaw_rate =
      (nav.omega_B(1) * std::sin(att.roll_rad) + nav.omega_B(2) * std::cos(att.roll_rad)) /
      std::cos(att.pitch_rad);
  const double r_cmd = pid_yaw_.step(wrap_pi(sp.yaw_rad - att.yaw_rad), -yaw_rate);
  diag_.yaw_rate_cmd_rad_s = r_cmd;
  u.yaw = r_cmd / c.stick_full_yaw_rate_rad_s;

  u.collective = std::clamp(u.collective, c.collective_min, c.collective_max);
  u = u.clamped();
  diag_.unlimited = u;
  StickCommand out;
  out.collective = slew_collective_.step(u.collective);
  out.roll = slew_roll_.step(u.roll);
  out.pitch = slew_pitch_.step(u.pitch);
  out.yaw = slew_yaw_.step(u.yaw);
  return out.clamped();
}

}  // namespace deckhand::control
