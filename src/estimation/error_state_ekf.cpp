#include "estimation/error_state_ekf.h"

#include <algorithm>
#include <cmath>

#include "estimation/chi_square.h"
#include "estimation/deck_fusion.h"
#include "estimation/vision_start.h"

namespace deckhand::est {

namespace {

// The target velocity's high-pass, in its decay time constants (a 1 s decay: 10 s, which keeps
// 99 % of a 0.1 Hz deck's motion).
constexpr double kTargetVelocityHighPassTaus = 10.0;

void set_block(Mat<15, 15>& m, int r, int c, const Mat3& b) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      m(r + i, c + j) = b(i, j);
    }
  }
}

// Roll and pitch of a measured specific force at rest (it points up: -g along body z level).
EulerZyx tilt_from_gravity(const Vec3& f) {
  EulerZyx e;
  e.roll_rad = std::atan2(-f(1), -f(2));
  e.pitch_rad = std::atan2(f(0), std::sqrt(f(1) * f(1) + f(2) * f(2)));
  return e;
}

// 1σ of yaw given the body-frame attitude covariance block.
double yaw_sigma(const Mat<15, 15>& P, const Mat3& R) {
  const Mat3 j = euler_jacobian_body(R);
  double v = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      v += j(2, a) * P(ErrorStateEkf::kTheta + a, ErrorStateEkf::kTheta + b) * j(2, b);
    }
  }
  return std::sqrt(std::max(v, 0.0));
}

}  // namespace

ErrorStateEkf::ErrorStateEkf(const EkfConfig& config)
    : config_(config), gravity_T_(0.0, 0.0, config.gravity_m_s2) {
  for (int k = 1; k <= 3; ++k) {
    vision_gate_[k] = chi_square_quantile(config_.vision_gate_probability, k);
  }
  range_gate_ = chi_square_quantile(config_.range_gate_probability, 1);
  deck_gate_ = chi_square_quantile(config_.deck_gate_probability, 3);
}

ErrorStateEkf::State ErrorStateEkf::initial(const ImuSample& first) const {
  State s;
  s.t_ns = first.t_ns;
  s.accel_lpf = first.accel_m_s2;
  s.have_accel = true;
  s.last_gyro = first.gyro_rad_s;
  return s;
}

void ErrorStateEkf::propagate(State& s, const ImuSample& prev, const ImuSample& cur) const {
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

  const Vec3 omega = 0.5 * (prev.gyro_rad_s + cur.gyro_rad_s) - s.gyro_bias;
  const Vec3 f = 0.5 * (prev.accel_m_s2 + cur.accel_m_s2) - s.accel_bias;
  const Mat3 R0 = s.q.rotation();
  const Quat dq = Quat::from_rotation_vector(omega * dt);
  const Quat q1 = (s.q * dq).normalized();
  const Mat3 R1 = q1.rotation();
  const Vec3 a = 0.5 * (mat_vec(R0, f) + mat_vec(R1, f)) + gravity_T_;
  s.p += s.v * dt + (0.5 * dt * dt) * a;
  s.v += a * dt;
  s.q = q1;
  if (config_.target_velocity_tau_s > 0.0) {
    // The target's vertical velocity (the deck's heave: in the level frame at the deck centre
    // the deck's roll and pitch do not move it sideways) decays (a Gauss–Markov velocity: the
    // best guess of a zero-mean motion one no longer sees), and what it loses the relative
    // velocity gains. The sum is high-passed over kTargetVelocityHighPassTaus time constants:
    // what is left is zero-mean, so no constant offset in it turns into a steady correction the
    // accelerometer bias would take up.
    const double dv = s.target_vz * (dt / config_.target_velocity_tau_s);
    s.v(2) += dv;
    s.p(2) += 0.5 * dt * dv;
    s.target_vz -= dv;
    s.target_vz *= 1.0 - dt / (kTargetVelocityHighPassTaus * config_.target_velocity_tau_s);
  }

  // Error-state transition (first order, with the exact rotation of δθ).
  Mat<15, 15> F = Mat<15, 15>::Identity();
  const Mat3 I = Mat3::Identity();
  const Mat3 R_fx = mat_mul(R0, skew(f));
  set_block(F, kP, kV, I * dt);
  set_block(F, kP, kTheta, R_fx * (-0.5 * dt * dt));
  set_block(F, kP, kBa, R0 * (-0.5 * dt * dt));
  set_block(F, kV, kTheta, R_fx * (-dt));
  set_block(F, kV, kBa, R0 * (-dt));
  set_block(F, kTheta, kTheta, dq.rotation().transpose());
  set_block(F, kTheta, kBg, I * (-dt));

  Mat<15, 15> P = mul_bt_sparse_b<15, 15, 15>(mul_sparse_a<15, 15, 15>(F, s.P), F);
  // The relative velocity walks with the IMU's noise and the target's own acceleration.
  const double qv = (config_.accel_noise_m_s2_rthz * config_.accel_noise_m_s2_rthz +
                     config_.target_accel_noise_m_s2_rthz * config_.target_accel_noise_m_s2_rthz) *
                    dt;
  const double qt = config_.gyro_noise_rad_s_rthz * config_.gyro_noise_rad_s_rthz * dt;
  const double qbg = config_.gyro_bias_walk_rad_s2_rthz * config_.gyro_bias_walk_rad_s2_rthz * dt;
  const double qba = config_.accel_bias_walk_m_s3_rthz * config_.accel_bias_walk_m_s3_rthz * dt;
  for (int i = 0; i < 3; ++i) {
    P(kV + i, kV + i) += qv;
    P(kTheta + i, kTheta + i) += qt;
    P(kBg + i, kBg + i) += qbg;
    P(kBa + i, kBa + i) += qba;
  }
  symmetrise(P);
  s.P = P;
}

template <int M>
bool ErrorStateEkf::update(State& s, const Mat<M, kN>& h, const Vec<M>& innovation,
                           const Vec<M>& variance, double gate, double& nis) const {
  const Mat<kN, M> pht = mul_bt_sparse_b<kN, kN, M>(s.P, h);
  Mat<M, M> S = mul_sparse_a<M, kN, M>(h, pht);
  for (int i = 0; i < M; ++i) {
    S(i, i) += variance(i);
  }
  Mat<M, M> s_inv;
  if (!invert_spd<M>(S, s_inv)) {
    nis = INFINITY;
    return false;
  }
  nis = dot<M>(innovation, mul<M, M, 1>(s_inv, innovation));
  if (!(nis <= gate)) {
    return false;
  }
  const Mat<kN, M> k = mul<kN, M, M>(pht, s_inv);
  const Vec<kN> dx = mul<kN, M, 1>(k, innovation);
  s.P -= mul_bt<kN, M, kN>(k, pht);
  symmetrise(s.P);

  s.p += dx.segment<3>(kP);
  s.v += dx.segment<3>(kV);
  if (config_.target_velocity_tau_s > 0.0) {
    // What the IMU did not explain of the relative velocity, the target did.
    s.target_vz -= dx(kV + 2);
  }
  s.q = (s.q * Quat::from_rotation_vector(dx.segment<3>(kTheta))).normalized();
  s.gyro_bias += dx.segment<3>(kBg);
  s.accel_bias += dx.segment<3>(kBa);
  return true;
}

double ErrorStateEkf::yaw_innovation(State& s, const VisionSample& m, const Mat3& R) const {
  const double predicted = std::atan2(R(1, 0), R(0, 0));
  double innovation = wrap_pi(m.attitude.yaw_rad - predicted);
  // The H is symmetric: its yaw is only known modulo 180°, so a measurement on the other
  // branch is the same measurement. Follow the filter's branch while the filter knows its yaw.
  if ((m.flags & kYawModuloPiFlags) != 0 && std::fabs(innovation) > 0.5 * kPi &&
      yaw_sigma(s.P, R) <= config_.yaw_branch_max_sigma_rad) {
    innovation = wrap_pi(innovation + kPi);
    ++s.counters.yaw_branch_flips;
  }
  return innovation;
}

void ErrorStateEkf::initialise(State& s, const VisionSample& m, bool keep_tilt_and_biases) const {
  const bool keep_state = keep_tilt_and_biases;
  const double dt_off = static_cast<double>(m.t_ns - s.t_ns) * 1e-9;
  const Mat3 R_old = s.q.rotation();
  const EulerZyx old = euler_from_rotation(R_old);

  EulerZyx e;
  double sigma_roll, sigma_pitch;
  if ((m.flags & kFlagAttitudeFromVision) != 0) {
    e.roll_rad = m.attitude.roll_rad;
    e.pitch_rad = m.attitude.pitch_rad;
    sigma_roll = m.sigma_att_rad(0);
    sigma_pitch = m.sigma_att_rad(1);
  } else if (keep_state) {
    e.roll_rad = old.roll_rad;
    e.pitch_rad = old.pitch_rad;
    sigma_roll = std::sqrt(s.P(kTheta, kTheta));
    sigma_pitch = std::sqrt(s.P(kTheta + 1, kTheta + 1));
  } else {
    const EulerZyx g = tilt_from_gravity(s.accel_lpf);
    e.roll_rad = g.roll_rad;
    e.pitch_rad = g.pitch_rad;
    sigma_roll = sigma_pitch = config_.init_tilt_sigma_rad;
  }
  e.yaw_rad = m.attitude.yaw_rad;
  if (keep_state && (m.flags & kYawModuloPiFlags) != 0 &&
      std::fabs(wrap_pi(e.yaw_rad - old.yaw_rad)) > 0.5 * kPi &&
      yaw_sigma(s.P, R_old) <= config_.yaw_branch_max_sigma_rad) {
    e.yaw_rad = wrap_pi(e.yaw_rad + kPi);
    ++s.counters.yaw_branch_flips;
  }

  const Vec3 v = keep_state ? s.v : Vec3::Zero();
  Mat<kN, kN> P = Mat<kN, kN>::Zero();
  for (int i = 0; i < 3; ++i) {
    P(kP + i, kP + i) = m.sigma_p_m(i) * m.sigma_p_m(i);
    const double sv0 = config_.init_velocity_sigma_m_s * config_.init_velocity_sigma_m_s;
    P(kV + i, kV + i) = keep_state ? std::max(s.P(kV + i, kV + i), sv0) : sv0;
  }
  P(kTheta, kTheta) = sigma_roll * sigma_roll;
  P(kTheta + 1, kTheta + 1) = sigma_pitch * sigma_pitch;
  P(kTheta + 2, kTheta + 2) = m.sigma_att_rad(2) * m.sigma_att_rad(2);
  if (keep_state) {
    for (int i = kBg; i < kN; ++i) {
      for (int j = kBg; j < kN; ++j) {
        P(i, j) = s.P(i, j);
      }
    }
  } else {
    const double sg = config_.init_gyro_bias_sigma_rad_s;
    const double sa = config_.init_accel_bias_sigma_m_s2;
    for (int i = 0; i < 3; ++i) {
      P(kBg + i, kBg + i) = sg * sg;
      P(kBa + i, kBa + i) = sa * sa;
    }
    s.gyro_bias.setZero();
    s.accel_bias.setZero();
  }

  s.q = Quat::from_rotation(rotation_from_euler(e));
  s.p = m.p_TB - v * dt_off;
  s.v = v;
  s.target_vz = 0.0;
  s.P = P;
  s.initialised = true;
  s.t_last_vision_ns = m.t_ns;
  s.counters.consecutive_rejections = 0;
}

void ErrorStateEkf::fuse_vision(State& s, const VisionSample& m) const {
  if (vision_start_or_reset(s, m, config_, [&](bool keep) { initialise(s, m, keep); })) {
    return;
  }

  const double dt_off = static_cast<double>(m.t_ns - s.t_ns) * 1e-9;
  {
    Mat<3, kN> h = Mat<3, kN>::Zero();
    for (int i = 0; i < 3; ++i) {
      h(i, kP + i) = 1.0;
      h(i, kV + i) = dt_off;
    }
    const Vec3 innovation = m.p_TB - (s.p + s.v * dt_off);
    const Vec3 variance = m.sigma_p_m.cwiseProduct(m.sigma_p_m);
    double nis = 0.0;
    const bool ok = update<3>(s, h, innovation, variance, vision_gate_[3], nis);
    s.counters.last_vision_nis = nis;
    s.counters.nis.vision_position.add(nis, 3, ok);
    if (!ok) {
      ++s.counters.vision_rejected;
      if (++s.counters.consecutive_rejections >=
          static_cast<std::uint32_t>(config_.reset_after_rejections)) {
        initialise(s, m, true);
        ++s.counters.resets_after_rejections;
      }
      return;
    }
    ++s.counters.vision_accepted;
    s.counters.consecutive_rejections = 0;
    s.t_last_vision_ns = m.t_ns;
  }
  {
    const Mat3 R = s.q.rotation();
    const Mat3 j = euler_jacobian_body(R);
    Mat<1, kN> h = Mat<1, kN>::Zero();
    for (int a = 0; a < 3; ++a) {
      h(0, kTheta + a) = j(2, a);
    }
    Vec<1> innovation(yaw_innovation(s, m, R));
    Vec<1> variance(m.sigma_att_rad(2) * m.sigma_att_rad(2));
    double nis = 0.0;
    const bool ok = update<1>(s, h, innovation, variance, vision_gate_[1], nis);
    s.counters.nis.vision_yaw.add(nis, 1, ok);
    if (ok) {
      ++s.counters.yaw_accepted;
    } else {
      ++s.counters.yaw_rejected;
    }
  }
  if ((m.flags & kFlagAttitudeFromVision) != 0) {
    const Mat3 R = s.q.rotation();
    const Mat3 j = euler_jacobian_body(R);
    const EulerZyx e = euler_from_rotation(R);
    Mat<2, kN> h = Mat<2, kN>::Zero();
    for (int a = 0; a < 3; ++a) {
      h(0, kTheta + a) = j(0, a);
      h(1, kTheta + a) = j(1, a);
    }
    const Vec2 innovation(wrap_pi(m.attitude.roll_rad - e.roll_rad),
                          m.attitude.pitch_rad - e.pitch_rad);
    const Vec2 variance(m.sigma_att_rad(0) * m.sigma_att_rad(0),
                        m.sigma_att_rad(1) * m.sigma_att_rad(1));
    double nis = 0.0;
    const bool ok = update<2>(s, h, innovation, variance, vision_gate_[2], nis);
    s.counters.nis.vision_tilt.add(nis, 2, ok);
    if (ok) {
      ++s.counters.tilt_accepted;
    } else {
      ++s.counters.tilt_rejected;
    }
  }
}

void ErrorStateEkf::fuse_range(State& s, const RangeSample& r) const {
  if (!s.initialised || !std::isfinite(r.distance_m) || r.distance_m < config_.range_min_m ||
      r.distance_m > config_.range_max_m) {
    ++s.counters.range_invalid;
    return;
  }
  const Mat3 R = s.q.rotation();
  const double c = R(2, 2);
  const double dt_off = static_cast<double>(r.t_ns - s.t_ns) * 1e-9;
  const double pz = s.p(2) + s.v(2) * dt_off;
  if (c < std::cos(config_.range_max_tilt_rad) || pz >= 0.0) {
    ++s.counters.range_invalid;
    return;
  }
  Mat<1, kN> h = Mat<1, kN>::Zero();
  h(0, kP + 2) = -1.0 / c;
  h(0, kV + 2) = -dt_off / c;
  h(0, kTheta + 0) = -pz * R(2, 1) / (c * c);
  h(0, kTheta + 1) = pz * R(2, 0) / (c * c);
  const double sigma = r.sigma_m > 0.0 ? r.sigma_m : config_.range_sigma_m;
  Vec<1> innovation(r.distance_m - (-pz / c));
  Vec<1> variance(sigma * sigma);
  double nis = 0.0;
  const bool ok = update<1>(s, h, innovation, variance, range_gate_, nis);
  s.counters.nis.range.add(nis, 1, ok);
  if (ok) {
    ++s.counters.range_accepted;
  } else {
    ++s.counters.range_rejected;
  }
  s.counters.last_range_nis = nis;
}

void ErrorStateEkf::fuse_deck_plane(State& s, const DeckPlaneSample& m) const {
  if (!s.initialised || !deck_sample_valid(m, config_)) {
    ++s.counters.deck_invalid;
    return;
  }
  const double dt_off = static_cast<double>(m.t_ns - s.t_ns) * 1e-9;
  const Mat3 R = s.q.rotation();
  const Mat3 j = euler_jacobian_body(R);
  const EulerZyx e = euler_from_rotation(R);
  Mat<3, kN> h = Mat<3, kN>::Zero();
  h(0, kP + 2) = -1.0;  // height = -p_z
  h(0, kV + 2) = -dt_off;
  for (int a = 0; a < 3; ++a) {
    h(1, kTheta + a) = j(0, a);
    h(2, kTheta + a) = j(1, a);
  }
  const Vec3 innovation(m.height_m + (s.p(2) + s.v(2) * dt_off), wrap_pi(m.roll_rad - e.roll_rad),
                        m.pitch_rad - e.pitch_rad);
  const Vec3 sigma = deck_sample_sigma(m, config_);
  double nis = 0.0;
  const bool ok = update<3>(s, h, innovation, sigma.cwiseProduct(sigma), deck_gate_, nis);
  s.counters.nis.deck.add(nis, 3, ok);
  if (ok) {
    ++s.counters.deck_accepted;
    s.t_last_deck_ns = m.t_ns;
  } else {
    ++s.counters.deck_rejected;
  }
  s.counters.last_deck_nis = nis;
}

NavState ErrorStateEkf::nav(const State& s) const {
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
  n.p_TB = s.p;
  n.v_T = s.v;
  n.R_TB = s.q.rotation();
  n.attitude = euler_from_rotation(n.R_TB);
  n.omega_B = s.last_gyro - s.gyro_bias;
  n.gyro_bias = s.gyro_bias;
  n.accel_bias = s.accel_bias;
  const Mat3 j = euler_jacobian_body(n.R_TB);
  for (int i = 0; i < 3; ++i) {
    n.sigma_p_m(i) = std::sqrt(s.P(kP + i, kP + i));
    n.sigma_v_m_s(i) = std::sqrt(s.P(kV + i, kV + i));
    double v = 0.0;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        v += j(i, a) * s.P(kTheta + a, kTheta + b) * j(i, b);
      }
    }
    n.sigma_att_rad(i) = std::sqrt(std::max(v, 0.0));
  }
  return n;
}

}  // namespace deckhand::est
