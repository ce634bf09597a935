// The simulated quadrotor (issue 9): the rigid body against the moiré paper's equations, the
// trainer-port stick path through the vehicle's own stabilisation, motor lag, drag, ground effect
// and contact, and the vehicle files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <string>

#include "config/toml_reader.h"
#include "core/alloc_counter.h"
#include "sim/vehicle.h"
#include "sim/vehicle_file.h"

namespace deckhand::sim {
namespace {

constexpr double kG = 9.80665;
constexpr double kDt = 0.001;

VehicleParams no_drag(VehicleParams p) {
  p.drag_per_s.setZero();
  return p;
}

VehicleState at_height(double h, const EulerZyx& e = {}) {
  VehicleState s;
  s.p_TB = Vec3(0.0, 0.0, -h);
  s.q_TB = Eigen::Quaterniond(rotation_from_euler(e));
  return s;
}

// Rotors already at the thrust that holds the weight, so a test starts in equilibrium.
VehicleState hovering(const VehicleParams& p, double h) {
  VehicleState s = at_height(h);
  s.rotor_n.fill(0.25 * p.mass_kg * kG);
  return s;
}

// Steps with the sticks held; the ground is far below unless given (no ground effect).
void run(Vehicle& v, const StickCommand& c, double seconds, double ground_z_m = 1e6) {
  const int n = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 0; i < n; ++i) {
    v.step(c, kDt, Vec3::Zero(), ground_z_m);
  }
}

// The paper's model (Tournier et al. §V) at one state, in its own terms: Euler angles and rates
// with U1 … U4. Its inertial frame has z up; with its angles measured as ours (SPEC: T NED-like,
// B FRD) each of its translational axes points the opposite way to ours.
struct PaperModel {
  double xdd, ydd, zdd, phidd, thetadd, psidd;
};
PaperModel paper(const VehicleParams& p, const EulerZyx& e, const Vec3& rates, double U1, double U2,
                 double U3, double U4, double Omega) {
  const double cph = std::cos(e.roll_rad), sph = std::sin(e.roll_rad);
  const double cth = std::cos(e.pitch_rad), sth = std::sin(e.pitch_rad);
  const double cps = std::cos(e.yaw_rad), sps = std::sin(e.yaw_rad);
  const double Ix = p.inertia_kg_m2.x(), Iy = p.inertia_kg_m2.y(), Iz = p.inertia_kg_m2.z();
  const double JR = p.rotor_inertia_kg_m2, L = p.arm_m, m = p.mass_kg;
  const double phid = rates.x(), thetad = rates.y(), psid = rates.z();
  return {(cph * sth * cps + sph * sps) * U1 / m,
          (cph * sth * sps - sph * cps) * U1 / m,
          -kG + cph * cth * U1 / m,
          thetad * psid * (Iy - Iz) / Ix - JR / Ix * thetad * Omega + L / Ix * U2,
          phid * psid * (Iz - Ix) / Iy + JR / Iy * phid * Omega + L / Iy * U3,
          phid * thetad * (Ix - Iy) / Iz + U4 / Iz};
}

TEST(Vehicle, RigidBodyIsThePapersModel) {
  const VehicleParams p = no_drag(VehicleParams::pelican());
  const EulerZyx angles{deg_to_rad(7.0), deg_to_rad(-4.0), deg_to_rad(33.0)};
  VehicleState s = at_height(1.0, angles);
  // Translation: any attitude (the paper's first three equations are exact).
  Wrench w;
  w.thrust_n = 17.0;
  const Derivatives d = rigid_body(p, s, w, Vec3::Zero(), 1.0);
  const PaperModel m = paper(p, angles, Vec3::Zero(), w.thrust_n, 0, 0, 0, 0);
  EXPECT_NEAR(d.accel_T.x(), -m.xdd, 1e-12);
  EXPECT_NEAR(d.accel_T.y(), -m.ydd, 1e-12);
  EXPECT_NEAR(d.accel_T.z(), -m.zdd, 1e-12);
  // Rotation: the paper writes Euler-angle accelerations, equal to body-rate ones when level.
  s = at_height(1.0, {0.0, 0.0, deg_to_rad(33.0)});
  s.omega_B = Vec3(0.4, -0.7, 1.3);
  w.torque_nm = Vec3(0.21 * 1.5, 0.21 * -0.8, 0.05);  // L·U2, L·U3, U4
  w.rotor_speed_sum_rad_s = 37.0;                     // Ω
  const Derivatives r = rigid_body(p, s, w, Vec3::Zero(), 1.0);
  const PaperModel q = paper(p, {}, s.omega_B, w.thrust_n, 1.5, -0.8, 0.05, 37.0);
  EXPECT_NEAR(r.alpha_B.x(), q.phidd, 1e-9);
  EXPECT_NEAR(r.alpha_B.y(), q.thetadd, 1e-9);
  EXPECT_NEAR(r.alpha_B.z(), q.psidd, 1e-9);
}

TEST(Vehicle, MixerMakesTheThrustAndTorquesAsked) {
  const Vehicle v(VehicleParams::pelican());
  const Vec3 torque(0.12, -0.3, 0.02);
  VehicleState s;
  s.rotor_n = v.mix(16.0, torque);
  const Wrench w = Vehicle(VehicleParams::pelican(), s).wrench();
  EXPECT_NEAR(w.thrust_n, 16.0, 1e-12);
  EXPECT_NEAR(w.torque_nm.x(), torque.x(), 1e-12);
  EXPECT_NEAR(w.torque_nm.y(), torque.y(), 1e-12);
  EXPECT_NEAR(w.torque_nm.z(), torque.z(), 1e-12);
  // Rotor limits: never below zero nor above a quarter of the maximum.
  for (double t : v.mix(40.0, Vec3(5.0, 0.0, 0.0))) {
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 0.25 * VehicleParams::pelican().max_thrust_n);
  }
}

TEST(Vehicle, HoverCollectiveHoldsStillAndTheAccelerometerReadsMinusG) {
  for (const VehicleParams& p : {VehicleParams::pelican(), VehicleParams::draganflyer()}) {
    Vehicle v(p, hovering(p, 2.0));
    run(v, StickCommand::neutral(p.hover_collective()), 5.0);
    EXPECT_LT((v.state().p_TB - Vec3(0.0, 0.0, -2.0)).norm(), 1e-6) << p.name;
    EXPECT_LT(v.state().v_T.norm(), 1e-6) << p.name;
    EXPECT_NEAR(v.specific_force_B().z(), -kG, 1e-6) << p.name;
    EXPECT_NEAR(p.hover_collective(), 0.5, 0.01) << p.name << ": [control] hover_collective";
  }
}

TEST(Vehicle, ZeroCollectiveFallsFreely) {
  const VehicleParams p = no_drag(VehicleParams::pelican());
  VehicleState s = at_height(10.0);  // rotors at rest
  Vehicle v(p, s);
  run(v, StickCommand::neutral(0.0), 1.0);
  EXPECT_NEAR(v.state().v_T.z(), kG * 1.0, 1e-9);
  EXPECT_NEAR(v.state().p_TB.z(), -10.0 + 0.5 * kG, 1e-9);
  EXPECT_NEAR(v.specific_force_B().norm(), 0.0, 1e-9) << "an accelerometer in free fall reads 0";
}

// The paper's linearised model (ẍ = gθ, ÿ = −gφ in its frame; in ours a nose-down pitch
// accelerates forward): a small held tilt at hover thrust accelerates by g·tan(tilt).
TEST(Vehicle, SmallTiltAcceleratesAsTheLinearisedModel) {
  VehicleParams p = no_drag(VehicleParams::pelican());
  p.stabilisation = Stabilisation::kAngle;
  Vehicle v(p, hovering(p, 5.0));
  // Pitch stick forward for 2° nose down (full stick = 30°); the collective makes up cos(2°).
  const double stick = 2.0 / 30.0;
  const double tilt = deg_to_rad(2.0);
  StickCommand c{p.hover_collective() / std::cos(tilt), 0.0, stick, 0.0};
  run(v, c, 2.0);  // settle the angle loop
  const double vx0 = v.state().v_T.x();
  run(v, c, 1.0);
  const double ax = v.state().v_T.x() - vx0;
  EXPECT_NEAR(ax, kG * std::tan(tilt), 0.01 * kG * tilt);
  EXPECT_NEAR(v.state().v_T.y(), 0.0, 1e-6);
  const EulerZyx e = euler_from_rotation(v.state().q_TB.toRotationMatrix());
  EXPECT_NEAR(e.pitch_rad, -tilt, deg_to_rad(0.05));
  // And roll right accelerates right.
  Vehicle r(p, hovering(p, 5.0));
  run(r, StickCommand{p.hover_collective() / std::cos(tilt), stick, 0.0, 0.0}, 2.0);
  EXPECT_GT(r.state().v_T.y(), 0.0);
}

TEST(Vehicle, RateModeSticksCommandBodyRates) {
  const VehicleParams p = VehicleParams::pelican();
  Vehicle v(p, hovering(p, 20.0));
  run(v, StickCommand{p.hover_collective(), 0.1, 0.0, 0.0}, 0.5);
  EXPECT_NEAR(v.state().omega_B.x(), 0.1 * p.full_rate_rad_s, 0.02 * 0.1 * p.full_rate_rad_s);
  Vehicle y(p, hovering(p, 20.0));
  run(y, StickCommand{p.hover_collective(), 0.0, 0.0, 0.2}, 1.0);
  EXPECT_NEAR(y.state().omega_B.z(), 0.2 * p.full_yaw_rate_rad_s,
              0.03 * 0.2 * p.full_yaw_rate_rad_s);
  const EulerZyx e = euler_from_rotation(y.state().q_TB.toRotationMatrix());
  EXPECT_GT(e.yaw_rad, 0.0) << "yaw stick right turns clockwise seen from above";
  // Pitch stick forward: nose down.
  Vehicle f(p, hovering(p, 20.0));
  run(f, StickCommand{p.hover_collective(), 0.0, 0.1, 0.0}, 0.3);
  EXPECT_LT(f.state().omega_B.y(), 0.0);
}

TEST(Vehicle, MotorLagDelaysTheThrust) {
  const VehicleParams p = VehicleParams::pelican();
  Vehicle v(p, at_height(5.0));  // rotors at rest
  run(v, StickCommand::neutral(0.6), p.motor_time_constant_s);
  const double t = v.wrench().thrust_n;
  EXPECT_NEAR(t, 0.6 * p.max_thrust_n * (1.0 - std::exp(-1.0)), 0.01 * p.max_thrust_n);
}

TEST(Vehicle, DragTakesTheVehicleToTheWindSpeed) {
  const VehicleParams p = VehicleParams::pelican();
  Vehicle v(p, hovering(p, 5.0));
  const Vec3 wind(1.5, -0.5, 0.0);
  for (int i = 0; i < 40000; ++i) {
    v.step(StickCommand::neutral(p.hover_collective()), kDt, wind, 1e6);
  }
  EXPECT_NEAR(v.state().v_T.x(), 1.5, 0.01);
  EXPECT_NEAR(v.state().v_T.y(), -0.5, 0.01);
}

TEST(Vehicle, GroundEffectAndTouchdown) {
  const VehicleParams p = VehicleParams::pelican();
  Vehicle v(p, hovering(p, 1.0));
  EXPECT_NEAR(v.ground_effect(10.0), 1.0, 1e-4);
  EXPECT_GT(v.ground_effect(0.1), 1.05);
  EXPECT_NEAR(v.ground_effect(0.0), 1.0 / (1.0 - 0.25), 1e-12) << "held below R/2";
  // Descend on a reduced collective onto a deck at z = 0.
  double t = 0.0;
  while (!v.state().on_ground && t < 10.0) {
    v.step(StickCommand::neutral(0.9 * p.hover_collective()), kDt, Vec3::Zero(), 0.0);
    t += kDt;
  }
  ASSERT_TRUE(v.state().on_ground);
  EXPECT_EQ(v.touchdowns(), 1u);
  EXPECT_GT(v.touchdown_speed_m_s(), 0.3);
  EXPECT_LT(v.touchdown_speed_m_s(), 3.0);
  EXPECT_DOUBLE_EQ(v.state().p_TB.z(), 0.0);
  // On the ground the rotors gain a third (ground effect held at h = R/2): 0.9 of the hover
  // collective would lift it again, 0.7 does not.
  run(v, StickCommand::neutral(0.7 * p.hover_collective()), 1.0, 0.0);
  EXPECT_TRUE(v.state().on_ground) << "less thrust than weight stays down";
  run(v, StickCommand::neutral(0.8), 1.0, 0.0);
  EXPECT_FALSE(v.state().on_ground) << "more thrust lifts off";
  EXPECT_LT(v.state().p_TB.z(), -0.1);
}

TEST(Vehicle, SameInputsSameBitsAndNoAllocation) {
  const VehicleParams p = VehicleParams::draganflyer();
  auto fly = [&] {
    Vehicle v(p, hovering(p, 1.0));
    for (int i = 0; i < 5000; ++i) {
      const double s = std::sin(i * 0.003);
      v.step(StickCommand{p.hover_collective() + 0.05 * s, 0.2 * s, -0.1 * s, 0.05}, kDt,
             Vec3(0.3, 0.1, 0.0), 0.5);
    }
    return v.state();
  };
  const VehicleState a = fly();
  const VehicleState b = fly();
  EXPECT_EQ(std::memcmp(a.p_TB.data(), b.p_TB.data(), sizeof(double) * 3), 0);
  EXPECT_EQ(std::memcmp(a.q_TB.coeffs().data(), b.q_TB.coeffs().data(), sizeof(double) * 4), 0);
  Vehicle v(p, hovering(p, 1.0));
  AllocationScope scope;
  for (int i = 0; i < 1000; ++i) {
    v.step(StickCommand::neutral(p.hover_collective()), kDt);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(VehicleFile, ShippedFilesAreThePresets) {
  const std::string dir = std::string(DECKHAND_SOURCE_DIR) + "/config/vehicles/";
  for (const VehicleParams& want : {VehicleParams::pelican(), VehicleParams::draganflyer()}) {
    const VehicleParams got = load_vehicle_file(dir + want.name + ".toml");
    EXPECT_EQ(got.name, want.name);
    EXPECT_DOUBLE_EQ(got.mass_kg, want.mass_kg);
    EXPECT_TRUE(got.inertia_kg_m2.isApprox(want.inertia_kg_m2, 1e-12));
    EXPECT_DOUBLE_EQ(got.arm_m, want.arm_m);
    EXPECT_DOUBLE_EQ(got.rotor_inertia_kg_m2, want.rotor_inertia_kg_m2);
    EXPECT_DOUBLE_EQ(got.max_thrust_n, want.max_thrust_n);
    EXPECT_DOUBLE_EQ(got.max_rotor_speed_rad_s, want.max_rotor_speed_rad_s);
    EXPECT_DOUBLE_EQ(got.yaw_torque_per_thrust_m, want.yaw_torque_per_thrust_m);
    EXPECT_DOUBLE_EQ(got.motor_time_constant_s, want.motor_time_constant_s);
    EXPECT_TRUE(got.drag_per_s.isApprox(want.drag_per_s, 1e-12));
    EXPECT_DOUBLE_EQ(got.rotor_radius_m, want.rotor_radius_m);
    EXPECT_NEAR(got.full_rate_rad_s, want.full_rate_rad_s, 1e-4);
    EXPECT_NEAR(got.full_angle_rad, want.full_angle_rad, 1e-4);
    EXPECT_NEAR(got.full_yaw_rate_rad_s, want.full_yaw_rate_rad_s, 1e-4);
    EXPECT_EQ(got.stabilisation, want.stabilisation);
  }
}

TEST(VehicleFile, ErrorsNameTheLineAndKey) {
  auto error_of = [](const std::string& text) {
    try {
      TomlDocument doc = TomlDocument::parse(text, "v.toml");
      TableReader root = doc.root();
      read_vehicle(root);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("mass_kg = 1.0\nmas_kg = 2\n").find("v.toml:2"), std::string::npos);
  EXPECT_NE(error_of("mass_kg = 1.0\nmas_kg = 2\n").find("mas_kg"), std::string::npos);
  EXPECT_NE(error_of("mass_kg = 2.0\nmax_thrust_n = 15.0\n").find("max_thrust_n"),
            std::string::npos);
  EXPECT_NE(error_of("[stabilisation]\nmode = \"acro\"\n").find("v.toml:2"), std::string::npos);
  EXPECT_NE(error_of("inertia_kg_m2 = [1, 2]\n").find("inertia_kg_m2"), std::string::npos);
  EXPECT_EQ(error_of("mass_kg = 1.0\n"), "no error");
}

}  // namespace
}  // namespace deckhand::sim
