// Bad sensor data is rejected, counted and reported; it never reaches a filter.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "run_helpers.h"

namespace deckhand::est {
namespace {

std::string drain_to_string(LogDrain& drain, std::FILE* f) {
  drain.drain();
  std::fflush(f);
  std::rewind(f);
  std::string text;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f) != nullptr) {
    text += buf;
  }
  return text;
}

class EstimatorInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = std::tmpfile();
    ASSERT_NE(file_, nullptr);
    drain_ = std::make_unique<LogDrain>(LogDrainOptions{}, file_);
    channel_ = &drain_->make_channel("estimator");
    est_ = std::make_unique<StateEstimator>(EkfConfig{}, channel_);
    sim::SimConfig s;
    s.duration_s = 2.0;
    for (const sim::Event& e : sim::simulate(s, EkfConfig{})) {
      if (e.kind == sim::Event::Kind::kImu) {
        est_->add_imu(e.imu);
        last_imu_ = e.imu;
      } else if (e.kind == sim::Event::Kind::kVision) {
        est_->add_vision(e.vision);
        last_vision_ = e.vision;
      }
    }
    ASSERT_TRUE(est_->nav().valid());
    before_ = est_->nav();
  }
  void TearDown() override { std::fclose(file_); }

  std::FILE* file_ = nullptr;
  std::unique_ptr<LogDrain> drain_;
  LogChannel* channel_ = nullptr;
  std::unique_ptr<StateEstimator> est_;
  ImuSample last_imu_;
  VisionMeasurement last_vision_;
  NavState before_;
};

TEST_F(EstimatorInputs, NonFiniteImuIsRejectedAndReported) {
  ImuSample bad = last_imu_;
  bad.t_ns += 5'000'000;
  bad.gyro_rad_s(1) = NAN;
  EXPECT_EQ(est_->add_imu(bad), InputResult::kRejected);
  bad.gyro_rad_s(1) = 0.0;
  bad.accel_m_s2(2) = 1e6;  // beyond max_accel_m_s2
  EXPECT_EQ(est_->add_imu(bad), InputResult::kRejected);
  EXPECT_EQ(est_->input_counters().imu_rejected, 2u);
  EXPECT_EQ(est_->nav().p_TB, before_.p_TB);
  EXPECT_EQ(est_->nav().t_ns, before_.t_ns);
  const std::string log = drain_to_string(*drain_, file_);
  EXPECT_NE(log.find("ekf: IMU sample rejected"), std::string::npos) << log;
  EXPECT_NE(log.find("not finite or beyond limits"), std::string::npos) << log;
}

TEST_F(EstimatorInputs, TimeGoingBackwardsIsRejected) {
  ImuSample old = last_imu_;
  EXPECT_EQ(est_->add_imu(old), InputResult::kRejected);  // same time
  old.t_ns -= 1'000'000;
  EXPECT_EQ(est_->add_imu(old), InputResult::kRejected);
  EXPECT_EQ(est_->input_counters().imu_rejected, 2u);
  ImuSample next = last_imu_;
  next.t_ns += 5'000'000;
  EXPECT_EQ(est_->add_imu(next), InputResult::kFused);
}

TEST_F(EstimatorInputs, GapIsCountedButPropagated) {
  ImuSample next = last_imu_;
  next.t_ns += 300'000'000;
  EXPECT_EQ(est_->add_imu(next), InputResult::kFused);
  EXPECT_EQ(est_->input_counters().imu_gaps, 1u);
  EXPECT_GT(est_->nav().sigma_p_m(0), before_.sigma_p_m(0));
}

TEST_F(EstimatorInputs, BrokenVisionIsRejected) {
  VisionMeasurement m = last_vision_;
  m.t_capture_ns = last_imu_.t_ns - 1'000'000;
  m.target_from_body.p(0) = NAN;
  EXPECT_EQ(est_->add_vision(m), InputResult::kRejected);
  m.target_from_body.p(0) = 0.0;
  m.covariance(4, 4) = -1.0;
  EXPECT_EQ(est_->add_vision(m), InputResult::kRejected);
  m.covariance(4, 4) = 1e-4;
  m.target_from_body.R(0, 0) = 3.0;  // not a rotation
  EXPECT_EQ(est_->add_vision(m), InputResult::kRejected);
  m.status = VisionStatus::kLost;
  EXPECT_EQ(est_->add_vision(m), InputResult::kRejected);
  EXPECT_EQ(est_->input_counters().vision_invalid, 3u);
  EXPECT_EQ(est_->input_counters().vision_lost, 1u);
  EXPECT_EQ(est_->nav().p_TB, before_.p_TB);
  const std::string log = drain_to_string(*drain_, file_);
  EXPECT_NE(log.find("rejected: invalid pose or covariance"), std::string::npos) << log;
}

// The EKF floors each estimator's σ on its own terms (ekf_config.h): the moiré's at 0.1 mm and
// 0.02°, the H's and any other's at 2 mm and 0.2°; a σ above its floor is kept as it is.
TEST(VisionFloors, EachKindOfEstimatorIsFlooredOnItsOwnTerms) {
  EkfConfig c;
  c.vision_position_sigma_min_m = 0.002;
  c.vision_attitude_sigma_min_rad = deg_to_rad(0.2);
  c.moire_position_sigma_min_m = 0.0001;
  c.moire_attitude_sigma_min_rad = deg_to_rad(0.02);
  const StateEstimator est(c);
  VisionMeasurement m;
  m.status = VisionStatus::kOk;
  m.target_from_body.p = Vec3(0.01, -0.02, -0.5);
  m.covariance = Eigen::Matrix<double, 6, 6>::Zero();
  const double sp = 0.00003, sa = deg_to_rad(0.004);  // below every floor
  for (int i = 0; i < 6; ++i) {
    m.covariance(i, i) = i < 3 ? sp * sp : sa * sa;
  }
  m.covariance(0, 0) = 0.005 * 0.005;  // above every floor: kept
  struct Case {
    VisionSource source;
    double floor_p, floor_att;
  };
  for (const Case k : {Case{VisionSource::kMoire, 0.0001, deg_to_rad(0.02)},
                       Case{VisionSource::kHMarker, 0.002, deg_to_rad(0.2)},
                       Case{VisionSource::kUnspecified, 0.002, deg_to_rad(0.2)}}) {
    m.source = k.source;
    VisionSample v;
    ASSERT_TRUE(est.to_sample(m, v));
    EXPECT_DOUBLE_EQ(v.sigma_p_m(0), 0.005);
    EXPECT_DOUBLE_EQ(v.sigma_p_m(1), k.floor_p) << static_cast<int>(k.source);
    EXPECT_DOUBLE_EQ(v.sigma_p_m(2), k.floor_p) << static_cast<int>(k.source);
    for (int i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(v.sigma_att_rad(i), k.floor_att) << static_cast<int>(k.source);
    }
  }
}

TEST_F(EstimatorInputs, BadRangeIsRejected) {
  RangeSample r;
  r.t_ns = last_imu_.t_ns;
  r.distance_m = NAN;
  EXPECT_EQ(est_->add_range(r), InputResult::kRejected);
  r.distance_m = 500.0;  // beyond range_max_m: reaches the filter, which refuses it
  est_->add_range(r);
  EXPECT_EQ(est_->input_counters().range_invalid, 1u);
  EXPECT_EQ(est_->nav().counters.range_invalid, 1u);
  EXPECT_EQ(est_->nav().counters.range_accepted, 0u);
}

TEST_F(EstimatorInputs, InitialisationIsLogged) {
  const std::string log = drain_to_string(*drain_, file_);
  EXPECT_NE(log.find("ekf: initialised from vision"), std::string::npos) << log;
}

}  // namespace
}  // namespace deckhand::est
