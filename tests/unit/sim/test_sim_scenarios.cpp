// The failsafe scenarios of issue 9 (config/scenarios/) and a landing on the still target, flown
// by the closed loop: each file is loaded as `deckhand sim` loads it, and the flight core must
// do what [flight] says — with the times taken from the scenario's own settings, not restated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/scenario_file.h"
#include "sim/sim_loop.h"
#include "sim/sim_metrics.h"

namespace deckhand::sim {
namespace {

using flight::FlightMode;

const std::string kScenarios = std::string(DECKHAND_SOURCE_DIR) + "/config/scenarios/";

struct Flown {
  Scenario sc;
  SimResult r;
  SimMetrics m;
};

Flown fly(const std::string& file) {
  Flown f{load_scenario_file(kScenarios + file), {}, {}};
  f.r = run_sim(f.sc.settings);
  f.m = compute_metrics(f.r, f.sc.metrics_from_s, f.sc.settings.daemon.flight.hover_height_m);
  return f;
}

// Largest lateral truth error, and the first and last mode, over [from_s, to_s].
struct Window {
  double lateral_max_m = 0.0;
  double height_max_m = 0.0;
  bool any_failsafe = false;
  bool trainer_ever_active = false;
  FlightMode last = FlightMode::kDisarmed;
};
Window window(const SimResult& r, double from_s, double to_s) {
  Window w;
  for (const SimRecord& q : r.records) {
    if (q.t_s < from_s || q.t_s > to_s) {
      continue;
    }
    w.lateral_max_m = std::max(w.lateral_max_m, std::hypot(q.p_true.x(), q.p_true.y()));
    w.height_max_m = std::max(w.height_max_m, -q.p_true.z());
    w.any_failsafe = w.any_failsafe || q.mode == FlightMode::kFailsafe;
    w.trainer_ever_active = w.trainer_ever_active || q.trainer_active;
    w.last = q.mode;
  }
  return w;
}

double frame_period(const Flown& f) {
  return 1.0 / f.sc.settings.camera_fps;
}

// TARGET_LOST comes lost_after_s after the last frame captured before the loss.
void expect_lost_on_time(const Flown& f, double event_s) {
  const FlightConfig& fc = f.sc.settings.daemon.flight;
  EXPECT_GE(f.m.first_lost_s, event_s + fc.lost_after_s - frame_period(f) - 0.01);
  EXPECT_LE(f.m.first_lost_s, event_s + fc.lost_after_s + 0.01);
}

TEST(FailsafeScenarios, TargetLossCoastsThroughOneSecondAndFailsSafeAfterThree) {
  const Flown f = fly("target-loss.toml");
  const auto& ev = f.sc.settings.events;
  ASSERT_EQ(ev.size(), 4u);
  const FlightConfig& fc = f.sc.settings.daemon.flight;
  ASSERT_EQ(fc.failsafe, FailsafeAction::kClimb);

  // 1 s covered: coast, then HOVER again once the fix has held lock_time_s — no failsafe.
  expect_lost_on_time(f, ev[0].t_s);
  EXPECT_GT(f.m.reacquired_s, ev[1].t_s);
  EXPECT_LT(f.m.reacquired_s,
            ev[1].t_s + f.sc.settings.camera_latency_s + fc.lock_time_s + 2.0 * frame_period(f));
  const Window coast = window(f.r, ev[0].t_s, ev[2].t_s);
  EXPECT_FALSE(coast.any_failsafe);
  EXPECT_LT(coast.lateral_max_m, 0.05);
  EXPECT_EQ(coast.last, FlightMode::kHover);

  // 3 s covered: FAILSAFE lost_after_s + coast_time_s after the last frame, climbing.
  const double to_failsafe = f.m.first_failsafe_s - ev[2].t_s;
  EXPECT_GE(to_failsafe, fc.lost_after_s + fc.coast_time_s - frame_period(f) - 0.01);
  EXPECT_LE(to_failsafe, fc.lost_after_s + fc.coast_time_s + 0.01);
  const Window failsafe = window(f.r, f.m.first_failsafe_s, ev[3].t_s);
  EXPECT_GT(failsafe.height_max_m, fc.hover_height_m + 0.5 * fc.climb_height_m);
  EXPECT_LT(failsafe.height_max_m, fc.hover_height_m + fc.climb_height_m + 0.1);

  // Back in view: reacquired and flown back over the centre by the end.
  const Window end = window(f.r, f.sc.settings.duration_s - 2.0, f.sc.settings.duration_s);
  EXPECT_EQ(end.last, FlightMode::kHover);
  EXPECT_LT(end.lateral_max_m, 0.03);
}

TEST(FailsafeScenarios, CameraStallHoldsThenReacquires) {
  const Flown f = fly("camera-stall.toml");
  const auto& ev = f.sc.settings.events;
  ASSERT_EQ(ev.size(), 2u);
  const FlightConfig& fc = f.sc.settings.daemon.flight;
  ASSERT_EQ(fc.failsafe, FailsafeAction::kHold);
  // No exposures at all while stalled.
  const double fps = f.sc.settings.camera_fps;
  const double stalled_frames = (ev[1].t_s - ev[0].t_s) * fps;
  EXPECT_NEAR(static_cast<double>(f.r.counters.frames),
              std::floor(f.sc.settings.duration_s * fps) + 1.0 - stalled_frames, 1.0);

  expect_lost_on_time(f, ev[0].t_s);
  EXPECT_GE(f.m.time_to_failsafe_s, fc.lost_after_s + fc.coast_time_s - frame_period(f) - 0.01);
  EXPECT_LE(f.m.time_to_failsafe_s, fc.lost_after_s + fc.coast_time_s + 0.01);
  // Hold: the height stays (no climb).
  const Window hold = window(f.r, f.m.first_failsafe_s, ev[1].t_s);
  EXPECT_TRUE(hold.any_failsafe);
  EXPECT_LT(hold.height_max_m, fc.hover_height_m + 0.06);
  EXPECT_GT(f.m.reacquired_s, ev[1].t_s);
  const Window end = window(f.r, f.sc.settings.duration_s - 2.0, f.sc.settings.duration_s);
  EXPECT_EQ(end.last, FlightMode::kHover);
  EXPECT_LT(end.lateral_max_m, 0.03);
}

TEST(FailsafeScenarios, ImuDropoutHandsBackToThePilotAndStaysHandedBack) {
  const Flown f = fly("imu-dropout.toml");
  const auto& ev = f.sc.settings.events;
  ASSERT_EQ(ev.size(), 2u);
  const FlightConfig& fc = f.sc.settings.daemon.flight;
  EXPECT_EQ(window(f.r, 0.0, ev[0].t_s).last, FlightMode::kHover);
  // STANDBY imu_lost_after_s after the last sample (within one flight-core cycle).
  const double cycle = 1.0 / f.sc.settings.daemon.ekf.imu_rate_hz;
  EXPECT_NEAR(f.m.time_to_failsafe_s, fc.imu_lost_after_s, 2.0 * cycle);
  EXPECT_LT(f.m.first_failsafe_s, 0.0);  // no coasting on an estimator without an IMU
  // The pulse train stops, and the transmitter hands the sticks back after its timeout.
  const double released_by = f.m.first_handback_s + f.sc.settings.trainer.signal_timeout_s +
                             f.sc.settings.trainer.latency_s + 0.03;
  EXPECT_GT(f.m.trainer_released_s, f.m.first_handback_s);
  EXPECT_LT(f.m.trainer_released_s, released_by);
  // The IMU returns at ev[1]; deckhand does not take the sticks again on its own.
  const Window after = window(f.r, released_by, f.sc.settings.duration_s);
  EXPECT_FALSE(after.trainer_ever_active);
  EXPECT_EQ(after.last, FlightMode::kStandby);
  EXPECT_EQ(f.m.final_mode, FlightMode::kStandby);
}

TEST(FailsafeScenarios, NoisyImuTripsNothingAndHolds) {
  const Flown f = fly("noisy-imu.toml");
  EXPECT_GT(f.sc.settings.imu.vibration_m_s2, 0.0);
  EXPECT_LT(f.m.first_lost_s, 0.0);
  EXPECT_LT(f.m.first_failsafe_s, 0.0);
  EXPECT_LT(f.m.first_handback_s, 0.0);
  EXPECT_EQ(f.m.final_mode, FlightMode::kHover);
  EXPECT_LT(f.m.lateral_rms_m, 0.015);
  EXPECT_LT(f.m.height_rms_m, 0.03);
}

// A landing on the still MT-1 (hover-moire with the landing requested): the land detector
// disarms on the deck within a second of the touchdown, at a gentle speed. Below 0.30 m the
// moiré target is out of view and the last 0.3 m are flown on the coasting estimate at
// land_speed_m_s: measured 37 cm from the centre — the price of a 3.5 s blind descent, and why
// land-moving-deck descends faster from a marker that is seen lower.
TEST(Landing, OnTheStillMoireTargetDisarmsOnTheDeck) {
  Scenario sc = load_scenario_file(kScenarios + "hover-moire.toml");
  sc.settings.duration_s = 15.0;
  sc.settings.land_at_s = 4.0;
  const SimResult r = run_sim(sc.settings);
  const SimMetrics m = compute_metrics(r, 0.0, sc.settings.daemon.flight.hover_height_m);
  ASSERT_GE(r.touchdown_t_s, 0.0);
  EXPECT_LT(r.touchdown_speed_m_s, 0.3);
  EXPECT_LT(std::hypot(r.touchdown_p.x(), r.touchdown_p.y()), 0.5);
  EXPECT_EQ(m.final_mode, FlightMode::kDisarmed);
  double disarmed_at = -1.0;
  for (const SimRecord& q : r.records) {
    if (q.t_s > sc.settings.land_at_s && q.mode == FlightMode::kDisarmed) {
      disarmed_at = q.t_s;
      break;
    }
  }
  EXPECT_GT(disarmed_at, r.touchdown_t_s);
  EXPECT_LT(disarmed_at, r.touchdown_t_s + 1.0);
  // And it stays down (the skids may tick the deck twice in ground effect at the first contact;
  // after the disarm nothing lifts it).
  for (const SimRecord& q : r.records) {
    if (q.t_s >= disarmed_at) {
      ASSERT_GT(q.p_level.z(), -0.01) << "at " << q.t_s << " s";
    }
  }
}

}  // namespace
}  // namespace deckhand::sim
