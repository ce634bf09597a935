#include "estimation/state_estimator.h"

#include <cmath>

#include "estimation/error_state_ekf.h"
#include "estimation/per_axis_filter.h"

namespace deckhand::est {

const char* to_string(NavStatus s) noexcept {
  switch (s) {
    case NavStatus::kUninitialised: return "uninitialised";
    case NavStatus::kTracking: return "tracking";
    case NavStatus::kCoasting: return "coasting";
  }
  return "?";
}

struct StateEstimator::Backend {
  virtual ~Backend() = default;
  virtual void add_imu(const ImuSample& s) = 0;
  virtual InputResult add_vision(const VisionSample& m) = 0;
  virtual InputResult add_range(const RangeSample& r) = 0;
  virtual InputResult add_deck_plane(const DeckPlaneSample& d) = 0;
  virtual NavState nav() const = 0;
  virtual const DelayStats& stats() const = 0;
};

namespace {

InputResult map_result(int r) {
  switch (r) {
    case 0: return InputResult::kFused;
    case 1: return InputResult::kPending;
    default: return InputResult::kTooLate;
  }
}

template <class Filter>
struct BackendImpl final : StateEstimator::Backend {
  BackendImpl(const EkfConfig& c) : fusion(Filter(c), c.history_slots()) {}
  void add_imu(const ImuSample& s) override { fusion.add_imu(s); }
  InputResult add_vision(const VisionSample& m) override {
    return map_result(static_cast<int>(fusion.add_vision(m)));
  }
  InputResult add_range(const RangeSample& r) override {
    return map_result(static_cast<int>(fusion.add_range(r)));
  }
  InputResult add_deck_plane(const DeckPlaneSample& d) override {
    return map_result(static_cast<int>(fusion.add_deck_plane(d)));
  }
  NavState nav() const override {
    return fusion.empty() ? NavState{} : fusion.filter().nav(fusion.latest());
  }
  const DelayStats& stats() const override { return fusion.stats(); }
  DelayedFusion<Filter> fusion;
};

bool finite(const Vec3& v) {
  return std::isfinite(v(0)) && std::isfinite(v(1)) && std::isfinite(v(2));
}

}  // namespace

StateEstimator::StateEstimator(const EkfConfig& config, LogChannel* log)
    : config_(config), log_(log) {
  if (config_.filter == FilterKind::kPerAxis) {
    backend_ = std::make_unique<BackendImpl<PerAxisFilter>>(config_);
  } else {
    backend_ = std::make_unique<BackendImpl<ErrorStateEkf>>(config_);
  }
}

StateEstimator::~StateEstimator() = default;

InputCounters StateEstimator::input_counters() const noexcept {
  InputCounters c = counters_;
  c.delay = backend_->stats();
  return c;
}

InputResult StateEstimator::add_imu(const ImuSample& s) {
  const bool sane = finite(s.gyro_rad_s) && finite(s.accel_m_s2) &&
                    s.gyro_rad_s.cwiseAbs().maxCoeff() <= config_.max_gyro_rad_s &&
                    s.accel_m_s2.cwiseAbs().maxCoeff() <= config_.max_accel_m_s2;
  if (!sane || (have_imu_ && s.t_ns <= last_imu_t_ns_)) {
    ++counters_.imu_rejected;
    if (log_ != nullptr) {
      log_->log(LogLevel::kWarning, "ekf: IMU sample rejected (t {} ns, {})", s.t_ns,
                sane ? "time not increasing" : "not finite or beyond limits");
    }
    return InputResult::kRejected;
  }
  if (have_imu_ && static_cast<double>(s.t_ns - last_imu_t_ns_) * 1e-9 > config_.max_imu_gap_s) {
    ++counters_.imu_gaps;
    if (log_ != nullptr) {
      log_->log(LogLevel::kWarning, "ekf: IMU gap of {} ms", (s.t_ns - last_imu_t_ns_) / 1000000);
    }
  }
  have_imu_ = true;
  last_imu_t_ns_ = s.t_ns;
  ++counters_.imu_accepted;
  backend_->add_imu(s);
  publish();
  return InputResult::kFused;
}

bool StateEstimator::to_sample(const VisionMeasurement& m, VisionSample& out) const noexcept {
  if (!m.ok() || !finite(m.target_from_body.p)) {
    return false;
  }
  const Mat3& R = m.target_from_body.R;
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(R.data()[i])) {
      return false;
    }
  }
  // A rotation: orthonormal to well within a pose estimator's accuracy.
  const Mat3 rtr = mat_mul(Mat3(R.transpose()), R);
  if ((rtr - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3) {
    return false;
  }
  out.t_ns = m.t_capture_ns;
  out.flags = m.flags;
  out.p_TB = m.target_from_body.p;
  out.R_TB = R;
  out.attitude = euler_from_rotation(R);
  const bool moire = m.source == VisionSource::kMoire;
  const double floor_p =
      moire ? config_.moire_position_sigma_min_m : config_.vision_position_sigma_min_m;
  const double floor_att =
      moire ? config_.moire_attitude_sigma_min_rad : config_.vision_attitude_sigma_min_rad;
  for (int i = 0; i < 6; ++i) {
    const double var = m.covariance(i, i);
    if (!std::isfinite(var) || !(var > 0.0)) {
      return false;
    }
    const double floor = i < 3 ? floor_p : floor_att;
    const double sigma = std::max(std::sqrt(var) * config_.vision_noise_scale, floor);
    if (i < 3) {
      out.sigma_p_m(i) = sigma;
    } else {
      out.sigma_att_rad(i - 3) = sigma;
    }
  }
  return true;
}

InputResult StateEstimator::add_vision(const VisionMeasurement& m) {
  if (!m.ok()) {
    ++counters_.vision_lost;
    return InputResult::kRejected;
  }
  VisionSample sample;
  if (!to_sample(m, sample)) {
    ++counters_.vision_invalid;
    if (log_ != nullptr) {
      log_->log(LogLevel::kWarning, "ekf: vision frame {} rejected: invalid pose or covariance",
                m.frame);
    }
    return InputResult::kRejected;
  }
  const InputResult r = backend_->add_vision(sample);
  publish();
  return r;
}

InputResult StateEstimator::add_range(const RangeSample& s) {
  if (!std::isfinite(s.distance_m) || !std::isfinite(s.sigma_m) || s.sigma_m < 0.0) {
    ++counters_.range_invalid;
    return InputResult::kRejected;
  }
  const InputResult r = backend_->add_range(s);
  publish();
  return r;
}

InputResult StateEstimator::add_deck_plane(const DeckPlaneSample& s) {
  if (!std::isfinite(s.height_m) || !std::isfinite(s.roll_rad) || !std::isfinite(s.pitch_rad) ||
      !finite(s.sigma) || s.sigma.minCoeff() < 0.0) {
    ++counters_.deck_invalid;
    return InputResult::kRejected;
  }
  const InputResult r = backend_->add_deck_plane(s);
  publish();
  return r;
}

void StateEstimator::publish() {
  nav_ = backend_->nav();
  const FusionCounters& c = nav_.counters;
  if (log_ != nullptr) {
    if (c.initialisations > logged_.initialisations) {
      log_->log(LogLevel::kNotice, "ekf: initialised from vision at z {} m ({})", nav_.p_TB(2),
                to_string(config_.filter));
    }
    if (c.resets_after_loss > logged_.resets_after_loss) {
      log_->log(LogLevel::kNotice, "ekf: reset on reacquisition after a loss of more than {} s",
                config_.reset_after_loss_s);
    }
    if (c.resets_after_rejections > logged_.resets_after_rejections) {
      log_->log(LogLevel::kWarning, "ekf: reset after {} consecutive rejected vision poses",
                config_.reset_after_rejections);
    }
    if (c.vision_rejected > logged_.vision_rejected) {
      log_->log(LogLevel::kWarning, "ekf: vision position rejected by the gate (NIS {})",
                c.last_vision_nis);
    }
    if (c.deck_rejected > logged_.deck_rejected) {
      log_->log(LogLevel::kWarning, "ekf: deck plane rejected by the gate (NIS {})",
                c.last_deck_nis);
    }
    if (c.yaw_branch_flips > logged_.yaw_branch_flips) {
      log_->log(LogLevel::kInfo, "ekf: H yaw taken on the filter's branch (modulo 180 deg)");
    }
  }
  logged_ = c;
}

}  // namespace deckhand::est
