#pragma once
// The moving deck's tilt, measured and predicted (Lin et al.'s future work: land in a quiescent
// period). Vision gives the body's attitude relative to the deck, R_TB; the IMU's own attitude
// solution gives it relative to gravity. Together they give the deck's roll and pitch relative
// to the level frame L that sits at the deck centre with the deck's heading:
//     R_LT = Rz(−ψ) · Ry(θ_imu) Rx(φ_imu) · R_TBᵀ,  ψ its yaw
// (L's heading is defined as the deck's, so only the IMU's roll and pitch are used: its heading
// is magnetic or free and means nothing here). Each pose is then re-expressed in L, where
// gravity is where the EKF assumes it, and the controller holds the vehicle over the deck
// centre instead of swinging with the deck.
//
// The tilt series — the poses' tilts averaged into fixed-rate bins, empty bins interpolated —
// is fitted by an autoregressive model with an intercept (a sum of k sinusoids is exactly an
// AR(2k) process: ship motion is a few dominant components), by least squares on the data
// matrix with a Householder QR (the normal equations are hopelessly ill-conditioned: at 10 Hz
// the poles sit next to z = 1), and run forward to say how tilted the deck will be over
// the next seconds. A fit whose forecast leaves twice the range the deck has shown is refused.
//
// Thread-bound to the estimator thread. The constructor allocates the series; nothing after it
// allocates, locks or blocks.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "estimation/deck_config.h"
#include "geometry/pose.h"
#include "vision/pose_estimator.h"

namespace deckhand::est {

struct DeckTilt {
  std::int64_t t_ns = 0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

struct DeckObserverCounters {
  std::uint64_t levelled = 0;       // vision poses re-expressed in L
  std::uint64_t no_attitude = 0;    // ... refused: no IMU attitude near the capture time
  std::uint64_t series_resets = 0;  // a gap in the tilt series: its history restarts
  std::uint64_t fits = 0;
  std::uint64_t refused_fits = 0;  // not finite, or a forecast beyond the deck's own range
};

class DeckObserver {
 public:
  explicit DeckObserver(const DeckMotionConfig& config);

  // The IMU's own attitude solution (gravity-referenced roll and pitch), in time order.
  void add_attitude(std::int64_t t_ns, const EulerZyx& attitude) noexcept;
  // `in` (relative to the deck) re-expressed in the level deck frame. False, `out` untouched,
  // when no attitude is close enough to the capture time (or `in` has no pose).
  bool level(const VisionMeasurement& in, VisionMeasurement& out) noexcept;

  // Whether enough history has been seen to predict.
  bool predictable() const noexcept;
  // The largest tilt (√(roll² + pitch²)) predicted over [t_ns, t_ns + horizon_s]; infinity when
  // not predictable.
  double predicted_max_tilt_rad(std::int64_t t_ns, double horizon_s) const noexcept;
  // The predicted roll and pitch at t_ns (the newest measured when not predictable).
  DeckTilt predicted(std::int64_t t_ns) const noexcept;

  const DeckTilt& latest() const noexcept { return latest_; }
  // RMS one-step residual of the last fit [rad] (how well the model explains the deck).
  double fit_residual_rad() const noexcept { return fit_residual_; }
  const DeckObserverCounters& counters() const noexcept { return counters_; }
  const DeckMotionConfig& config() const noexcept { return config_; }

 private:
  static constexpr int kMaxOrder = 8;
  static constexpr std::size_t kAttitudes = 128;
  struct Attitude {
    std::int64_t t_ns = 0;
    double roll = 0.0, pitch = 0.0;
  };
  bool attitude_at(std::int64_t t_ns, double& roll, double& pitch) const noexcept;
  void append(const DeckTilt& tilt) noexcept;
  void push_slot(const Vec2& tilt) noexcept;
  void fit() noexcept;
  double fit_axis(int axis, int order) noexcept;
  bool forecast_sane(int axis) const noexcept;
  Vec2 slot(std::size_t age) const noexcept;  // 0: newest
  template <typename Visit>
  void forecast(std::int64_t until_ns, Visit&& visit) const noexcept;

  DeckMotionConfig config_;
  std::int64_t slot_ns_;
  std::array<Attitude, kAttitudes> attitudes_{};
  std::size_t att_head_ = 0, att_count_ = 0;
  std::vector<Vec2> series_;  // ring of binned (roll, pitch), at the bins' centres
  std::size_t head_ = 0, count_ = 0;
  std::int64_t bin_start_ns_ = 0;  // the open bin [start, start + slot)
  Vec2 bin_sum_ = Vec2::Zero();
  int bin_n_ = 0;
  std::int64_t newest_slot_ns_ = 0;  // centre of the newest closed bin
  DeckTilt latest_;
  bool have_latest_ = false;
  // The fit, per axis: x[k] = c + Σ a_i x[k−i]. Data matrix and QR sized at construction.
  std::array<std::array<double, kMaxOrder>, 2> ar_{};
  std::array<double, 2> intercept_{};
  Eigen::MatrixXd design_;
  Eigen::VectorXd target_;
  double observed_max_rad_ = 0.0;  // largest |tilt| in the series
  bool fitted_ = false;
  double fit_residual_ = std::numeric_limits<double>::infinity();
  DeckObserverCounters counters_;
};

}  // namespace deckhand::est
