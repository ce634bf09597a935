#include "estimation/deck_observer.h"

#include <algorithm>
#include <cmath>

namespace deckhand::est {
namespace {

// A tilt series interrupted this long restarts: the fit would join two unrelated stretches.
constexpr double kMaxGapS = 1.0;
// A forecast beyond this multiple of the largest tilt seen is a fit gone wrong, not a forecast.
constexpr double kSaneForecastFactor = 2.0;
// ... over the horizons a landing asks about (a fit's poles a hair outside the unit circle are
// harmless over seconds and would fail any check over minutes).
constexpr double kSaneHorizonS = 10.0;

// The data rows plus one Tikhonov row per coefficient.
std::size_t fit_rows(const DeckMotionConfig& c) {
  return c.history_slots() + static_cast<std::size_t>(std::clamp(c.ar_order, 1, 8)) + 1;
}

}  // namespace

DeckObserver::DeckObserver(const DeckMotionConfig& config)
    : config_(config),
      slot_ns_(std::llround(1e9 / config.sample_rate_hz)),
      series_(config.history_slots(), Vec2::Zero()),
      design_(static_cast<Eigen::Index>(fit_rows(config)),
              static_cast<Eigen::Index>(std::clamp(config.ar_order, 1, kMaxOrder) + 1)),
      target_(static_cast<Eigen::Index>(fit_rows(config))) {
  config_.ar_order = std::clamp(config_.ar_order, 1, kMaxOrder);
}

void DeckObserver::add_attitude(std::int64_t t_ns, const EulerZyx& attitude) noexcept {
  if (att_count_ > 0 && t_ns <= attitudes_[(att_head_ + att_count_ - 1) % kAttitudes].t_ns) {
    return;  // time order only
  }
  if (!std::isfinite(attitude.roll_rad) || !std::isfinite(attitude.pitch_rad)) {
    return;
  }
  if (att_count_ == kAttitudes) {
    att_head_ = (att_head_ + 1) % kAttitudes;
    --att_count_;
  }
  attitudes_[(att_head_ + att_count_) % kAttitudes] = {t_ns, attitude.roll_rad, attitude.pitch_rad};
  ++att_count_;
}

bool DeckObserver::attitude_at(std::int64_t t_ns, double& roll, double& pitch) const noexcept {
  const auto max_age = static_cast<std::int64_t>(config_.attitude_max_age_s * 1e9);
  // Newest first: the capture time is usually a few tens of milliseconds back.
  for (std::size_t k = att_count_; k-- > 0;) {
    const Attitude& a = attitudes_[(att_head_ + k) % kAttitudes];
    if (a.t_ns > t_ns) {
      continue;
    }
    if (t_ns - a.t_ns > max_age) {
      return false;
    }
    roll = a.roll;
    pitch = a.pitch;
    if (k + 1 < att_count_) {  // between two samples: interpolate
      const Attitude& b = attitudes_[(att_head_ + k + 1) % kAttitudes];
      const double w = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
      roll += w * (b.roll - a.roll);
      pitch += w * (b.pitch - a.pitch);
    }
    return true;
  }
  return false;
}

bool DeckObserver::level(const VisionMeasurement& in, VisionMeasurement& out) noexcept {
  double roll = 0.0, pitch = 0.0;
  if (!in.ok() || !attitude_at(in.t_capture_ns, roll, pitch)) {
    ++counters_.no_attitude;
    return false;
  }
  const Mat3& R_TB = in.target_from_body.R;
  const Mat3 tilt_LB = rotation_from_euler({roll, pitch, 0.0});
  const EulerZyx deck = euler_from_rotation(tilt_LB * R_TB.transpose());
  const Mat3 R_LT = rotation_from_euler({deck.roll_rad, deck.pitch_rad, 0.0});
  out = in;
  out.target_from_body = Pose{R_LT * R_TB, R_LT * in.target_from_body.p};
  // Both blocks turn with the frame (the attitude one to first order, as the EKF uses it).
  out.covariance.topLeftCorner<3, 3>() =
      R_LT * in.covariance.topLeftCorner<3, 3>() * R_LT.transpose();
  out.covariance.bottomRightCorner<3, 3>() =
      R_LT * in.covariance.bottomRightCorner<3, 3>() * R_LT.transpose();
  ++counters_.levelled;
  append(DeckTilt{in.t_capture_ns, deck.roll_rad, deck.pitch_rad});
  return true;
}

void DeckObserver::push_slot(const Vec2& tilt) noexcept {
  const std::size_t n = series_.size();
  if (count_ == n) {
    head_ = (head_ + 1) % n;
    --count_;
  }
  series_[(head_ + count_) % n] = tilt;
  ++count_;
}

Vec2 DeckObserver::slot(std::size_t age) const noexcept {
  return series_[(head_ + count_ - 1 - age) % series_.size()];
}

// Each bin holds the mean of the tilts captured in it (three poses at 30 fps in a 10 Hz bin:
// the noise averages down); a bin no pose fell into is interpolated between its neighbours.
void DeckObserver::append(const DeckTilt& tilt) noexcept {
  if (have_latest_ && tilt.t_ns <= latest_.t_ns) {
    return;
  }
  const Vec2 v(tilt.roll_rad, tilt.pitch_rad);
  if (!have_latest_ || static_cast<double>(tilt.t_ns - latest_.t_ns) * 1e-9 > kMaxGapS) {
    counters_.series_resets += have_latest_ ? 1 : 0;
    count_ = 0;
    fitted_ = false;
    observed_max_rad_ = 0.0;
    bin_start_ns_ = tilt.t_ns;
    bin_sum_ = v;
    bin_n_ = 1;
  } else {
    bool closed = false;
    while (tilt.t_ns >= bin_start_ns_ + slot_ns_) {
      const std::int64_t centre = bin_start_ns_ + slot_ns_ / 2;
      Vec2 value;
      if (bin_n_ > 0) {
        value = bin_sum_ / static_cast<double>(bin_n_);
      } else {  // empty: between the newest closed bin and this pose
        const Vec2 before = slot(0);
        const double w = static_cast<double>(centre - newest_slot_ns_) /
                         static_cast<double>(tilt.t_ns - newest_slot_ns_);
        value = before + w * (v - before);
      }
      push_slot(value);
      observed_max_rad_ = std::max(observed_max_rad_, value.norm());
      newest_slot_ns_ = centre;
      bin_start_ns_ += slot_ns_;
      bin_sum_.setZero();
      bin_n_ = 0;
      closed = true;
    }
    bin_sum_ += v;
    ++bin_n_;
    if (closed && predictable()) {
      fit();
    }
  }
  latest_ = tilt;
  have_latest_ = true;
}

bool DeckObserver::predictable() const noexcept {
  return static_cast<double>(count_) >= config_.min_history_s * config_.sample_rate_hz &&
         count_ > static_cast<std::size_t>(2 * config_.ar_order + 2);
}

// Least squares by Householder QR, in place on the preallocated data matrix (Eigen's own
// solvers allocate their workspace). A whisker of Tikhonov regularisation in extra rows keeps a
// rank-deficient fit well-posed without squaring the condition number as a ridge on the normal
// equations would. Returns the residual sum of squares, or a negative value when not finite.
double DeckObserver::fit_axis(int axis, int order) noexcept {
  const int p = config_.ar_order;  // the data matrix is laid out for the full order
  const Eigen::Index n = order + 1;
  const auto rows = static_cast<Eigen::Index>(count_ - static_cast<std::size_t>(p));
  const Eigen::Index m = design_.rows();
  design_.setZero();  // rows beyond the data add nothing to the least squares
  target_.setZero();
  double scale2 = 0.0;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const auto k = static_cast<std::size_t>(r);
    target_(r) = slot(k)(axis);
    design_(r, 0) = 1.0;
    for (int i = 0; i < order; ++i) {
      design_(r, i + 1) = slot(k + 1 + static_cast<std::size_t>(i))(axis);
    }
    scale2 += target_(r) * target_(r);
  }
  const double tikhonov = 1e-6 * std::sqrt(scale2 / static_cast<double>(rows) + 1e-12);
  for (Eigen::Index j = 0; j < n; ++j) {
    design_(m - n + j, j) = tikhonov;
  }
  std::array<double, kMaxOrder + 1> diag{};
  for (Eigen::Index j = 0; j < n; ++j) {
    auto v = design_.col(j).tail(m - j);
    const double norm = v.norm();
    if (norm == 0.0) {
      continue;
    }
    const double alpha = v(0) > 0.0 ? -norm : norm;
    v(0) -= alpha;
    const double vv = v.squaredNorm();
    for (Eigen::Index k = j + 1; k < n; ++k) {
      auto c = design_.col(k).tail(m - j);
      c -= (2.0 * v.dot(c) / vv) * v;
    }
    auto t = target_.tail(m - j);
    t -= (2.0 * v.dot(t) / vv) * v;
    diag[static_cast<std::size_t>(j)] = alpha;
  }
  // R a = (Qᵀ b)[0, n): R's diagonal in `diag`, above it in design_.
  std::array<double, kMaxOrder + 1> a{};
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double sum = target_(i);
    for (Eigen::Index k = i + 1; k < n; ++k) {
      sum -= design_(i, k) * a[static_cast<std::size_t>(k)];
    }
    const double d = diag[static_cast<std::size_t>(i)];
    a[static_cast<std::size_t>(i)] = d != 0.0 ? sum / d : 0.0;
  }
  bool finite = true;
  for (Eigen::Index i = 0; i < n; ++i) {
    finite = finite && std::isfinite(a[static_cast<std::size_t>(i)]);
  }
  const auto ax = static_cast<std::size_t>(axis);
  intercept_[ax] = a[0];
  ar_[ax].fill(0.0);
  for (int i = 0; i < order; ++i) {
    ar_[ax][static_cast<std::size_t>(i)] = a[static_cast<std::size_t>(i + 1)];
  }
  // What is left of Qᵀ b below the first n rows is the residual.
  return finite ? target_.tail(m - n).squaredNorm() : -1.0;
}

// Per axis, the full order first; a forecast that runs away (extra roots outside the unit
// circle, which an over-parametrised fit of fewer components than the order allows may place
// there) steps the order down by two: one sinusoid fitted with four lags becomes one with two.
void DeckObserver::fit() noexcept {
  const int p = config_.ar_order;
  const auto rows = static_cast<double>(count_ - static_cast<std::size_t>(p));
  double residual2 = 0.0;
  bool ok = true;
  for (int axis = 0; axis < 2 && ok; ++axis) {
    bool axis_ok = false;
    for (int order = p; order >= 1 && !axis_ok; order -= 2) {
      const double r2 = fit_axis(axis, order);
      if (r2 >= 0.0 && forecast_sane(axis)) {
        residual2 += r2;
        axis_ok = true;
      }
    }
    ok = axis_ok;
  }
  fit_residual_ = std::sqrt(residual2 / (2.0 * rows));
  fitted_ = ok;
  counters_.fits += fitted_ ? 1 : 0;
  counters_.refused_fits += fitted_ ? 0 : 1;
}

// Runs the model forward from the newest bin: visit(bin centre, predicted roll/pitch) for the
// newest bin itself and every one after it up to `until_ns` inclusive. Returns false to stop.
template <typename Visit>
void DeckObserver::forecast(std::int64_t until_ns, Visit&& visit) const noexcept {
  const auto p = static_cast<std::size_t>(config_.ar_order);
  std::array<Vec2, kMaxOrder> x{};  // newest first
  for (std::size_t i = 0; i < p; ++i) {
    x[i] = slot(i);
  }
  std::int64_t ts = newest_slot_ns_;
  visit(ts, x[0]);
  while (ts < until_ns) {
    Vec2 next(intercept_[0], intercept_[1]);
    for (std::size_t i = 0; i < p; ++i) {
      next(0) += ar_[0][i] * x[i](0);
      next(1) += ar_[1][i] * x[i](1);
    }
    for (std::size_t i = p - 1; i > 0; --i) {
      x[i] = x[i - 1];
    }
    x[0] = next;
    ts += slot_ns_;
    visit(ts, next);
  }
}

bool DeckObserver::forecast_sane(int axis) const noexcept {
  const double bound = kSaneForecastFactor * observed_max_rad_ + deg_to_rad(0.5);
  bool sane = true;
  forecast(newest_slot_ns_ + static_cast<std::int64_t>(kSaneHorizonS * 1e9),
           [&](std::int64_t, const Vec2& tilt) {
             sane = sane && std::abs(tilt(axis)) <= bound;  // false for NaN too
           });
  return sane;
}

double DeckObserver::predicted_max_tilt_rad(std::int64_t t_ns, double horizon_s) const noexcept {
  if (!fitted_ || !predictable()) {
    return std::numeric_limits<double>::infinity();
  }
  const std::int64_t end_ns = t_ns + static_cast<std::int64_t>(horizon_s * 1e9);
  double worst = 0.0;
  // Every bin overlapping [t_ns, end_ns] (the newest measured one if t_ns is older).
  forecast(end_ns + slot_ns_, [&](std::int64_t ts, const Vec2& tilt) {
    if (ts + slot_ns_ > t_ns && ts - slot_ns_ < end_ns) {
      worst = std::max(worst, tilt.norm());
    }
  });
  return worst;
}

DeckTilt DeckObserver::predicted(std::int64_t t_ns) const noexcept {
  DeckTilt d = latest_;
  if (!fitted_ || !predictable() || t_ns <= newest_slot_ns_) {
    return d;
  }
  // Linear between the two bins around t_ns.
  std::int64_t t0 = newest_slot_ns_;
  Vec2 v0 = slot(0), v1 = v0;
  forecast(t_ns, [&](std::int64_t ts, const Vec2& tilt) {
    if (ts <= t_ns) {
      t0 = ts;
      v0 = tilt;
    }
    v1 = tilt;
  });
  const double w = static_cast<double>(t_ns - t0) / static_cast<double>(slot_ns_);
  const Vec2 v = v0 + std::clamp(w, 0.0, 1.0) * (v1 - v0);
  return DeckTilt{t_ns, v(0), v(1)};
}

}  // namespace deckhand::est
