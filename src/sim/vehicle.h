#pragma once
// The simulated quadrotor of issue 9: the moiré paper's nonlinear model (Tournier et al., eq. of
// §V: translational dynamics driven by the collective U1 along the body z axis, rotational by
// the differential thrusts U2, U3 and the yaw torque U4, with the rotors' gyroscopic term J_R·Ω)
// written as a rigid body in the SPEC frames (target T NED-like, body FRD), so that for small
// angles it is exactly the paper's equations. Beyond the paper: four rotors with first-order
// motor lag and thrust limits, linear drag relative to the air (wind), ground effect, ground
// contact, and the vehicle's own stabilisation (what the trainer port's sticks command: body
// rates in gyro mode, angles in self-level mode), which deckhand flies through.
//
// Value types; reentrant; no allocation in step(). Deterministic: the same inputs give the same
// bits (fixed step, no library randomness).
#include <array>
#include <cstdint>
#include <string>

#include "control/stick_command.h"
#include "geometry/pose.h"

namespace deckhand::sim {

enum class Stabilisation : std::uint8_t {
  kRate,   // sticks command body rates (gyro mode)
  kAngle,  // roll/pitch sticks command angles (self-level); yaw stays a rate
};

struct VehicleParams {
  std::string name = "pelican";
  double mass_kg = 1.65;
  Vec3 inertia_kg_m2 = Vec3(0.0347, 0.0347, 0.0977);  // I_x, I_y, I_z (principal axes)
  double arm_m = 0.21;                                // L: centre of gravity to a rotor
  double rotor_inertia_kg_m2 = 3.4e-5;                // J_R
  double max_thrust_n = 32.4;                         // all four rotors at full collective
  double max_rotor_speed_rad_s = 880.0;               // at a rotor's maximum thrust
  double yaw_torque_per_thrust_m = 0.016;             // rotor drag torque / thrust
  double motor_time_constant_s = 0.03;
  Vec3 drag_per_s = Vec3(0.25, 0.25, 0.35);  // linear drag: a = −D (v − wind), per axis of B
  double rotor_radius_m = 0.127;             // ground effect (Cheeseman–Bennett)
  // The vehicle's own stabilisation, as the control config assumes it ([control]).
  Stabilisation stabilisation = Stabilisation::kRate;
  double full_rate_rad_s = 3.4907;     // full roll/pitch stick (200°/s)
  double full_angle_rad = 0.5236;      // full roll/pitch stick in angle mode (30°)
  double full_yaw_rate_rad_s = 2.618;  // full yaw stick (150°/s)
  double rate_bandwidth_rad_s = 25.0;  // the vehicle's rate loop (first order)
  double angle_bandwidth_rad_s = 6.0;  // its angle loop in self-level mode

  double hover_collective() const noexcept;  // collective that holds the vehicle's weight
  // Reference vehicles: the moiré paper's Draganflyer V Ti Pro class and the AscTec Pelican
  // class Lin et al. flew (figures from the makers' data and the literature; docs/simulation.md).
  static VehicleParams pelican();
  static VehicleParams draganflyer();
};

struct VehicleState {
  Vec3 p_TB = Vec3::Zero();  // position of the CG in T [m]
  Vec3 v_T = Vec3::Zero();   // velocity in T [m/s]
  Eigen::Quaterniond q_TB = Eigen::Quaterniond::Identity();
  Vec3 omega_B = Vec3::Zero();      // body rates [rad/s]
  std::array<double, 4> rotor_n{};  // rotor thrusts (front, right, back, left) [N]
  bool on_ground = false;
};

// Forces and torques at one instant, for the model's tests and the simulator's log.
struct Wrench {
  double thrust_n = 0.0;               // U1, along −z_B
  Vec3 torque_nm = Vec3::Zero();       // L·U2, L·U3, U4 and the gyroscopic torque, in B
  double rotor_speed_sum_rad_s = 0.0;  // Ω of the paper: Ω_front − Ω_right + Ω_back − Ω_left
};

class Vehicle {
 public:
  explicit Vehicle(const VehicleParams& p, const VehicleState& initial = {}) noexcept;

  // Advances by dt [s] with the sticks held (clamped into range). `wind_T` is the air's velocity
  // in T; `ground_z_m` is the z of the surface below (the deck, in T; the vehicle is above it
  // while p_TB.z < ground_z_m).
  void step(const StickCommand& sticks, double dt, const Vec3& wind_T = Vec3::Zero(),
            double ground_z_m = 0.0) noexcept;

  const VehicleState& state() const noexcept { return s_; }
  const VehicleParams& params() const noexcept { return p_; }
  // What an accelerometer at the CG reads [m/s², B]: the specific force (−g when at rest).
  const Vec3& specific_force_B() const noexcept { return specific_force_B_; }
  // Vertical speed [m/s, down positive] at the last touchdown; 0 before any.
  double touchdown_speed_m_s() const noexcept { return touchdown_speed_; }
  std::uint64_t touchdowns() const noexcept { return touchdowns_; }
  // The velocity change [m/s, B] of the contacts since the last clear_impact(): the skids stop
  // the vehicle within a physics step, an impulse that an accelerometer (which reports the
  // mean over its sample period) sees as a jolt of Δv / period. Without it the IMU could not
  // tell a touchdown from a hover, and neither could the estimator.
  const Vec3& impact_dv_B() const noexcept { return impact_dv_B_; }
  void clear_impact() noexcept { impact_dv_B_.setZero(); }

  // The rotor thrusts [N] (front, right, back, left) that the vehicle's mixer asks for to make
  // total thrust `thrust_n` and body torques `torque_nm`, each within [0, max/4].
  std::array<double, 4> mix(double thrust_n, const Vec3& torque_nm) const noexcept;
  // U1…U4 and the gyroscopic torque of the current rotor thrusts and body rates.
  Wrench wrench() const noexcept;
  // Thrust factor of ground effect at height h above the surface (1 far away).
  double ground_effect(double height_m) const noexcept;

 private:
  Vec3 rate_setpoint(const StickCommand& s) const noexcept;

  VehicleParams p_;
  VehicleState s_;
  Vec3 specific_force_B_;
  double touchdown_speed_ = 0.0;
  std::uint64_t touchdowns_ = 0;
  Vec3 impact_dv_B_ = Vec3::Zero();
};

// The rigid body's derivatives (the paper's model in full): linear acceleration in T and angular
// acceleration in B for thrust U1 along −z_B, body torque τ, drag and gravity. Exposed for the
// test against the paper's equations.
struct Derivatives {
  Vec3 accel_T = Vec3::Zero();
  Vec3 alpha_B = Vec3::Zero();
};
Derivatives rigid_body(const VehicleParams& p, const VehicleState& s, const Wrench& w,
                       const Vec3& wind_T, double thrust_factor) noexcept;

}  // namespace deckhand::sim
