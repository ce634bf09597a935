#include "sim/vehicle.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace deckhand::sim {
namespace {

constexpr double kGravity = 9.80665;
const Vec3 kDown(0.0, 0.0, 1.0);

// Rotor order of the "+" frame: front (+x_B), right (+y_B), back, left. Front and back spin one
// way, right and left the other; their drag torques make the yaw torque.
enum Rotor : std::size_t { kFront = 0, kRight = 1, kBack = 2, kLeft = 3 };

struct Rates {  // one RK4 stage of the rigid body
  Vec3 v_T;
  Vec3 a_T;
  Eigen::Quaterniond q_dot;
  Vec3 alpha_B;
};

Eigen::Quaterniond q_derivative(const Eigen::Quaterniond& q, const Vec3& omega_B) {
  const Eigen::Quaterniond w(0.0, omega_B.x(), omega_B.y(), omega_B.z());
  Eigen::Quaterniond d = q * w;
  d.coeffs() *= 0.5;
  return d;
}

Eigen::Quaterniond q_plus(const Eigen::Quaterniond& q, const Eigen::Quaterniond& d, double h) {
  Eigen::Quaterniond r;
  r.coeffs() = q.coeffs() + h * d.coeffs();
  return r;
}

}  // namespace

double VehicleParams::hover_collective() const noexcept {
  return mass_kg * kGravity / max_thrust_n;
}

VehicleParams VehicleParams::pelican() {
  return VehicleParams{};  // the defaults are the Pelican class
}

VehicleParams VehicleParams::draganflyer() {
  VehicleParams p;
  p.name = "draganflyer";
  p.mass_kg = 0.48;
  p.inertia_kg_m2 = Vec3(0.0065, 0.0065, 0.012);
  p.arm_m = 0.23;
  p.rotor_inertia_kg_m2 = 1.2e-5;
  p.max_thrust_n = 9.4;
  p.max_rotor_speed_rad_s = 1050.0;
  p.yaw_torque_per_thrust_m = 0.013;
  p.motor_time_constant_s = 0.05;
  p.drag_per_s = Vec3(0.35, 0.35, 0.45);
  p.rotor_radius_m = 0.14;
  return p;
}

Vehicle::Vehicle(const VehicleParams& p, const VehicleState& initial) noexcept
    : p_(p), s_(initial) {
  s_.q_TB.normalize();
  // What the accelerometer reads before the first step: the rotors' thrust (and drag), or the
  // ground's reaction when resting on it.
  const Mat3 R = s_.q_TB.toRotationMatrix();
  specific_force_B_ =
      s_.on_ground ? Vec3(R.transpose() * Vec3(0.0, 0.0, -kGravity))
                   : Vec3(R.transpose() * (rigid_body(p_, s_, wrench(), Vec3::Zero(), 1.0).accel_T -
                                           kGravity * kDown));
}

double Vehicle::ground_effect(double height_m) const noexcept {
  // Cheeseman–Bennett: T_IGE / T_OGE = 1 / (1 − (R / 4h)²), held at its value at h = R/2.
  const double h = std::max(height_m, 0.5 * p_.rotor_radius_m);
  const double r = p_.rotor_radius_m / (4.0 * h);
  return 1.0 / (1.0 - r * r);
}

std::array<double, 4> Vehicle::mix(double thrust_n, const Vec3& torque_nm) const noexcept {
  // Collective, roll and pitch first; the yaw torque (front and back against right and left)
  // then gets what headroom the rotors have left, as flight controllers' mixers give it: yaw is
  // the axis a quadrotor can lose for a moment, thrust and tilt are not.
  const double max_each = 0.25 * p_.max_thrust_n;
  std::array<double, 4> t{};
  t[kFront] = 0.25 * thrust_n + 0.5 * torque_nm.y() / p_.arm_m;
  t[kBack] = 0.25 * thrust_n - 0.5 * torque_nm.y() / p_.arm_m;
  t[kLeft] = 0.25 * thrust_n + 0.5 * torque_nm.x() / p_.arm_m;
  t[kRight] = 0.25 * thrust_n - 0.5 * torque_nm.x() / p_.arm_m;
  // Yaw adds q to front and back and takes q from right and left (q = yaw thrust / 4).
  double q = 0.25 * torque_nm.z() / p_.yaw_torque_per_thrust_m;
  double hi = std::numeric_limits<double>::infinity(), lo = -hi;
  for (int i : {kFront, kBack}) {
    hi = std::min(hi, max_each - t[i]);
    lo = std::max(lo, -t[i]);
  }
  for (int i : {kLeft, kRight}) {
    hi = std::min(hi, t[i]);
    lo = std::max(lo, t[i] - max_each);
  }
  // Within the headroom (when a rotor is already out of range, yaw may not push it further).
  q = lo <= hi ? std::clamp(q, std::min(lo, 0.0), std::max(hi, 0.0)) : 0.0;
  t[kFront] += q;
  t[kBack] += q;
  t[kLeft] -= q;
  t[kRight] -= q;
  for (double& v : t) {
    v = std::clamp(v, 0.0, max_each);
  }
  return t;
}

Wrench Vehicle::wrench() const noexcept {
  const auto& t = s_.rotor_n;
  Wrench w;
  w.thrust_n = t[kFront] + t[kRight] + t[kBack] + t[kLeft];
  w.torque_nm = Vec3(p_.arm_m * (t[kLeft] - t[kRight]), p_.arm_m * (t[kFront] - t[kBack]),
                     p_.yaw_torque_per_thrust_m * (t[kFront] + t[kBack] - t[kRight] - t[kLeft]));
  const double max_each = 0.25 * p_.max_thrust_n;
  auto speed = [&](double thrust) {
    return p_.max_rotor_speed_rad_s * std::sqrt(std::max(thrust, 0.0) / max_each);
  };
  w.rotor_speed_sum_rad_s = speed(t[kFront]) - speed(t[kRight]) + speed(t[kBack]) - speed(t[kLeft]);
  return w;
}

Derivatives rigid_body(const VehicleParams& p, const VehicleState& s, const Wrench& w,
                       const Vec3& wind_T, double thrust_factor) noexcept {
  const Mat3 R = s.q_TB.toRotationMatrix();
  Derivatives d;
  // Thrust along −z_B, gravity along +z_T, linear drag on the air-relative velocity in B.
  const Vec3 v_air_B = R.transpose() * (s.v_T - wind_T);
  const Vec3 drag_B = -p.drag_per_s.cwiseProduct(v_air_B);
  d.accel_T =
      kGravity * kDown + R * (Vec3(0.0, 0.0, -w.thrust_n * thrust_factor / p.mass_kg) + drag_B);
  // Euler's equations with the rotors' angular momentum h = J_R·Ω along z_B: the paper's
  // θ̇ψ̇(I_y − I_z)/I_x, −(J_R/I_x)θ̇Ω, L·U2/I_x … in full.
  const Vec3& I = p.inertia_kg_m2;
  const Vec3& om = s.omega_B;
  const Vec3 h(0.0, 0.0, p.rotor_inertia_kg_m2 * w.rotor_speed_sum_rad_s);
  const Vec3 torque = w.torque_nm - om.cross(I.cwiseProduct(om)) - om.cross(h);
  d.alpha_B = torque.cwiseQuotient(I);
  return d;
}

Vec3 Vehicle::rate_setpoint(const StickCommand& s) const noexcept {
  // Stick conventions of control/stick_command.h: roll +1 rolls right (φ̇ > 0), pitch +1 puts
  // the nose down (θ̇ < 0), yaw +1 turns clockwise seen from above (ψ̇ > 0).
  const double yaw_rate = s.yaw * p_.full_yaw_rate_rad_s;
  if (p_.stabilisation == Stabilisation::kRate) {
    return {s.roll * p_.full_rate_rad_s, -s.pitch * p_.full_rate_rad_s, yaw_rate};
  }
  const EulerZyx e = euler_from_rotation(s_.q_TB.toRotationMatrix());
  const double roll_sp = s.roll * p_.full_angle_rad;
  const double pitch_sp = -s.pitch * p_.full_angle_rad;
  return {p_.angle_bandwidth_rad_s * (roll_sp - e.roll_rad),
          p_.angle_bandwidth_rad_s * (pitch_sp - e.pitch_rad), yaw_rate};
}

void Vehicle::step(const StickCommand& sticks, double dt, const Vec3& wind_T,
                   double ground_z_m) noexcept {
  if (!(dt > 0.0)) {
    return;
  }
  const StickCommand c = sticks.clamped();
  // The vehicle's own controller: a first-order rate loop, then its mixer.
  const Vec3 alpha_sp = p_.rate_bandwidth_rad_s * (rate_setpoint(c) - s_.omega_B);
  const Vec3 torque_sp = p_.inertia_kg_m2.cwiseProduct(alpha_sp);
  const std::array<double, 4> target = mix(c.collective * p_.max_thrust_n, torque_sp);
  const double k = 1.0 - std::exp(-dt / p_.motor_time_constant_s);
  for (std::size_t i = 0; i < 4; ++i) {
    s_.rotor_n[i] += k * (target[i] - s_.rotor_n[i]);
  }
  const Wrench w = wrench();
  const double factor = ground_effect(ground_z_m - s_.p_TB.z());

  if (s_.on_ground) {
    // Resting on the surface: it lifts off once the thrust outweighs gravity.
    const double up = w.thrust_n * factor * s_.q_TB.toRotationMatrix()(2, 2);
    if (up <= p_.mass_kg * kGravity) {
      s_.p_TB.z() = ground_z_m;
      s_.v_T.setZero();
      s_.omega_B.setZero();
      specific_force_B_ = s_.q_TB.toRotationMatrix().transpose() * Vec3(0.0, 0.0, -kGravity);
      return;
    }
    s_.on_ground = false;
  }

  // RK4 over the step with the rotor thrusts held (their lag is applied exactly above).
  auto rates = [&](const VehicleState& x) {
    const Derivatives d = rigid_body(p_, x, w, wind_T, factor);
    return Rates{x.v_T, d.accel_T, q_derivative(x.q_TB, x.omega_B), d.alpha_B};
  };
  auto advance = [&](const Rates& r, double h) {
    VehicleState x = s_;
    x.p_TB += h * r.v_T;
    x.v_T += h * r.a_T;
    x.q_TB = q_plus(s_.q_TB, r.q_dot, h);
    x.omega_B += h * r.alpha_B;
    return x;
  };
  const Rates k1 = rates(s_);
  const Rates k2 = rates(advance(k1, 0.5 * dt));
  const Rates k3 = rates(advance(k2, 0.5 * dt));
  const Rates k4 = rates(advance(k3, dt));
  const double h6 = dt / 6.0;
  s_.p_TB += h6 * (k1.v_T + 2.0 * k2.v_T + 2.0 * k3.v_T + k4.v_T);
  s_.v_T += h6 * (k1.a_T + 2.0 * k2.a_T + 2.0 * k3.a_T + k4.a_T);
  s_.q_TB.coeffs() += h6 * (k1.q_dot.coeffs() + 2.0 * k2.q_dot.coeffs() + 2.0 * k3.q_dot.coeffs() +
                            k4.q_dot.coeffs());
  s_.q_TB.normalize();
  s_.omega_B += h6 * (k1.alpha_B + 2.0 * k2.alpha_B + 2.0 * k3.alpha_B + k4.alpha_B);
  const Vec3 a_T = rigid_body(p_, s_, w, wind_T, factor).accel_T;
  specific_force_B_ = s_.q_TB.toRotationMatrix().transpose() * (a_T - kGravity * kDown);

  if (s_.p_TB.z() >= ground_z_m && s_.v_T.z() > 0.0) {
    // Touchdown: the skids stop it; the attitude settles to the surface (level, yaw kept).
    touchdown_speed_ = s_.v_T.z();
    ++touchdowns_;
    impact_dv_B_ -= s_.q_TB.toRotationMatrix().transpose() * s_.v_T;
    const EulerZyx e = euler_from_rotation(s_.q_TB.toRotationMatrix());
    s_.q_TB = Eigen::Quaterniond(rotation_from_euler({0.0, 0.0, e.yaw_rad}));
    s_.p_TB.z() = ground_z_m;
    s_.v_T.setZero();
    s_.omega_B.setZero();
    s_.on_ground = true;
    specific_force_B_ = s_.q_TB.toRotationMatrix().transpose() * Vec3(0.0, 0.0, -kGravity);
  }
}

}  // namespace deckhand::sim
