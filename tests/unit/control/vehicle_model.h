#pragma once
// The paper's linearised quadrotor (§V: ẍ = gθ, ÿ = −gφ, z̈ = δu₁/m, ψ̈ = U₄/I_z, written in
// SPEC §1's FRD/z-down signs: ẍ = −gθ, ÿ = gφ) behind the vehicle's own stabilisation, which the
// trainer-port sticks drive:
//   rate mode:  body rate follows stick · full-stick rate through a first-order lag τ_rate;
//   angle mode: attitude follows stick · full-stick angle through a first-order lag τ_angle;
//   yaw:        yaw rate follows stick · full-stick yaw rate through τ_yaw (both modes);
//   collective: thrust = m g · collective / hover_collective, instantly.
// Small angles; x/y in the heading frame (yaw held near zero by the tests). Test code.
#include "control/control_config.h"
#include "control/stick_command.h"
#include "estimation/nav_state.h"

namespace deckhand::control::testing {

struct VehicleModel {
  ControlConfig config;
  double tau_rate_s = 0.05;
  double tau_angle_s = 0.12;
  double tau_yaw_s = 0.08;
  double g = 9.80665;
  Vec3 p = Vec3(0.0, 0.0, -0.6), v = Vec3::Zero();
  double roll = 0, pitch = 0, yaw = 0, p_rate = 0, q_rate = 0, r_rate = 0;
  Vec3 disturbance_accel = Vec3::Zero();

  // Advances by dt with the command held (Euler in 20 sub-steps).
  void step(const StickCommand& u, double dt) {
    const int n = 20;
    const double h = dt / n;
    for (int i = 0; i < n; ++i) {
      if (config.stabilisation == Stabilisation::kRate) {
        p_rate += h * (u.roll * config.stick_full_rate_rad_s - p_rate) / tau_rate_s;
        q_rate += h * (-u.pitch * config.stick_full_rate_rad_s - q_rate) / tau_rate_s;
      } else {
        const double roll_dot = (u.roll * config.stick_full_angle_rad - roll) / tau_angle_s;
        const double pitch_dot = (-u.pitch * config.stick_full_angle_rad - pitch) / tau_angle_s;
        p_rate = roll_dot;
        q_rate = pitch_dot;
      }
      r_rate += h * (u.yaw * config.stick_full_yaw_rate_rad_s - r_rate) / tau_yaw_s;
      roll += h * p_rate;
      pitch += h * q_rate;
      yaw += h * r_rate;
      const double thrust_g = u.collective / config.hover_collective;
      Vec3 a(-g * pitch, g * roll, g - g * thrust_g * std::cos(roll) * std::cos(pitch));
      a += disturbance_accel;
      p += h * v + 0.5 * h * h * a;
      v += h * a;
    }
  }

  est::NavState nav(std::int64_t t_ns) const {
    est::NavState n;
    n.t_ns = t_ns;
    n.status = est::NavStatus::kTracking;
    n.t_last_vision_ns = t_ns;
    n.p_TB = p;
    n.v_T = v;
    n.attitude = {roll, pitch, yaw};
    n.R_TB = rotation_from_euler(n.attitude);
    n.omega_B = Vec3(p_rate, q_rate, r_rate);
    return n;
  }
};

}  // namespace deckhand::control::testing
