#include <gtest/gtest.h>

#include "estimation/delayed_fusion.h"
#include "estimation/error_state_ekf.h"
#include "run_helpers.h"

namespace deckhand::est {
namespace {

using sim::Event;

void expect_same_state(const NavState& a, const NavState& b) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.p_TB(i), b.p_TB(i));
    EXPECT_EQ(a.v_T(i), b.v_T(i));
    EXPECT_EQ(a.gyro_bias(i), b.gyro_bias(i));
    EXPECT_EQ(a.accel_bias(i), b.accel_bias(i));
    EXPECT_EQ(a.sigma_p_m(i), b.sigma_p_m(i));
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(a.R_TB(i, j), b.R_TB(i, j));
    }
  }
  EXPECT_EQ(a.counters.vision_accepted, b.counters.vision_accepted);
  EXPECT_EQ(a.counters.range_accepted, b.counters.range_accepted);
}

class DelayedEqualsOnTime : public ::testing::TestWithParam<FilterKind> {};

// The same measurements, delivered 80 ms late (vision) or at once, give bit-identical results.
TEST_P(DelayedEqualsOnTime, BitIdentical) {
  EkfConfig c;
  c.filter = GetParam();
  sim::SimConfig s;
  s.seed = 21;
  s.duration_s = 8.0;
  s.range_rate_hz = 20.0;
  s.vision_delay_s = 0.08;
  StateEstimator late(c);
  sim::run(late, sim::simulate(s, c), 0.0);
  s.vision_delay_s = 0.0;
  StateEstimator on_time(c);
  sim::run(on_time, sim::simulate(s, c), 0.0);
  EXPECT_GT(late.input_counters().delay.replays, 200u);
  EXPECT_GE(late.input_counters().delay.max_replay_steps, 16u);
  EXPECT_GE(late.nav().counters.vision_accepted, 230u);
  expect_same_state(late.nav(), on_time.nav());
}

INSTANTIATE_TEST_SUITE_P(BothFilters, DelayedEqualsOnTime,
                         ::testing::Values(FilterKind::kErrorState, FilterKind::kPerAxis));

// Against the bare filter driven in capture-time order without any buffer: a measurement
// captured at t is fused right after propagating to the first IMU sample at or after t.
TEST(DelayedFusion, MatchesTheFilterRunInCaptureOrder) {
  EkfConfig c;
  sim::SimConfig s;
  s.seed = 22;
  s.duration_s = 5.0;
  const std::vector<Event> events = sim::simulate(s, c);
  StateEstimator delayed(c);
  sim::run(delayed, events, 0.0);

  std::vector<const Event*> imu, vision;
  for (const Event& e : events) {
    (e.kind == Event::Kind::kImu ? imu : vision).push_back(&e);
  }
  std::sort(vision.begin(), vision.end(),
            [](const Event* a, const Event* b) { return a->truth.t_ns < b->truth.t_ns; });
  const ErrorStateEkf filter(c);
  ErrorStateEkf::State st = filter.initial(imu[0]->imu);
  std::size_t v = 0;
  for (std::size_t k = 1; k < imu.size(); ++k) {
    filter.propagate(st, imu[k - 1]->imu, imu[k]->imu);
    while (v < vision.size() && vision[v]->truth.t_ns <= imu[k]->imu.t_ns) {
      VisionSample sample;
      ASSERT_TRUE(delayed.to_sample(vision[v]->vision, sample));
      if (sample.t_ns > imu[k - 1]->imu.t_ns) {
        filter.fuse_vision(st, sample);
      }
      ++v;
    }
  }
  expect_same_state(delayed.nav(), filter.nav(st));
}

TEST(DelayedFusion, TooLateAndPendingMeasurements) {
  EkfConfig c;
  c.history_s = 0.1;
  c.imu_rate_hz = 100.0;  // 12 slots
  StateEstimator est(c);
  ImuSample imu;
  imu.accel_m_s2 = Vec3(0, 0, -c.gravity_m_s2);
  for (int k = 0; k < 50; ++k) {
    imu.t_ns = sim::kStartNs + k * 10'000'000LL;
    est.add_imu(imu);
  }
  VisionMeasurement m;
  m.status = VisionStatus::kOk;
  m.target_from_body.p = Vec3(0, 0, -0.5);
  m.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  m.t_capture_ns = imu.t_ns - 200'000'000;  // 200 ms late: beyond the 120 ms buffer
  EXPECT_EQ(est.add_vision(m), InputResult::kTooLate);
  EXPECT_EQ(est.input_counters().delay.measurements_too_late, 1u);
  EXPECT_FALSE(est.nav().valid());
  m.t_capture_ns = imu.t_ns + 3'000'000;  // ahead of the IMU: waits
  EXPECT_EQ(est.add_vision(m), InputResult::kPending);
  EXPECT_FALSE(est.nav().valid());
  imu.t_ns += 10'000'000;
  est.add_imu(imu);
  EXPECT_TRUE(est.nav().valid());
  EXPECT_EQ(est.nav().counters.initialisations, 1u);
  EXPECT_NEAR(est.nav().p_TB(2), -0.5, 1e-9);
}

}  // namespace
}  // namespace deckhand::est
