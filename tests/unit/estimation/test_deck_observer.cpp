// The moving-deck observer: levelling against a synthesised world (deck and vehicle attitudes
// known, the IMU's heading arbitrary), IMU attitude interpolation and refusal, the tilt
// predictor on a two-component swell (with and without IMU noise), the history and gap rules,
// a still deck that does not hold the landing off, and no allocation after construction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "core/alloc_counter.h"
#include "estimation/deck_observer.h"

namespace deckhand::est {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kVisionStepNs = kNsPerS / 30;  // 30 Hz
constexpr std::int64_t kImuStepNs = kNsPerS / 100;    // 100 Hz

std::int64_t deck_obs_ns(double s) {
  return std::llround(s * 1e9);
}
double deck_obs_s(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

Mat3 deck_obs_rot(double roll_deg, double pitch_deg, double yaw_deg) {
  return rotation_from_euler({deg_to_rad(roll_deg), deg_to_rad(pitch_deg), deg_to_rad(yaw_deg)});
}

// What the vision estimator reports for a vehicle at (R_WB, p_WB) over a deck at (R_WT, p_WT):
// the body pose in the deck frame.
VisionMeasurement deck_obs_measurement(std::int64_t t_ns, const Mat3& R_WT, const Vec3& p_WT,
                                       const Mat3& R_WB, const Vec3& p_WB) {
  VisionMeasurement m;
  m.t_capture_ns = t_ns;
  m.frame = static_cast<std::uint64_t>(t_ns / kVisionStepNs);
  m.status = VisionStatus::kOk;
  m.flags = kFlagAttitudeFromVision;
  m.target_from_body = Pose{R_WT.transpose() * R_WB, R_WT.transpose() * (p_WB - p_WT)};
  m.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  return m;
}

// A swell the model can represent: pitch a sum of two sinusoids, roll one, about a fixed
// heading. Angles in radians.
struct DeckObsSwell {
  double pitch_a1 = deg_to_rad(6.0), pitch_f1 = 0.10, pitch_ph1 = 0.4;
  double pitch_a2 = deg_to_rad(5.0), pitch_f2 = 0.115, pitch_ph2 = 1.3;
  double roll_a = deg_to_rad(1.5), roll_f = 0.13, roll_ph = 0.7;
  double yaw = deg_to_rad(30.0);

  double pitch(double t) const {
    return pitch_a1 * std::sin(2.0 * kPi * pitch_f1 * t + pitch_ph1) +
           pitch_a2 * std::sin(2.0 * kPi * pitch_f2 * t + pitch_ph2);
  }
  double roll(double t) const { return roll_a * std::sin(2.0 * kPi * roll_f * t + roll_ph); }
  double tilt(double t) const { return std::hypot(roll(t), pitch(t)); }
  Mat3 R_WT(double t) const { return rotation_from_euler({roll(t), pitch(t), yaw}); }
};

// Feeds [t0_s, t1_s) of a level, hovering vehicle over `swell`: IMU attitudes at 100 Hz (white
// noise of `imu_noise_rad` on roll and pitch, heading offset arbitrary), vision at 30 Hz.
// Returns the capture time of the last vision measurement.
std::int64_t deck_obs_feed(DeckObserver& obs, const DeckObsSwell& swell, double t0_s, double t1_s,
                           double imu_noise_rad, std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  const std::int64_t t0 = deck_obs_ns(t0_s);
  const std::int64_t t1 = deck_obs_ns(t1_s);
  const Mat3 R_WB = deck_obs_rot(0.0, 0.0, 75.0);
  const Vec3 p_WB(0.3, -0.2, -2.0);
  std::int64_t next_imu = t0;
  std::int64_t last = -1;
  VisionMeasurement out;
  for (std::int64_t t = t0; t < t1; t += kVisionStepNs) {
    // The IMU runs ahead of the capture time (frames arrive late), as on the vehicle.
    for (; next_imu <= t + deck_obs_ns(0.05); next_imu += kImuStepNs) {
      obs.add_attitude(next_imu, EulerZyx{imu_noise_rad * n01(rng), imu_noise_rad * n01(rng),
                                          deg_to_rad(-140.0)});
    }
    const double ts = deck_obs_s(t);
    const VisionMeasurement in =
        deck_obs_measurement(t, swell.R_WT(ts), Vec3(0.0, 0.0, 0.1), R_WB, p_WB);
    if (obs.level(in, out)) {
      last = t;
    }
  }
  return last;
}

struct DeckObsCase {
  double deck_roll_deg, deck_pitch_deg, deck_yaw_deg;
  double body_roll_deg, body_pitch_deg, body_yaw_deg;
  Vec3 p_WT, p_WB;
};

TEST(DeckObserver, LevelsAgainstGroundTruthWhateverTheImuHeading) {
  const std::vector<DeckObsCase> cases = {
      {8.0, -5.0, 0.0, 3.0, -2.0, 40.0, Vec3(10.0, 20.0, 0.3), Vec3(11.2, 19.3, -3.5)},
      {-6.0, 4.0, 70.0, -4.0, 7.0, -120.0, Vec3(-3.0, 5.0, 0.0), Vec3(-2.5, 4.1, -1.2)},
      {2.5, 9.0, -150.0, 10.0, 1.0, 175.0, Vec3(0.0, 0.0, -0.4), Vec3(0.8, 0.6, -6.0)},
  };
  // The IMU's heading is magnetic or free-running: none of these may change the result.
  const std::vector<double> imu_yaw_offsets = {0.0, 1.1, -2.9, kPi};
  const std::int64_t t = deck_obs_ns(2.0);
  for (const DeckObsCase& c : cases) {
    for (double yaw_offset : imu_yaw_offsets) {
      SCOPED_TRACE(testing::Message()
                   << "deck yaw " << c.deck_yaw_deg << " imu yaw offset " << yaw_offset);
      DeckObserver obs{DeckMotionConfig{}};
      const Mat3 R_WT = deck_obs_rot(c.deck_roll_deg, c.deck_pitch_deg, c.deck_yaw_deg);
      const Mat3 R_WB = deck_obs_rot(c.body_roll_deg, c.body_pitch_deg, c.body_yaw_deg);
      EulerZyx imu = euler_from_rotation(R_WB);
      imu.yaw_rad = wrap_pi(imu.yaw_rad + yaw_offset);
      obs.add_attitude(t - deck_obs_ns(0.01), imu);
      obs.add_attitude(t + deck_obs_ns(0.01), imu);

      VisionMeasurement in = deck_obs_measurement(t, R_WT, c.p_WT, R_WB, c.p_WB);
      in.frame = 42;
      in.covariance.topLeftCorner<3, 3>() = Vec3(1e-4, 4e-4, 9e-4).asDiagonal();
      VisionMeasurement out;
      ASSERT_TRUE(obs.level(in, out));

      // L: at the deck centre, z along gravity, x along the deck's heading.
      const Mat3 R_WL = deck_obs_rot(0.0, 0.0, c.deck_yaw_deg);
      const Mat3 R_LB = R_WL.transpose() * R_WB;
      const Vec3 p_LB = R_WL.transpose() * (c.p_WB - c.p_WT);
      EXPECT_LT((out.target_from_body.p - p_LB).norm(), 1e-9) << out.target_from_body.p.transpose();
      EXPECT_LT((out.target_from_body.R - R_LB).norm(), 1e-9);
      const EulerZyx e = euler_from_rotation(out.target_from_body.R);
      EXPECT_NEAR(e.roll_rad, deg_to_rad(c.body_roll_deg), 1e-9);
      EXPECT_NEAR(e.pitch_rad, deg_to_rad(c.body_pitch_deg), 1e-9);
      EXPECT_NEAR(wrap_pi(e.yaw_rad - deg_to_rad(c.body_yaw_deg - c.deck_yaw_deg)), 0.0, 1e-9);

      EXPECT_NEAR(obs.latest().roll_rad, deg_to_rad(c.deck_roll_deg), 1e-9);
      EXPECT_NEAR(obs.latest().pitch_rad, deg_to_rad(c.deck_pitch_deg), 1e-9);
      EXPECT_EQ(obs.latest().t_ns, t);

      // The position covariance follows the position into L.
      const Mat3 R_LT = R_WL.transpose() * R_WT;
      const Mat3 cov_L = R_LT * in.covariance.topLeftCorner<3, 3>() * R_LT.transpose();
      EXPECT_LT((out.covariance.topLeftCorner<3, 3>() - cov_L).norm(), 1e-15);
      EXPECT_EQ(out.t_capture_ns, t);
      EXPECT_EQ(out.frame, 42u);
      EXPECT_TRUE(out.ok());
      EXPECT_EQ(obs.counters().levelled, 1u);
      EXPECT_EQ(obs.counters().no_attitude, 0u);
    }
  }
}

TEST(DeckObserver, InterpolatesTheImuAttitudeAtTheCaptureTime) {
  DeckObserver obs{DeckMotionConfig{}};
  const std::int64_t ta = deck_obs_ns(1.00);
  const std::int64_t tb = deck_obs_ns(1.02);
  obs.add_attitude(ta - deck_obs_ns(0.02), {deg_to_rad(-9.0), deg_to_rad(9.0), 0.0});
  obs.add_attitude(ta, {deg_to_rad(2.0), deg_to_rad(-1.0), 0.3});
  obs.add_attitude(tb, {deg_to_rad(4.0), deg_to_rad(3.0), 0.2});
  obs.add_attitude(tb + deck_obs_ns(0.02), {deg_to_rad(9.0), deg_to_rad(-9.0), 0.1});
  // A quarter of the way from a to b: the vehicle really is at the interpolated attitude over a
  // level deck, so any other weighting shows up as a deck tilt.
  const std::int64_t tc = ta + (tb - ta) / 4;
  const Mat3 R_WB = deck_obs_rot(2.5, 0.0, 17.0);
  const VisionMeasurement in =
      deck_obs_measurement(tc, Mat3::Identity(), Vec3::Zero(), R_WB, Vec3(0.1, 0.2, -1.0));
  VisionMeasurement out;
  ASSERT_TRUE(obs.level(in, out));
  EXPECT_NEAR(obs.latest().roll_rad, 0.0, 1e-12);
  EXPECT_NEAR(obs.latest().pitch_rad, 0.0, 1e-12);
  const EulerZyx e = euler_from_rotation(out.target_from_body.R);
  EXPECT_NEAR(e.roll_rad, deg_to_rad(2.5), 1e-12);
  EXPECT_NEAR(e.pitch_rad, 0.0, 1e-12);
}

bool deck_obs_untouched(const VisionMeasurement& out) {
  return out.frame == 777u && out.t_capture_ns == 123 &&
         out.target_from_body.p == Vec3(9.0, 9.0, 9.0) && out.status == VisionStatus::kLost;
}

VisionMeasurement deck_obs_sentinel() {
  VisionMeasurement out;
  out.frame = 777;
  out.t_capture_ns = 123;
  out.target_from_body.p = Vec3(9.0, 9.0, 9.0);
  out.status = VisionStatus::kLost;
  return out;
}

TEST(DeckObserver, RefusesWithoutAFreshAttitudeOrAPose) {
  DeckMotionConfig config;
  config.attitude_max_age_s = 0.3;
  DeckObserver obs{config};
  const Mat3 R_WT = deck_obs_rot(3.0, 2.0, 0.0);
  const auto at = [&](std::int64_t t) {
    return deck_obs_measurement(t, R_WT, Vec3::Zero(), Mat3::Identity(), Vec3(0.0, 0.0, -1.0));
  };
  VisionMeasurement out = deck_obs_sentinel();

  EXPECT_FALSE(obs.level(at(deck_obs_ns(1.0)), out)) << "no attitude at all";
  EXPECT_EQ(obs.counters().no_attitude, 1u);
  EXPECT_TRUE(deck_obs_untouched(out));

  obs.add_attitude(deck_obs_ns(1.0), {});
  EXPECT_FALSE(obs.level(at(deck_obs_ns(1.31)), out)) << "newest attitude 0.31 s old";
  EXPECT_EQ(obs.counters().no_attitude, 2u);
  EXPECT_TRUE(deck_obs_untouched(out));

  VisionMeasurement lost = at(deck_obs_ns(1.05));
  lost.status = VisionStatus::kLost;
  EXPECT_FALSE(obs.level(lost, out)) << "no pose in the measurement";
  EXPECT_EQ(obs.counters().no_attitude, 3u);
  EXPECT_TRUE(deck_obs_untouched(out));
  EXPECT_EQ(obs.counters().levelled, 0u);

  // Just inside the age limit, the newest attitude (level) is used as is.
  EXPECT_TRUE(obs.level(at(deck_obs_ns(1.29)), out));
  EXPECT_EQ(obs.counters().no_attitude, 3u);
  EXPECT_EQ(obs.counters().levelled, 1u);
  EXPECT_NEAR(obs.latest().roll_rad, deg_to_rad(3.0), 1e-12);
  EXPECT_NEAR(obs.latest().pitch_rad, deg_to_rad(2.0), 1e-12);
}

// Prediction errors of a fed observer at the horizons of a landing decision.
struct DeckObsErrors {
  double at_h1, at_h2, at_h4;  // |predicted − true| tilt vector at +1, +2, +4 s [rad]
  double max_tilt_predicted, max_tilt_true;  // over [t, t + 5 s]
};

DeckObsErrors deck_obs_predict(double imu_noise_rad, std::uint64_t seed) {
  const DeckObsSwell swell;
  DeckObserver obs{DeckMotionConfig{}};
  std::mt19937_64 rng(seed);
  const std::int64_t t = deck_obs_feed(obs, swell, 100.0, 120.0, imu_noise_rad, rng);
  EXPECT_TRUE(obs.predictable());
  DeckObsErrors r{};
  double* const errors[] = {&r.at_h1, &r.at_h2, &r.at_h4};
  const double horizons[] = {1.0, 2.0, 4.0};
  for (int i = 0; i < 3; ++i) {
    const std::int64_t th = t + deck_obs_ns(horizons[i]);
    const DeckTilt p = obs.predicted(th);
    const double ts = deck_obs_s(th);
    *errors[i] = std::hypot(p.roll_rad - swell.roll(ts), p.pitch_rad - swell.pitch(ts));
    std::printf("+%.0f s: tilt error %.4f deg\n", horizons[i], rad_to_deg(*errors[i]));
  }
  const double horizon = 5.0;
  r.max_tilt_predicted = obs.predicted_max_tilt_rad(t, horizon);
  r.max_tilt_true = 0.0;
  for (double s = deck_obs_s(t); s <= deck_obs_s(t) + horizon; s += 0.001) {
    r.max_tilt_true = std::max(r.max_tilt_true, swell.tilt(s));
  }
  std::printf("max tilt over 5 s: predicted %.4f deg, true %.4f deg, fit residual %.4f deg\n",
              rad_to_deg(r.max_tilt_predicted), rad_to_deg(r.max_tilt_true),
              rad_to_deg(obs.fit_residual_rad()));
  return r;
}

// Two sinusoids are exactly an AR(4) process, but the series is of 0.5 s bin means of 30 fps
// poses (14 or 15 to a bin) read between bin centres by linear interpolation: not exact, and
// the price of the noise immunity the next test shows. Measured 0.05°, 0.06°, 0.36° at 1, 2 and
// 4 s; a sixth of the 3° touchdown bound at 4 s is the requirement.
TEST(DeckObserver, PredictsATwoComponentSwell) {
  const DeckObsErrors r = deck_obs_predict(0.0, 1);
  EXPECT_LT(r.at_h1, deg_to_rad(0.15));
  EXPECT_LT(r.at_h2, deg_to_rad(0.15));
  EXPECT_LT(r.at_h4, deg_to_rad(0.5));
  // The predicted maximum may err high by the bin grid's extra reach (half a bin of motion).
  EXPECT_GE(r.max_tilt_predicted, r.max_tilt_true - deg_to_rad(0.1));
  EXPECT_LT(r.max_tilt_predicted, r.max_tilt_true + deg_to_rad(0.5));
}

// 0.1° white noise on the IMU attitude (errors-in-variables for a one-step least-squares AR
// fit), averaged down by the bins. Measured 0.34°, 0.50°, 0.16° at 1, 2, 4 s and the 5-s maximum
// 0.5° high (with 10 Hz interpolated samples instead of bins it was 0.8°, 1.9°, 2.4° and 1.7°
// low — low is what would clear a landing that should wait).
TEST(DeckObserver, PredictsATwoComponentSwellWithImuNoise) {
  const DeckObsErrors r = deck_obs_predict(deg_to_rad(0.1), 2);
  EXPECT_LT(r.at_h1, deg_to_rad(0.8));
  EXPECT_LT(r.at_h2, deg_to_rad(1.0));
  EXPECT_LT(r.at_h4, deg_to_rad(1.0));
  EXPECT_GE(r.max_tilt_predicted, r.max_tilt_true - deg_to_rad(0.5));
  EXPECT_LT(r.max_tilt_predicted, r.max_tilt_true + deg_to_rad(1.0));
}

// predicted() promises the tilt at t_ns; the model runs on 0.5 s bins, so a request between two
// must interpolate, not return the next bin's value (at this swell's 4°/s up to 2° off).
// Measured 0.31° worst.
TEST(DeckObserver, PredictsAtTheRequestedTimeBetweenSlots) {
  const DeckObsSwell swell;
  DeckObserver obs{DeckMotionConfig{}};
  std::mt19937_64 rng(3);
  const std::int64_t t = deck_obs_feed(obs, swell, 100.0, 115.0, 0.0, rng);
  ASSERT_TRUE(obs.predictable());
  double worst = 0.0;
  for (double h = 0.5; h < 1.5; h += 0.013) {
    const std::int64_t th = t + deck_obs_ns(h);
    const DeckTilt p = obs.predicted(th);
    const double ts = deck_obs_s(th);
    worst = std::max(worst, std::hypot(p.roll_rad - swell.roll(ts), p.pitch_rad - swell.pitch(ts)));
  }
  std::printf("worst error over +0.5..1.5 s at arbitrary times: %.4f deg\n", rad_to_deg(worst));
  EXPECT_LT(worst, deg_to_rad(0.4));
}

TEST(DeckObserver, PredictsOnlyAfterMinHistoryAndRestartsAfterAGap) {
  DeckMotionConfig config;
  config.min_history_s = 10.0;
  DeckObserver obs{config};
  const DeckObsSwell swell;
  std::mt19937_64 rng(4);
  const std::int64_t now = deck_obs_ns(2.0);
  // Not a landing decision before the history is there: the slot at the first frame counts, so
  // a 10 s history is at most one 0.5 s bin short of complete.
  deck_obs_feed(obs, swell, 50.0, 59.85, 0.0, rng);
  EXPECT_FALSE(obs.predictable());
  EXPECT_EQ(obs.predicted_max_tilt_rad(now, 5.0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(obs.predicted(deck_obs_ns(61.0)).t_ns, obs.latest().t_ns) << "the newest measured";
  EXPECT_EQ(obs.counters().fits, 0u);
  deck_obs_feed(obs, swell, 59.85, 60.05, 0.0, rng);
  EXPECT_TRUE(obs.predictable());
  // The first fit, on the shortest history allowed, must already be a sane forecast.
  EXPECT_LT(obs.predicted_max_tilt_rad(deck_obs_ns(60.0), 5.0), deg_to_rad(20.0));
  EXPECT_GT(obs.counters().fits, 0u);

  // A 0.9 s dropout is bridged ...
  deck_obs_feed(obs, swell, 60.95, 62.0, 0.0, rng);
  EXPECT_EQ(obs.counters().series_resets, 0u);
  EXPECT_TRUE(obs.predictable());
  // ... a 1.5 s one is not: the fit would join two unrelated stretches.
  deck_obs_feed(obs, swell, 63.5, 64.0, 0.0, rng);
  EXPECT_EQ(obs.counters().series_resets, 1u);
  EXPECT_FALSE(obs.predictable());
  EXPECT_EQ(obs.predicted_max_tilt_rad(deck_obs_ns(64.0), 5.0),
            std::numeric_limits<double>::infinity());
  deck_obs_feed(obs, swell, 64.0, 73.35, 0.0, rng);
  EXPECT_FALSE(obs.predictable());
  deck_obs_feed(obs, swell, 73.35, 73.55, 0.0, rng);
  EXPECT_TRUE(obs.predictable());
  EXPECT_EQ(obs.counters().series_resets, 1u);
}

TEST(DeckObserver, StillDeckDoesNotHoldOffTheLanding) {
  DeckObsSwell still;
  still.pitch_a1 = still.pitch_a2 = still.roll_a = 0.0;
  DeckObserver obs{DeckMotionConfig{}};
  std::mt19937_64 rng(5);
  const std::int64_t t = deck_obs_feed(obs, still, 10.0, 40.0, deg_to_rad(0.1), rng);
  ASSERT_TRUE(obs.predictable());
  const double max_tilt = obs.predicted_max_tilt_rad(t, 5.0);
  std::printf("still deck: predicted max tilt over 5 s %.4f deg, fit residual %.4f deg\n",
              rad_to_deg(max_tilt), rad_to_deg(obs.fit_residual_rad()));
  EXPECT_LT(max_tilt, deg_to_rad(0.5));
  EXPECT_LT(max_tilt, obs.config().touchdown_max_tilt_rad);
  EXPECT_TRUE(std::isfinite(obs.fit_residual_rad()));
}

TEST(DeckObserver, AllocatesNothingAfterConstruction) {
  ASSERT_TRUE(allocation_counter_active());
  const DeckObsSwell swell;
  DeckObserver obs{DeckMotionConfig{}};
  // The stream, prepared before the scope: only the observer's own calls are counted.
  std::vector<VisionMeasurement> frames;
  std::vector<std::int64_t> imu_t;
  for (std::int64_t t = deck_obs_ns(5.0); t < deck_obs_ns(20.0); t += kVisionStepNs) {
    const double ts = deck_obs_s(t);
    frames.push_back(deck_obs_measurement(t, swell.R_WT(ts), Vec3::Zero(),
                                          deck_obs_rot(1.0, -2.0, 33.0), Vec3(0.0, 0.0, -2.0)));
  }
  for (std::int64_t t = deck_obs_ns(5.0); t < deck_obs_ns(20.1); t += kImuStepNs) {
    imu_t.push_back(t);
  }
  std::size_t next_imu = 0;
  VisionMeasurement out;
  double sink = 0.0;
  const AllocationScope scope;
  for (const VisionMeasurement& in : frames) {
    for (; next_imu < imu_t.size() && imu_t[next_imu] <= in.t_capture_ns + deck_obs_ns(0.05);
         ++next_imu) {
      obs.add_attitude(imu_t[next_imu], {deg_to_rad(1.0), deg_to_rad(-2.0), 0.5});
    }
    obs.level(in, out);
    sink += obs.predicted(in.t_capture_ns + deck_obs_ns(2.0)).pitch_rad;
    sink += obs.predicted_max_tilt_rad(in.t_capture_ns, 5.0);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(obs.counters().fits, 0u);
  EXPECT_EQ(obs.counters().levelled, frames.size());
  EXPECT_FALSE(std::isnan(sink));
}

}  // namespace
}  // namespace deckhand::est
