#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "core/alloc_counter.h"
#include "run_helpers.h"

namespace deckhand::est {
namespace {

using sim::Event;

EkfConfig eskf_config() {
  EkfConfig c;
  c.filter = FilterKind::kErrorState;
  return c;
}

TEST(ErrorStateEkf, FusedRmseBelowRawVision) {
  const EkfConfig c = eskf_config();
  sim::SimConfig s;
  s.seed = 11;
  StateEstimator est(c);
  const sim::RunStats r = sim::run(est, sim::simulate(s, c), 2.0);
  const Vec3 fused = r.fused.rmse(), raw = r.raw_vision.rmse();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(fused(i), raw(i)) << "axis " << i;
  }
  EXPECT_LT(fused.norm(), 0.8 * raw.norm());
  EXPECT_EQ(est.nav().counters.initialisations, 1u);
  EXPECT_EQ(est.nav().status, NavStatus::kTracking);
  EXPECT_LT(r.fused_yaw.rmse()(0), deg_to_rad(1.0));
}

TEST(ErrorStateEkf, InjectedOutlierIsRejectedAndDoesNotMoveTheEstimate) {
  const EkfConfig c = eskf_config();
  sim::SimConfig s;
  s.seed = 12;
  s.duration_s = 10.0;
  std::vector<Event> events = sim::simulate(s, c);
  std::size_t vision_seen = 0;
  std::int64_t outlier_arrival = 0;
  for (Event& e : events) {
    if (e.kind == Event::Kind::kVision && ++vision_seen == 200) {
      e.vision.target_from_body.p += Vec3(0.15, -0.1, 0.05);  // 30-sigma-class jump
      outlier_arrival = e.arrival_ns;
    }
  }
  StateEstimator est(c);
  double worst_after_m = 0.0;
  sim::run(est, events, 0.0, [&](const NavState& nav, const sim::Truth& truth) {
    if (outlier_arrival != 0 && nav.t_ns >= outlier_arrival) {
      worst_after_m = std::max(worst_after_m, (nav.p_TB - truth.p).norm());
    }
  });
  EXPECT_EQ(est.nav().counters.vision_rejected, 1u);
  EXPECT_EQ(est.nav().counters.resets_after_rejections, 0u);
  EXPECT_LT(worst_after_m, 0.02);
}

TEST(ErrorStateEkf, BiasesConverge) {
  const EkfConfig c = eskf_config();
  sim::SimConfig s;
  s.seed = 13;
  s.duration_s = 30.0;
  const std::vector<Event> events = sim::simulate(s, c);
  StateEstimator est(c);
  sim::Truth last;
  sim::run(est, events, 0.0, [&](const NavState&, const sim::Truth& t) { last = t; });
  const NavState& nav = est.nav();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(nav.gyro_bias(i), last.gyro_bias(i), deg_to_rad(0.1)) << "gyro axis " << i;
    EXPECT_NEAR(nav.accel_bias(i), last.accel_bias(i), 0.03) << "accel axis " << i;
  }
  // Started at zero: the estimate moved most of the way to the truth.
  EXPECT_LT((nav.gyro_bias - last.gyro_bias).norm(), 0.2 * last.gyro_bias.norm());
  EXPECT_LT((nav.accel_bias - last.accel_bias).norm(), 0.3 * last.accel_bias.norm());
}

TEST(ErrorStateEkf, InitialTiltFromGravityWhenVisionAttitudeIsNotTrusted) {
  const EkfConfig c = eskf_config();
  sim::SimConfig s;
  s.seed = 14;
  s.duration_s = 3.0;
  s.vision_flags = 0;  // position and yaw only
  s.trajectory.tilt_amplitude_rad = deg_to_rad(4.0);
  s.trajectory.tilt_freq_rad_s = 0.2;                 // slow: the gravity average lags a fast tilt
  s.trajectory.amplitude_m = Vec3(0.02, 0.02, 0.01);  // near hover: f ≈ -g
  StateEstimator est(c);
  bool checked = false;
  sim::run(est, sim::simulate(s, c), 0.0, [&](const NavState& nav, const sim::Truth& t) {
    if (!checked && nav.valid()) {
      checked = true;
      EXPECT_NEAR(nav.attitude.roll_rad, t.e.roll_rad, deg_to_rad(1.5));
      EXPECT_NEAR(nav.attitude.pitch_rad, t.e.pitch_rad, deg_to_rad(1.5));
    }
  });
  EXPECT_TRUE(checked);
  EXPECT_EQ(est.nav().counters.tilt_accepted, 0u);
  // Initialisation waited for a gravity_window_s of accelerometer data.
  EXPECT_GT(est.nav().counters.vision_waiting_for_imu, 10u);
}

TEST(ErrorStateEkf, ResetsOnReacquisitionAfterALongLoss) {
  EkfConfig c = eskf_config();
  c.reset_after_loss_s = 1.0;
  sim::SimConfig s;
  s.seed = 15;
  s.duration_s = 12.0;
  std::vector<Event> events = sim::simulate(s, c);
  const std::int64_t gap0 = sim::to_ns(4.0), gap1 = sim::to_ns(6.5);
  std::erase_if(events, [&](const Event& e) {
    return e.kind == Event::Kind::kVision && e.truth.t_ns > gap0 && e.truth.t_ns < gap1;
  });
  StateEstimator est(c);
  bool saw_coasting = false;
  double worst_late_m = 0.0;
  sim::run(est, events, 0.0, [&](const NavState& nav, const sim::Truth& t) {
    saw_coasting |= nav.status == NavStatus::kCoasting;
    if (t.t_ns > gap1 + 500'000'000) {
      worst_late_m = std::max(worst_late_m, (nav.p_TB - t.p).norm());
    }
  });
  EXPECT_TRUE(saw_coasting);
  EXPECT_EQ(est.nav().counters.resets_after_loss, 1u);
  EXPECT_EQ(est.nav().counters.initialisations, 1u);
  EXPECT_LT(worst_late_m, 0.02);
}

// SPEC §4: the H's yaw is known modulo 180°; a measurement on the wrong branch must not wreck
// the filter.
TEST(ErrorStateEkf, HYawFlipIsHandedOverToTheFiltersBranch) {
  const EkfConfig c = eskf_config();
  sim::SimConfig s;
  s.seed = 16;
  s.duration_s = 15.0;
  s.vision_flags = kFlagYawAmbiguous;
  std::vector<Event> events = sim::simulate(s, c);
  std::uint32_t flipped = 0;
  std::size_t k = 0;
  for (Event& e : events) {
    if (e.kind == Event::Kind::kVision && ++k > 30 && k % 7 == 0) {
      Mat3& R = e.vision.target_from_body.R;
      EulerZyx eul = euler_from_rotation(R);
      eul.yaw_rad = wrap_pi(eul.yaw_rad + kPi);
      R = rotation_from_euler(eul);
      ++flipped;
    }
  }
  StateEstimator est(c);
  double worst_yaw = 0.0;
  sim::run(est, events, 0.0, [&](const NavState& nav, const sim::Truth& t) {
    if (nav.valid()) {
      worst_yaw = std::max(worst_yaw, std::fabs(wrap_pi(nav.attitude.yaw_rad - t.e.yaw_rad)));
    }
  });
  EXPECT_EQ(est.nav().counters.yaw_branch_flips, flipped);
  EXPECT_EQ(est.nav().counters.yaw_rejected, 0u);
  EXPECT_LT(worst_yaw, deg_to_rad(2.0));
}

TEST(ErrorStateEkf, UnambiguousYawFlipIsGatedOut) {
  const EkfConfig c = eskf_config();
  sim::SimConfig s;
  s.seed = 17;
  s.duration_s = 8.0;
  std::vector<Event> events = sim::simulate(s, c);
  std::size_t k = 0;
  std::uint32_t flipped = 0;
  for (Event& e : events) {
    if (e.kind == Event::Kind::kVision && ++k > 30 && k % 11 == 0) {
      EulerZyx eul = euler_from_rotation(e.vision.target_from_body.R);
      eul.yaw_rad = wrap_pi(eul.yaw_rad + kPi);
      e.vision.target_from_body.R = rotation_from_euler(eul);
      ++flipped;
    }
  }
  StateEstimator est(c);
  double worst_yaw = 0.0;
  sim::run(est, events, 1.0, [&](const NavState& nav, const sim::Truth& t) {
    if (nav.valid()) {
      worst_yaw = std::max(worst_yaw, std::fabs(wrap_pi(nav.attitude.yaw_rad - t.e.yaw_rad)));
    }
  });
  // Every flip, plus at most a couple of genuine 0.1 % gate tails.
  EXPECT_GE(est.nav().counters.yaw_rejected, flipped);
  EXPECT_LE(est.nav().counters.yaw_rejected, flipped + 2);
  EXPECT_EQ(est.nav().counters.yaw_branch_flips, 0u);
  EXPECT_LT(worst_yaw, deg_to_rad(2.0));
}

TEST(ErrorStateEkf, RangeImprovesAltitude) {
  const EkfConfig c = eskf_config();
  sim::SimConfig s;
  s.seed = 18;
  s.duration_s = 15.0;
  s.vision_sigma_p_m = 0.03;
  StateEstimator without(c);
  const double z_without = sim::run(without, sim::simulate(s, c), 2.0).fused.rmse()(2);
  s.range_rate_hz = 20.0;
  s.range_sigma_m = 0.005;
  StateEstimator with(c);
  const double z_with = sim::run(with, sim::simulate(s, c), 2.0).fused.rmse()(2);
  EXPECT_GT(with.nav().counters.range_accepted, 250u);
  EXPECT_LT(z_with, 0.7 * z_without);
}

// A vehicle nearly still over a deck heaving `amplitude_m` at `freq_hz`, seen with 2 mm poses.
sim::SimConfig heaving_deck(std::uint64_t seed, double duration_s, double amplitude_m,
                            double freq_hz) {
  sim::SimConfig s;
  s.seed = seed;
  s.duration_s = duration_s;
  s.trajectory.amplitude_m = Vec3(0.02, 0.02, 0.01);
  s.vision_sigma_p_m = 0.002;
  s.deck_amplitude_m = Vec3(0.0, 0.0, amplitude_m);
  s.deck_freq_rad_s = 2.0 * kPi * freq_hz;
  return s;
}

EkfConfig quiet_imu_config() {
  EkfConfig c = eskf_config();
  c.gyro_noise_rad_s_rthz = 8.7e-5;  // an MPU-6000-class unit
  c.accel_noise_m_s2_rthz = 0.004;
  return c;
}

// A heaving deck (0.15 m at 0.12 Hz, ~0.09 m/s² peak) under a quiet IMU: the relative velocity
// changes by what the IMU does not feel. Told nothing of it the filter trusts its prediction and
// gates the camera out; with target_accel_noise_m_s2_rthz (the deck's own acceleration) it
// follows the deck with its poses' own noise and gates almost none.
TEST(ErrorStateEkf, MovingTargetNeedsItsAccelerationInTheProcessNoise) {
  const sim::SimConfig s = heaving_deck(21, 30.0, 0.15, 0.12);
  auto fly = [&](double target_accel) {
    EkfConfig c = quiet_imu_config();
    c.target_accel_noise_m_s2_rthz = target_accel;
    StateEstimator est(c);
    const sim::RunStats r = sim::run(est, sim::simulate(s, c), 3.0);
    return std::pair{est.nav().counters.vision_rejected, r.fused.rmse()(2)};
  };
  const auto [rejected_still, z_still] = fly(0.0);
  const auto [rejected_deck, z_deck] = fly(0.1);
  std::printf(
      "heaving deck: %u poses gated, z RMSE %.2f mm (target still); %u, %.2f mm "
      "(target_accel_noise 0.1)\n",
      static_cast<unsigned>(rejected_still), z_still * 1e3, static_cast<unsigned>(rejected_deck),
      z_deck * 1e3);
  EXPECT_GT(rejected_still, 30u);
  EXPECT_LT(rejected_deck, 5u);
  EXPECT_LT(z_deck, 0.004);
  EXPECT_LT(z_deck, z_still);
}

// Vision lost over a heaving deck (0.19 m at 0.2 Hz, the camera gone as the deck moves at its
// fastest, 0.24 m/s): the relative velocity keeps the deck's velocity of that moment, so the
// coasting height drifts by how much the heave velocity has changed since — metres in seconds
// (what kept campaign-deck's vehicles hovering blind over the deck). With
// target_velocity_tau_s the filter has learnt the deck's velocity from vision's corrections and
// gives it back as it decays: the coasting error stays near the heave's own amplitude. While
// vision is there it tracks as well as without.
TEST(ErrorStateEkf, CoastingOverAHeavingDeckGivesBackTheDecksVelocity) {
  const sim::SimConfig s = heaving_deck(23, 16.0, 0.19, 0.2);
  const double t_loss = 12.5;  // ω·t = 5π: the deck at its fastest
  auto fly = [&](double tau) {
    EkfConfig c = quiet_imu_config();
    c.target_accel_noise_m_s2_rthz = 0.1;
    c.target_velocity_tau_s = tau;
    std::vector<Event> events = sim::simulate(s, c);
    std::erase_if(events, [&](const Event& e) {
      return e.kind == Event::Kind::kVision && e.truth.t_ns >= sim::to_ns(t_loss);
    });
    StateEstimator est(c);
    double coast_max = 0.0, track2 = 0.0;
    int track_n = 0;
    sim::run(est, events, 3.0, [&](const NavState& n, const sim::Truth& x) {
      const double ez = n.p_TB(2) - x.p(2);
      if (x.t_ns >= sim::to_ns(t_loss)) {
        coast_max = std::max(coast_max, std::abs(ez));
      } else if (x.t_ns >= sim::to_ns(3.0)) {
        track2 += ez * ez;
        ++track_n;
      }
    });
    return std::pair{coast_max, std::sqrt(track2 / std::max(track_n, 1))};
  };
  const auto [coast_off, track_off] = fly(0.0);
  const auto [coast_on, track_on] = fly(1.0);
  std::printf(
      "heaving deck, 3.5 s coasting: height error up to %.3f m (off), %.3f m (tau 1 s); "
      "tracking z RMSE %.2f / %.2f mm\n",
      coast_off, coast_on, track_off * 1e3, track_on * 1e3);
  EXPECT_GT(coast_off, 0.5);  // the drift this is about
  EXPECT_LT(coast_on, 0.35);  // the heave's amplitude and the decay's transient
  EXPECT_LT(coast_on, 0.5 * coast_off);
  EXPECT_LT(track_on, 1.5 * track_off + 0.0005);
}

TEST(ErrorStateEkf, NoAllocationPerStep) {
  ASSERT_TRUE(allocation_counter_active());
  const EkfConfig c = eskf_config();
  sim::SimConfig s;
  s.seed = 19;
  s.duration_s = 6.0;
  s.range_rate_hz = 20.0;
  std::vector<Event> events = sim::simulate(s, c);
  // Exercise init, outlier, reset after rejections and reset after loss inside the scope.
  std::size_t k = 0;
  for (Event& e : events) {
    if (e.kind == Event::Kind::kVision && ++k > 60 && k < 75) {
      e.vision.target_from_body.p += Vec3(1.0, 0.0, 0.0);
    }
  }
  std::erase_if(events, [](const Event& e) {
    return e.kind == Event::Kind::kVision && e.truth.t_ns > sim::to_ns(3.0) &&
           e.truth.t_ns < sim::to_ns(4.5);
  });
  StateEstimator est(c);  // start-up: allocates its buffers
  AllocationScope scope;
  for (const Event& e : events) {
    switch (e.kind) {
      case Event::Kind::kImu: est.add_imu(e.imu); break;
      case Event::Kind::kVision: est.add_vision(e.vision); break;
      case Event::Kind::kRange: est.add_range(e.range); break;
    }
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GE(est.nav().counters.resets_after_rejections, 1u);
  EXPECT_EQ(est.nav().counters.resets_after_loss, 1u);
}

}  // namespace
}  // namespace deckhand::est
