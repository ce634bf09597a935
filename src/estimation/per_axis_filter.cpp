#include "estimation/per_axis_filter.h"

#include <algorithm>
#include <cmath>

#include "estimation/chi_square.h"
#include "estimation/deck_fusion.h"
#include "estimation/vision_start.h"

namespace deckhand::est {

namespace {

// The complementary filter keeps no covariance; these are its typical errors in hover,
// published so readers see a figure rather than zero.
constexpr double kNominalTiltSigmaRad = 0.02;
constexpr double kNominalYawSigmaRad = 0.03;
// Accelerometer measurement error added for the complementary filter's tilt error (g × ~0.3°).
constexpr double kTiltAccelSigmaM_s2 = 0.05;
constexpr double kInitAccelSigmaM_s2 = 1.0;
// Integral gain of the complementary filter (Mahony): removes the gyro bias's tilt offset.
constexpr double kBiasGainPerS2 = 0.05;

Quat yaw_rotation(double angle) {
  return Quat{std::cos(0.5 * angle), 0.0, 0.0, std::sin(0.5 * angle)};
}

}  // namespace

PerAxisFilter::PerAxisFilter(const EkfConfig& config)
    : config_(config),
      vision_gate_(chi_square_quantile(config.vision_gate_probability, 3)),
      yaw_gate_(chi_square_quantile(config.vision_gate_probability, 1)),
      range_gate_(chi_square_quantile(config.range_gate_probability, 1)),
      deck_gate_(chi_square_quantile(config.deck_gate_probability, 1)) {}

PerAxisFilter::State PerAxisFilter::initial(const ImuSample& first) const {
  State s;
  s.t_ns = first.t_ns;
  s.accel_lpf = first.accel_m_s2;
  s.have_accel = true;
  s.last_gyro = first.gyro_rad_s;
  for (int i = 0; i < 3; ++i) {
    s.x[i].setZero();
    s.P[i].setZero();
  }
  return s;
}

void PerAxisFilter::propagate(State& s, const ImuSample& prev, const ImuSample& cur) const {
  const double dt = static_cast<double>(cur.t_ns - prev.t_ns) * 1e-9;
  const double alpha = dt / (config_.gravity_window_s + dt);
  s.accel_lpf += alpha * (cur.accel_m_s2 - s.accel_lpf);
  s.accel_window_s += dt;
  s.last_gyro = cur.gyro_rad_s;
  s.t_ns = cur.t_ns;
  ++s.counters.imu_steps;
  if (!s.initialised) {
    return;
  }

  // Attitude: gyro integration, roll/pitch pulled toward gravity while |f| ≈ g.
  const Vec3 omega = 0.5 * (prev.gyro_rad_s + cur.gyro_rad_s) - s.gyro_bias;
  const Vec3 f = 0.5 * (prev.accel_m_s2 + cur.accel_m_s2);
  const Mat3 R0 = s.q.rotation();
  s.q = (s.q * Quat::from_rotation_vector(omega * dt)).normalized();
  const double fn = norm(f);
  if (std::fabs(fn - config_.gravity_m_s2) < 0.1 * config_.gravity_m_s2) {
    const Mat3 R = s.q.rotation();
    const Vec3 down_measured = f * (-1.0 / fn);
    const Vec3 down_predicted(R(2, 0), R(2, 1), R(2, 2));
    const Vec3 error = cross(down_measured, down_predicted);
    s.q = (s.q * Quat::from_rotation_vector(error * (config_.baseline_tilt_gain_per_s * dt)))
              .normalized();
    s.gyro_bias -= error * (kBiasGainPerS2 * dt);
  }
  const Mat3 R1 = s.q.rotation();
  const Vec3 a_T = 0.5 * (mat_vec(R0, f) + mat_vec(R1, f)) + Vec3(0.0, 0.0, config_.gravity_m_s2);

  Mat<4, 4> F = Mat<4, 4>::Identity();
  F(0, 1) = dt;
  F(0, 2) = 0.5 * dt * dt;
  F(1, 2) = dt;
  const double qj = config_.baseline_jerk_m_s3_rthz * config_.baseline_jerk_m_s3_rthz;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt, dt5 = dt4 * dt;
  Mat<4, 4> Q = Mat<4, 4>::Zero();
  Q(0, 0) = qj * dt5 / 20.0;
  Q(0, 1) = Q(1, 0) = qj * dt4 / 8.0;
  Q(0, 2) = Q(2, 0) = qj * dt3 / 6.0;
  Q(1, 1) = qj * dt3 / 3.0;
  Q(1, 2) = Q(2, 1) = qj * dt2 / 2.0;
  Q(2, 2) = qj * dt;
  Q(3, 3) =
      config_.baseline_accel_bias_walk_m_s3_rthz * config_.baseline_accel_bias_walk_m_s3_rthz * dt;
  const double accel_var = config_.accel_noise_m_s2_rthz * config_.accel_noise_m_s2_rthz / dt +
                           kTiltAccelSigmaM_s2 * kTiltAccelSigmaM_s2;
  for (int i = 0; i < 3; ++i) {
    s.x[i] = mul<4, 4, 1>(F, s.x[i]);
    s.P[i] = mul_bt<4, 4, 4>(mul<4, 4, 4>(F, s.P[i]), F) + Q;
    // Accelerometer: measures acceleration + bias.
    const double innovation = a_T(i) - (s.x[i](2) + s.x[i](3));
    const Vec<4> pht(s.P[i](0, 2) + s.P[i](0, 3), s.P[i](1, 2) + s.P[i](1, 3),
                     s.P[i](2, 2) + s.P[i](2, 3), s.P[i](3, 2) + s.P[i](3, 3));
    const double S = pht(2) + pht(3) + accel_var;
    const Vec<4> k = pht / S;
    s.x[i] += k * innovation;
    s.P[i] -= mul_bt<4, 1, 4>(k, pht);
    symmetrise(s.P[i]);
  }
}

void PerAxisFilter::initialise(State& s, const VisionSample& m, bool keep) const {
  const double dt_off = static_cast<double>(m.t_ns - s.t_ns) * 1e-9;
  EulerZyx e;
  const EulerZyx old = euler_from_rotation(s.q.rotation());
  if ((m.flags & kFlagAttitudeFromVision) != 0) {
    e.roll_rad = m.attitude.roll_rad;
    e.pitch_rad = m.attitude.pitch_rad;
  } else if (keep) {
    e.roll_rad = old.roll_rad;
    e.pitch_rad = old.pitch_rad;
  } else {
    const Vec3& f = s.accel_lpf;
    e.roll_rad = std::atan2(-f(1), -f(2));
    e.pitch_rad = std::atan2(f(0), std::sqrt(f(1) * f(1) + f(2) * f(2)));
  }
  e.yaw_rad = m.attitude.yaw_rad;
  if (keep && (m.flags & kYawModuloPiFlags) != 0 &&
      std::fabs(wrap_pi(e.yaw_rad - old.yaw_rad)) > 0.5 * kPi) {
    e.yaw_rad = wrap_pi(e.yaw_rad + kPi);
    ++s.counters.yaw_branch_flips;
  }
  s.q = Quat::from_rotation(rotation_from_euler(e));
  const double sv0 = config_.init_velocity_sigma_m_s * config_.init_velocity_sigma_m_s;
  const double sb0 = config_.init_accel_bias_sigma_m_s2 * config_.init_accel_bias_sigma_m_s2;
  for (int i = 0; i < 3; ++i) {
    Vec<4>& x = s.x[i];
    Mat<4, 4>& P = s.P[i];
    const double v = keep ? x(1) : 0.0;
    const double bias = keep ? x(3) : 0.0;
    const double bias_var = keep ? P(3, 3) : sb0;
    const double vel_var = keep ? std::max(P(1, 1), sv0) : sv0;
    x = Vec<4>(m.p_TB(i) - v * dt_off, v, 0.0, bias);
    P.setZero();
    P(0, 0) = m.sigma_p_m(i) * m.sigma_p_m(i);
    P(1, 1) = vel_var;
    P(2, 2) = kInitAccelSigmaM_s2 * kInitAccelSigmaM_s2;
    P(3, 3) = bias_var;
  }
  s.initialised = true;
  s.t_last_vision_ns = m.t_ns;
  s.counters.consecutive_rejections = 0;
}

void PerAxisFilter::fuse_vision(State& s, const VisionSample& m) const {
  const double since_s = static_cast<double>(m.t_ns - s.t_last_vision_ns) * 1e-9;
  if (vision_start_or_reset(s, m, config_, [&](bool keep) { initialise(s, m, keep); })) {
    return;
  }
  const double dt_off = static_cast<double>(m.t_ns - s.t_ns) * 1e-9;
  // Position: three scalar updates, gated together (3 dof).
  double innovation[3], S[3], nis = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Mat<4, 4>& P = s.P[i];
    innovation[i] = m.p_TB(i) - (s.x[i](0) + dt_off * s.x[i](1));
    S[i] = P(0, 0) + 2.0 * dt_off * P(0, 1) + dt_off * dt_off * P(1, 1) +
           m.sigma_p_m(i) * m.sigma_p_m(i);
    nis += innovation[i] * innovation[i] / S[i];
  }
  s.counters.last_vision_nis = nis;
  s.counters.nis.vision_position.add(nis, 3, nis <= vision_gate_);
  if (!(nis <= vision_gate_)) {
    ++s.counters.vision_rejected;
    if (++s.counters.consecutive_rejections >=
        static_cast<std::uint32_t>(config_.reset_after_rejections)) {
      initialise(s, m, true);
      ++s.counters.resets_after_rejections;
    }
    return;
  }
  for (int i = 0; i < 3; ++i) {
    Mat<4, 4>& P = s.P[i];
    const Vec<4> pht(P(0, 0) + dt_off * P(0, 1), P(1, 0) + dt_off * P(1, 1),
                     P(2, 0) + dt_off * P(2, 1), P(3, 0) + dt_off * P(3, 1));
    const Vec<4> k = pht / S[i];
    s.x[i] += k * innovation[i];
    P -= mul_bt<4, 1, 4>(k, pht);
    symmetrise(P);
  }
  ++s.counters.vision_accepted;
  s.counters.consecutive_rejections = 0;

  // Yaw: the complementary filter moves a fraction of the way toward vision.
  const Mat3 R = s.q.rotation();
  double yaw_error = wrap_pi(m.attitude.yaw_rad - std::atan2(R(1, 0), R(0, 0)));
  if ((m.flags & kYawModuloPiFlags) != 0 && std::fabs(yaw_error) > 0.5 * kPi) {
    yaw_error = wrap_pi(yaw_error + kPi);
    ++s.counters.yaw_branch_flips;
  }
  const double yaw_var =
      m.sigma_att_rad(2) * m.sigma_att_rad(2) + kNominalYawSigmaRad * kNominalYawSigmaRad;
  // The complementary filter's yaw has no covariance: this "NIS" is the gate's statistic
  // against the vision σ and a nominal filter yaw σ, not a Kalman NIS.
  const double yaw_nis = yaw_error * yaw_error / yaw_var;
  s.counters.nis.vision_yaw.add(yaw_nis, 1, yaw_nis <= yaw_gate_);
  if (yaw_nis <= yaw_gate_) {
    const double fraction = std::min(1.0, config_.baseline_yaw_gain_per_s * since_s);
    s.q = (yaw_rotation(fraction * yaw_error) * s.q).normalized();
    ++s.counters.yaw_accepted;
  } else {
    ++s.counters.yaw_rejected;
  }
  s.t_last_vision_ns = m.t_ns;
}

void PerAxisFilter::fuse_range(State& s, const RangeSample& r) const {
  const Mat3 R = s.q.rotation();
  const double c = R(2, 2);
  if (!s.initialised || !std::isfinite(r.distance_m) || r.distance_m < config_.range_min_m ||
      r.distance_m > config_.range_max_m || c < std::cos(config_.range_max_tilt_rad)) {
    ++s.counters.range_invalid;
    return;
  }
  const double sigma = (r.sigma_m > 0.0 ? r.sigma_m : config_.range_sigma_m) * c;
  const bool ok =
      update_z(s, -r.distance_m * c, sigma, r.t_ns, range_gate_, s.counters.last_range_nis);
  s.counters.nis.range.add(s.counters.last_range_nis, 1, ok);
  if (ok) {
    ++s.counters.range_accepted;
  } else {
    ++s.counters.range_rejected;
  }
}

bool PerAxisFilter::update_z(State& s, double z_m, double sigma_m, std::int64_t t_ns, double gate,
                             double& nis) const {
  const double dt_off = static_cast<double>(t_ns - s.t_ns) * 1e-9;
  Mat<4, 4>& P = s.P[2];
  const double innovation = z_m - (s.x[2](0) + dt_off * s.x[2](1));
  const double S = P(0, 0) + 2.0 * dt_off * P(0, 1) + dt_off * dt_off * P(1, 1) + sigma_m * sigma_m;
  nis = innovation * innovation / S;
  if (!(nis <= gate)) {
    return false;
  }
  const Vec<4> pht(P(0, 0) + dt_off * P(0, 1), P(1, 0) + dt_off * P(1, 1),
                   P(2, 0) + dt_off * P(2, 1), P(3, 0) + dt_off * P(3, 1));
  const Vec<4> k = pht / S;
  s.x[2] += k * innovation;
  P -= mul_bt<4, 1, 4>(k, pht);
  symmetrise(P);
  return true;
}

// The height only: this baseline's attitude is a complementary filter with no measurement
// covariance to weigh a tilt against (docs/ekf.md).
void PerAxisFilter::fuse_deck_plane(State& s, const DeckPlaneSample& m) const {
  if (!s.initialised || !deck_sample_valid(m, config_)) {
    ++s.counters.deck_invalid;
    return;
  }
  const double sigma = deck_sample_sigma(m, config_)(0);
  const bool ok = update_z(s, -m.height_m, sigma, m.t_ns, deck_gate_, s.counters.last_deck_nis);
  s.counters.nis.deck.add(s.counters.last_deck_nis, 1, ok);
  if (ok) {
    ++s.counters.deck_accepted;
    s.t_last_deck_ns = m.t_ns;
  } else {
    ++s.counters.deck_rejected;
  }
}

NavState PerAxisFilter::nav(const State& s) const {
  NavState n;
  n.t_ns = s.t_ns;
  n.counters = s.counters;
  if (!s.initialised) {
    return n;
  }
  n.t_last_vision_ns = s.t_last_vision_ns;
  n.t_last_deck_ns = s.t_last_deck_ns;
  n.status = static_cast<double>(s.t_ns - s.t_last_vision_ns) * 1e-9 > config_.coasting_after_s
                 ? NavStatus::kCoasting
                 : NavStatus::kTracking;
  for (int i = 0; i < 3; ++i) {
    n.p_TB(i) = s.x[i](0);
    n.v_T(i) = s.x[i](1);
    n.accel_bias(i) = s.x[i](3);
    n.sigma_p_m(i) = std::sqrt(s.P[i](0, 0));
    n.sigma_v_m_s(i) = std::sqrt(s.P[i](1, 1));
  }
  n.R_TB = s.q.rotation();
  n.attitude = euler_from_rotation(n.R_TB);
  n.omega_B = s.last_gyro - s.gyro_bias;
  n.gyro_bias = s.gyro_bias;
  n.sigma_att_rad = Vec3(kNominalTiltSigmaRad, kNominalTiltSigmaRad, kNominalYawSigmaRad);
  return n;
}

}  // namespace deckhand::est
