// The simulator's IMU errors and moving deck (issue 9).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/alloc_counter.h"
#include "sim/deck_motion.h"
#include "sim/imu_model.h"

namespace deckhand::sim {
namespace {

constexpr double kStandardG = 9.80665;

// Hovering level (heading 0.7 rad) on the thrust that holds its weight: at rest in the air.
Vehicle resting(const VehicleParams& p) {
  VehicleState s;
  s.p_TB = Vec3(0.0, 0.0, -1.0);
  s.q_TB = Eigen::Quaterniond(rotation_from_euler({0.0, 0.0, 0.7}));
  s.rotor_n.fill(0.25 * p.mass_kg * kStandardG);
  return Vehicle(p, s);
}

TEST(ImuModel, WhiteNoiseHasTheDensityTimesRootRate) {
  ImuErrors e;
  e.gyro_bias_walk_rad_s2_rthz = 0.0;
  e.accel_bias_walk_m_s3_rthz = 0.0;
  e.gyro_bias_rad_s = Vec3(0.01, -0.02, 0.005);
  const double rate = 200.0;
  ImuModel imu(e, rate, 42);
  const Vehicle v = resting(VehicleParams::pelican());
  const int n = 40000;
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero(), asum = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    const ImuReading r = imu.sample(v, i / rate);
    const Vec3 g = r.gyro_B_rad_s - e.gyro_bias_rad_s;
    sum += g;
    sum2 += g.cwiseProduct(g);
    asum += r.accel_B_m_s2;
  }
  const double sigma = e.gyro_noise_rad_s_rthz * std::sqrt(rate);
  for (int k = 0; k < 3; ++k) {
    const double mean = sum[k] / n;
    const double sd = std::sqrt(sum2[k] / n - mean * mean);
    EXPECT_NEAR(sd, sigma, 0.02 * sigma) << k;
    EXPECT_LT(std::fabs(mean), 4.0 * sigma / std::sqrt(n)) << k;
  }
  // At rest the accelerometer reads g, pointing up (the thrust that holds the weight).
  const Vec3 f = asum / n;
  EXPECT_NEAR(f.norm(), kStandardG, 0.01);
  const Vec3 up_B = v.state().q_TB.toRotationMatrix().transpose() * Vec3(0.0, 0.0, -1.0);
  EXPECT_GT(f.normalized().dot(up_B), 0.9999);
}

TEST(ImuModel, BiasesWalkAsTheirDensity) {
  ImuErrors e;
  e.gyro_noise_rad_s_rthz = 0.0;
  e.accel_noise_m_s2_rthz = 0.0;
  const double rate = 100.0, seconds = 20.0;
  const Vehicle v = resting(VehicleParams::pelican());
  double var_g = 0.0, var_a = 0.0;
  const int runs = 200;
  for (int s = 0; s < runs; ++s) {
    ImuModel imu(e, rate, 1000 + static_cast<std::uint64_t>(s));
    for (int i = 0; i < static_cast<int>(seconds * rate); ++i) {
      imu.sample(v, i / rate);
    }
    var_g += imu.gyro_bias().squaredNorm() / 3.0;
    var_a += imu.accel_bias().squaredNorm() / 3.0;
  }
  var_g /= runs;
  var_a /= runs;
  const double want_g = e.gyro_bias_walk_rad_s2_rthz * e.gyro_bias_walk_rad_s2_rthz * seconds;
  const double want_a = e.accel_bias_walk_m_s3_rthz * e.accel_bias_walk_m_s3_rthz * seconds;
  EXPECT_NEAR(var_g, want_g, 0.15 * want_g);  // 600 samples of a χ² variance: ~6 % spread
  EXPECT_NEAR(var_a, want_a, 0.15 * want_a);
}

TEST(ImuModel, SeededVibrationAndTruthAttitude) {
  ImuErrors e;
  e.gyro_noise_rad_s_rthz = e.accel_noise_m_s2_rthz = 0.0;
  e.gyro_bias_walk_rad_s2_rthz = e.accel_bias_walk_m_s3_rthz = 0.0;
  e.vibration_m_s2 = 2.0;
  const Vehicle v = resting(VehicleParams::pelican());
  ImuModel imu(e, 1000.0, 7);
  const Vec3 f0 = v.specific_force_B();
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 5000; ++i) {
    const ImuReading r = imu.sample(v, i / 1000.0);
    const double dz = r.accel_B_m_s2.z() - f0.z();
    lo = std::min(lo, dz);
    hi = std::max(hi, dz);
    EXPECT_NEAR(r.attitude_NB.yaw_rad, 0.7, 1e-12);
  }
  EXPECT_NEAR(hi, 2.0, 0.05) << "amplitude at the hover rotor speed";
  EXPECT_NEAR(lo, -2.0, 0.05);
  // Same seed, same stream; another seed, another.
  ImuErrors noisy;
  ImuModel a(noisy, 200.0, 5), b(noisy, 200.0, 5), c(noisy, 200.0, 6);
  for (int i = 0; i < 100; ++i) {
    const ImuReading ra = a.sample(v, i / 200.0);
    const ImuReading rb = b.sample(v, i / 200.0);
    const ImuReading rc = c.sample(v, i / 200.0);
    ASSERT_EQ(ra.gyro_B_rad_s, rb.gyro_B_rad_s);
    ASSERT_EQ(ra.accel_B_m_s2, rb.accel_B_m_s2);
    if (i == 99) {
      EXPECT_NE(ra.gyro_B_rad_s, rc.gyro_B_rad_s);
    }
  }
  AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    a.sample(v, i / 200.0);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(DeckMotion, StillWithoutComponents) {
  const DeckMotion d(DeckMotionParams{});
  for (double t : {0.0, 1.3, 17.0}) {
    EXPECT_EQ(d.surface_z(t, 0.4, -0.2), 0.0);
    EXPECT_EQ(d.at(t).attitude.roll_rad, 0.0);
  }
}

TEST(DeckMotion, HeaveRollAndPitchAsTheirSinusoids) {
  DeckMotionParams p;
  p.heave[0] = {0.3, 0.1, 0.5};
  p.heave[1] = {0.05, 0.4, 0.0};
  p.roll[0] = {deg_to_rad(10.0), 0.12, 1.0};
  p.pitch[0] = {deg_to_rad(5.0), 0.08, -0.3};
  const DeckMotion d(p);
  for (double t : {0.0, 2.5, 9.1}) {
    const DeckState s = d.at(t);
    const double heave =
        0.3 * std::sin(2 * kPi * 0.1 * t + 0.5) + 0.05 * std::sin(2 * kPi * 0.4 * t);
    EXPECT_NEAR(s.heave_m, heave, 1e-12);
    const double h = 1e-5;
    EXPECT_NEAR(s.heave_rate_m_s, (d.at(t + h).heave_m - d.at(t - h).heave_m) / (2 * h), 1e-6);
    EXPECT_NEAR(s.attitude_rate_rad_s.x(),
                (d.at(t + h).attitude.roll_rad - d.at(t - h).attitude.roll_rad) / (2 * h), 1e-6);
    // The surface is the tilted plane through the heaving centre.
    EXPECT_NEAR(d.surface_z(t, 0.0, 0.0), s.heave_m, 1e-12);
    const Pose wd = s.world_from_deck();
    const Vec3 on_deck = wd.apply(Vec3(0.2, -0.15, 0.0));
    EXPECT_NEAR(d.surface_z(t, on_deck.x(), on_deck.y()), on_deck.z(), 1e-12);
  }
  // Roll right puts the right side (+y) down (+z).
  DeckMotionParams r;
  r.roll[0] = {deg_to_rad(10.0), 0.0, kPi / 2};  // held at +10°
  const DeckMotion rd(r);
  EXPECT_NEAR(rd.surface_z(3.0, 0.0, 0.5), 0.5 * std::tan(deg_to_rad(10.0)), 1e-12);
  EXPECT_NEAR(d.max_tilt(0.0, 20.0, 0.01), deg_to_rad(10.0), deg_to_rad(0.01));
  EXPECT_NEAR(d.surface_rate(2.0, 0.0, 0.0), d.at(2.0).heave_rate_m_s, 1e-6);
}

}  // namespace
}  // namespace deckhand::sim
