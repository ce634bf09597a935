#pragma once
// The moiré paper's loops (§V): PID on z and on yaw, lead compensators on x–θ and y–φ using the
// filtered attitude, all in the vehicle's heading frame, producing normalised stick commands.
//
//   x–θ:  e_x (target axes) → K_x lead → a → heading frame a_x → θ_ref = −a_x/g (clamped)
//         rate mode:  θ_ref − θ → K_θ lead → pitch rate → stick = −rate / full-stick rate
//         angle mode: stick = −θ_ref / full-stick angle (the vehicle closes attitude)
//   y–φ:  the same with φ_ref = +a_y/g (FRD: rolling right accelerates right).
//   z:    PID (derivative from the estimator's vertical velocity) → a_z → collective =
//         hover · (1 − a_z/g) / (cos φ cos θ)        (thrust linear in collective)
//   yaw:  PID (derivative from the body rates) → yaw rate → stick = rate / full-stick rate
//
// Signs follow SPEC §1 (FRD, z down): the paper's ẍ = gθ, ÿ = −gφ are ẍ = −gθ, ÿ = gφ here.
// Thread-bound to the estimator+control thread; step() does not allocate.
#include "control/control_config.h"
#include "control/discrete.h"
#include "control/stick_command.h"
#include "estimation/nav_state.h"

namespace deckhand::control {

struct Setpoint {
  Vec3 p_T = Vec3(0.0, 0.0, -0.6);  // [m], target frame (z negative above the target)
  double yaw_rad = 0.0;
  double vz_m_s = 0.0;  // feed-forward vertical speed (descent > 0, z down)
  // false: no usable position (failsafe "hold"): x/y loops off, level attitude commanded ...
  bool hold_position = true;
  // ... unless the velocity is still good: then it is damped (failsafe_velocity_gain_per_s),
  // with accel_ff_T fed forward.
  bool damp_velocity = false;
  // Horizontal acceleration fed forward [m/s², target axes] (the air's force, cancelled).
  Vec2 accel_ff_T = Vec2::Zero();
};

// Intermediate values of the last step, for telemetry and tests.
struct ControlDiagnostics {
  Vec3 accel_cmd_H = Vec3::Zero();  // commanded acceleration, heading frame [m/s²]
  double roll_ref_rad = 0.0;
  double pitch_ref_rad = 0.0;
  double yaw_rate_cmd_rad_s = 0.0;
  StickCommand unlimited;  // before slew limiting
  bool z_saturated = false;
};

class LandingController {
 public:
  explicit LandingController(const ControlConfig& config);
  // Bumpless engage: loops start from the current state, the sticks from `current`.
  void reset(const est::NavState& nav, const StickCommand& current);
  StickCommand step(const est::NavState& nav, const Setpoint& sp);
  const ControlDiagnostics& diagnostics() const noexcept { return diag_; }
  const ControlConfig& config() const noexcept { return config_; }

 private:
  ControlConfig config_;
  double g_ = 9.80665;
  LeadCompensator lead_x_, lead_y_, lead_theta_, lead_phi_;
  Vec2 xy_integral_T_ = Vec2::Zero();  // [m/s²], target axes (independent of the heading)
  Pid pid_z_, pid_yaw_;
  // Set-point pre-filter 1/(τs+1), τ = kp/ki: cancels the PID's zero at −ki/kp, which on a
  // double integrator would otherwise always overshoot a step.
  LowPass z_setpoint_filter_;
  bool z_filter_primed_ = false;
  SlewLimiter slew_collective_, slew_roll_, slew_pitch_, slew_yaw_;
  ControlDiagnostics diag_;
};

}  // namespace deckhand::control
