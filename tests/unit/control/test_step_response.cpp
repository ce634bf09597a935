// Step responses of the closed loops on the paper's linearised model (vehicle_model.h), with
// the bounds documented in docs/ekf.md ("Control").
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>

#include "control/landing_controller.h"
#include "core/alloc_counter.h"
#include "vehicle_model.h"

namespace deckhand::control {
namespace {

using testing::VehicleModel;

struct StepMetrics {
  double overshoot = 0.0;   // fraction of the step
  double settling_s = 0.0;  // last time outside ±5 % of the step
  double final_error = 0.0;
  double max_tilt_rad = 0.0;
  bool sticks_in_range = true;
  double max_stick_step = 0.0;
};

// Runs `seconds` from a hover at the origin of the model toward `sp`, measuring `output`.
StepMetrics run_step(const ControlConfig& config, const Setpoint& sp,
                     const std::function<double(const VehicleModel&)>& output, double target,
                     double start, double seconds, int delay_steps = 0) {
  VehicleModel m;
  m.config = config;
  LandingController ctl(config);
  const double dt = 1.0 / config.loop_rate_hz;
  ctl.reset(m.nav(0), StickCommand::neutral(config.hover_collective));
  StepMetrics r;
  const double step = target - start;
  double peak = 0.0;
  std::vector<est::NavState> delayed(static_cast<std::size_t>(delay_steps) + 1, m.nav(0));
  StickCommand prev = StickCommand::neutral(config.hover_collective);
  const int n = static_cast<int>(seconds * config.loop_rate_hz);
  for (int k = 0; k < n; ++k) {
    const std::int64_t t_ns = static_cast<std::int64_t>(k) * 1'000'000'000 /
                              static_cast<std::int64_t>(config.loop_rate_hz);
    delayed.push_back(m.nav(t_ns));
    const est::NavState nav = delayed.front();
    delayed.erase(delayed.begin());
    const StickCommand u = ctl.step(nav, sp);
    r.sticks_in_range &= u.in_range();
    r.max_stick_step = std::max({r.max_stick_step, std::fabs(u.roll - prev.roll),
                                 std::fabs(u.pitch - prev.pitch), std::fabs(u.yaw - prev.yaw)});
    prev = u;
    m.step(u, dt);
    const double y = output(m);
    peak = std::max(peak, (y - start) / step);
    if (std::fabs(y - target) > 0.05 * std::fabs(step)) {
      r.settling_s = (k + 1) * dt;
    }
    r.max_tilt_rad = std::max({r.max_tilt_rad, std::fabs(m.roll), std::fabs(m.pitch)});
  }
  r.overshoot = std::max(0.0, peak - 1.0);
  r.final_error = std::fabs(output(m) - target);
  return r;
}

void print(const char* name, const StepMetrics& r) {
  std::printf(
      "%-28s overshoot %5.1f %%  settling(5%%) %5.2f s  final error %.4f  max tilt "
      "%.1f deg\n",
      name, 100.0 * r.overshoot, r.settling_s, r.final_error, rad_to_deg(r.max_tilt_rad));
}

Setpoint hover_at(const Vec3& p, double yaw = 0.0) {
  Setpoint sp;
  sp.p_T = p;
  sp.yaw_rad = yaw;
  return sp;
}

// Documented bounds (docs/ekf.md): x/y 0.3 m step ≤ 10 % overshoot, settled (±5 %) in 4 s in
// both stabilisation modes; z 0.2 m step ≤ 5 %, 3 s; yaw 30° step ≤ 10 %, 2.5 s.
TEST(StepResponse, XInRateMode) {
  const ControlConfig c;
  const StepMetrics r = run_step(
      c, hover_at(Vec3(0.3, 0.0, -0.6)), [](const VehicleModel& m) { return m.p(0); }, 0.3, 0.0,
      10.0);
  print("x, rate mode", r);
  EXPECT_LT(r.overshoot, 0.10);
  EXPECT_LT(r.settling_s, 4.0);
  EXPECT_LT(r.final_error, 0.005);
  EXPECT_TRUE(r.sticks_in_range);
}

TEST(StepResponse, YInRateMode) {
  const ControlConfig c;
  const StepMetrics r = run_step(
      c, hover_at(Vec3(0.0, -0.3, -0.6)), [](const VehicleModel& m) { return m.p(1); }, -0.3, 0.0,
      10.0);
  print("y, rate mode", r);
  EXPECT_LT(r.overshoot, 0.10);
  EXPECT_LT(r.settling_s, 4.0);
}

TEST(StepResponse, XInAngleMode) {
  ControlConfig c;
  c.stabilisation = Stabilisation::kAngle;
  const StepMetrics r = run_step(
      c, hover_at(Vec3(0.3, 0.0, -0.6)), [](const VehicleModel& m) { return m.p(0); }, 0.3, 0.0,
      10.0);
  print("x, angle mode", r);
  EXPECT_LT(r.overshoot, 0.10);
  EXPECT_LT(r.settling_s, 4.0);
}

TEST(StepResponse, XWithVisionLatencyUncompensated) {
  // What the EKF's delay compensation avoids: feeding 80 ms old positions straight in.
  const ControlConfig c;
  const StepMetrics r = run_step(
      c, hover_at(Vec3(0.3, 0.0, -0.6)), [](const VehicleModel& m) { return m.p(0); }, 0.3, 0.0,
      10.0, 16);
  print("x, 80 ms stale state", r);
  EXPECT_LT(r.overshoot, 0.6);  // still stable, but clearly worse
  EXPECT_LT(r.final_error, 0.01);
}

TEST(StepResponse, Z) {
  const ControlConfig c;
  const StepMetrics r = run_step(
      c, hover_at(Vec3(0.0, 0.0, -0.4)), [](const VehicleModel& m) { return m.p(2); }, -0.4, -0.6,
      8.0);
  print("z", r);
  EXPECT_LT(r.overshoot, 0.05);
  EXPECT_LT(r.settling_s, 3.0);
  EXPECT_LT(r.final_error, 0.002);
}

TEST(StepResponse, Yaw) {
  const ControlConfig c;
  const double target = deg_to_rad(30.0);
  const StepMetrics r = run_step(
      c, hover_at(Vec3(0.0, 0.0, -0.6), target), [](const VehicleModel& m) { return m.yaw; },
      target, 0.0, 6.0);
  print("yaw", r);
  EXPECT_LT(r.overshoot, 0.10);
  EXPECT_LT(r.settling_s, 2.5);
}

TEST(StepResponse, ZIntegralRemovesAConstantDisturbance) {
  // A wrong hover collective (payload): the integrator takes it out.
  VehicleModel m;
  ControlConfig c;
  m.config = c;
  m.config.hover_collective = 0.55;  // the vehicle really needs 10 % more
  LandingController ctl(c);
  ctl.reset(m.nav(0), StickCommand::neutral(c.hover_collective));
  const Setpoint sp = hover_at(Vec3(0.0, 0.0, -0.6));
  for (std::int64_t k = 0; k < 2000; ++k) {
    m.step(ctl.step(m.nav(k * 5'000'000), sp), 0.005);
  }
  EXPECT_NEAR(m.p(2), -0.6, 0.005);
}

// An estimated attitude a little off true level (on a moving deck the level frame rests on the
// IMU's own attitude solution): the lead alone holds a standing error of g·offset/K; the
// optional xy integral takes it out.
double xy_standing_error(double ki_per_s3) {
  VehicleModel m;
  ControlConfig c;
  c.xy_ki_per_s3 = ki_per_s3;
  m.config = c;
  LandingController ctl(c);
  ctl.reset(m.nav(0), StickCommand::neutral(c.hover_collective));
  const Setpoint sp = hover_at(Vec3(0.0, 0.0, -0.6));
  const double offset = deg_to_rad(0.35);    // what the estimate reads above the truth
  for (std::int64_t k = 0; k < 8000; ++k) {  // 40 s
    est::NavState nav = m.nav(k * 5'000'000);
    nav.attitude.roll_rad += offset;
    nav.R_TB = rotation_from_euler(nav.attitude);
    m.step(ctl.step(nav, sp), 0.005);
  }
  return std::hypot(m.p(0), m.p(1));
}

TEST(StepResponse, XyIntegralRemovesAnAttitudeOffset) {
  const double expected = 9.80665 * deg_to_rad(0.35) / ControlConfig{}.position.gain;
  const double lead_only = xy_standing_error(0.0);
  EXPECT_NEAR(lead_only, expected, 0.2 * expected);  // ≈ 5 cm
  EXPECT_LT(xy_standing_error(0.3), 0.003);
}

TEST(Limits, LargeStepRespectsTiltStickAndSlewLimits) {
  ControlConfig c;
  c.max_tilt_rad = deg_to_rad(10.0);
  const StepMetrics r = run_step(
      c, hover_at(Vec3(5.0, 0.0, -0.6)), [](const VehicleModel& m) { return m.p(0); }, 5.0, 0.0,
      6.0);
  EXPECT_TRUE(r.sticks_in_range);
  EXPECT_LE(r.max_stick_step, c.stick_slew_per_s / c.loop_rate_hz + 1e-12);
  // The attitude loop tracks the clamped reference (small transient overshoot allowed).
  EXPECT_LT(r.max_tilt_rad, deg_to_rad(11.5));
}

TEST(Limits, NoPositionHoldsLevel) {
  const ControlConfig c;
  LandingController ctl(c);
  VehicleModel m;
  m.config = c;
  m.p = Vec3(2.0, -1.0, -0.6);
  ctl.reset(m.nav(0), StickCommand::neutral(c.hover_collective));
  Setpoint sp = hover_at(Vec3::Zero());
  sp.p_T(2) = -0.6;
  sp.hold_position = false;
  for (std::int64_t k = 0; k < 400; ++k) {
    m.step(ctl.step(m.nav(k * 5'000'000), sp), 0.005);
  }
  EXPECT_NEAR(m.roll, 0.0, 1e-6);
  EXPECT_NEAR(m.pitch, 0.0, 1e-6);
  EXPECT_EQ(ctl.diagnostics().accel_cmd_H(0), 0.0);
}

// FAILSAFE with a velocity the estimator still vouches for: the vehicle, drifting at 0.4 m/s,
// is brought to rest (not to a position); with no velocity to trust it flies level.
TEST(Limits, FailsafeDampsTheVelocityItStillKnows) {
  ControlConfig c;
  EXPECT_EQ(c.failsafe_velocity_gain_per_s, 0.0) << "off by default";
  c.failsafe_velocity_gain_per_s = 1.0;
  LandingController ctl(c);
  VehicleModel m;
  m.config = c;
  m.p = Vec3(2.0, -1.0, -0.6);
  m.v = Vec3(0.4, -0.2, 0.0);
  ctl.reset(m.nav(0), StickCommand::neutral(c.hover_collective));
  Setpoint sp = hover_at(Vec3::Zero());
  sp.p_T(2) = -0.6;
  sp.hold_position = false;
  sp.damp_velocity = true;
  const Vec3 start = m.p;
  for (std::int64_t k = 0; k < 1600; ++k) {
    m.step(ctl.step(m.nav(k * 5'000'000), sp), 0.005);
  }
  EXPECT_LT(m.v.head<2>().norm(), 0.02);
  // Stopped within about v/k of where it started, not held at the set-point.
  EXPECT_LT((m.p - start).head<2>().norm(), 0.6);
  EXPECT_GT((m.p - start).head<2>().norm(), 0.2);
  EXPECT_LT(std::hypot(m.roll, m.pitch), deg_to_rad(1.0));
}

TEST(Limits, StepDoesNotAllocate) {
  const ControlConfig c;
  LandingController ctl(c);
  VehicleModel m;
  m.config = c;
  const Setpoint sp = hover_at(Vec3(0.3, 0.2, -0.5), 0.4);
  AllocationScope scope;
  for (std::int64_t k = 0; k < 1000; ++k) {
    m.step(ctl.step(m.nav(k * 5'000'000), sp), 0.005);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace deckhand::control
