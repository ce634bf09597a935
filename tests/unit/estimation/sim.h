#pragma once
// Synthetic flight for the estimator tests, benchmarks and the accuracy table: a smooth known
// trajectory (analytic derivatives), an IMU that measures it with white noise and random-walk
// biases matching an EkfConfig's noise model, vision poses with Gaussian noise of the covariance
// they report, delivered late, and an optional rangefinder. Events come out in arrival order.
// Seeded; identical on every run and architecture (libstdc++'s distributions). Test code: it
// allocates freely.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "estimation/det_math.h"
#include "estimation/ekf_config.h"
#include "estimation/samples.h"
#include "vision/pose_estimator.h"

namespace deckhand::est::sim {

struct Truth {
  std::int64_t t_ns = 0;
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
  EulerZyx e;
  Mat3 R = Mat3::Identity();
  Vec3 omega_B = Vec3::Zero();
  Vec3 gyro_bias = Vec3::Zero(), accel_bias = Vec3::Zero();
};

struct Trajectory {
  Vec3 center{0.0, 0.0, -0.6};
  Vec3 amplitude_m{0.25, 0.2, 0.1};
  Vec3 freq_rad_s{0.7, 0.9, 0.5};
  Vec3 phase_rad{0.0, 1.0, 2.0};
  double tilt_amplitude_rad = deg_to_rad(6.0);
  double tilt_freq_rad_s = 1.1;
  double yaw0_rad = 0.3;
  double yaw_amplitude_rad = 0.6;
  double yaw_freq_rad_s = 0.25;

  // Position, velocity, acceleration and attitude (with body rates) at t.
  Truth at(double t) const {
    Truth x;
    for (int i = 0; i < 3; ++i) {
      const double w = freq_rad_s(i), ph = w * t + phase_rad(i);
      x.p(i) = center(i) + amplitude_m(i) * std::sin(ph);
      x.v(i) = amplitude_m(i) * w * std::cos(ph);
      x.a(i) = -amplitude_m(i) * w * w * std::sin(ph);
    }
    const double wr = tilt_freq_rad_s, wp = 1.3 * tilt_freq_rad_s, wy = yaw_freq_rad_s;
    const double r = tilt_amplitude_rad * std::sin(wr * t);
    const double rd = tilt_amplitude_rad * wr * std::cos(wr * t);
    const double p = tilt_amplitude_rad * std::sin(wp * t + 1.0);
    const double pd = tilt_amplitude_rad * wp * std::cos(wp * t + 1.0);
    const double y = yaw0_rad + yaw_amplitude_rad * std::sin(wy * t);
    const double yd = yaw_amplitude_rad * wy * std::cos(wy * t);
    x.e = {r, p, y};
    x.R = rotation_from_euler(x.e);
    const double sr = std::sin(r), cr = std::cos(r), sp = std::sin(p), cp = std::cos(p);
    x.omega_B = Vec3(rd - yd * sp, pd * cr + yd * sr * cp, -pd * sr + yd * cr * cp);
    return x;
  }
};

struct SimConfig {
  Trajectory trajectory;
  double duration_s = 20.0;
  double imu_rate_hz = 200.0;
  double vision_rate_hz = 30.0;
  double vision_delay_s = 0.08;
  double vision_sigma_p_m = 0.005;
  double vision_sigma_att_rad = deg_to_rad(0.5);
  std::uint32_t vision_flags = kFlagAttitudeFromVision;
  double range_rate_hz = 0.0;  // 0: no rangefinder
  double range_sigma_m = 0.01;
  Vec3 gyro_bias0{0.01, -0.008, 0.005};  // [rad/s]
  Vec3 accel_bias0{0.08, -0.06, 0.1};    // [m/s²]
  // A target that moves on its own (a heaving deck), unseen by the IMU: the relative position
  // the camera measures (and the truth) is the vehicle's minus deck_amplitude_m·sin(ω t).
  Vec3 deck_amplitude_m = Vec3::Zero();
  double deck_freq_rad_s = 0.75;
  std::uint64_t seed = 1;

  Vec3 deck_at(double t) const { return deck_amplitude_m * std::sin(deck_freq_rad_s * t); }
  Vec3 deck_velocity_at(double t) const {
    return deck_amplitude_m * (deck_freq_rad_s * std::cos(deck_freq_rad_s * t));
  }
};

struct Event {
  enum class Kind { kImu, kVision, kRange } kind = Kind::kImu;
  std::int64_t arrival_ns = 0;
  ImuSample imu;
  VisionMeasurement vision;
  RangeSample range;
  Truth truth;  // at the sample / capture time
};

constexpr std::int64_t kStartNs = 1'000'000'000;

inline std::int64_t to_ns(double t_s) {
  return kStartNs + static_cast<std::int64_t>(std::llround(t_s * 1e9));
}

// The whole run, in arrival order (ties: IMU first). `noise` is the filter's noise model.
inline std::vector<Event> simulate(const SimConfig& c, const EkfConfig& noise) {
  std::mt19937_64 rng(c.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto gauss3 = [&] { return Vec3(n01(rng), n01(rng), n01(rng)); };
  std::vector<Event> out;
  const double dt = 1.0 / c.imu_rate_hz;
  const Vec3 g_T(0.0, 0.0, noise.gravity_m_s2);
  Vec3 bg = c.gyro_bias0, ba = c.accel_bias0;
  const auto n_imu = static_cast<std::int64_t>(c.duration_s * c.imu_rate_hz);
  for (std::int64_t k = 0; k <= n_imu; ++k) {
    const double t = static_cast<double>(k) * dt;
    Truth x = c.trajectory.at(t);
    x.t_ns = to_ns(t);
    const Vec3 a_inertial = x.a;  // what the accelerometer feels
    x.p -= c.deck_at(t);
    x.v -= c.deck_velocity_at(t);
    if (k > 0) {
      bg += gauss3() * (noise.gyro_bias_walk_rad_s2_rthz * std::sqrt(dt));
      ba += gauss3() * (noise.accel_bias_walk_m_s3_rthz * std::sqrt(dt));
    }
    x.gyro_bias = bg;
    x.accel_bias = ba;
    Event e;
    e.kind = Event::Kind::kImu;
    e.arrival_ns = x.t_ns;
    e.truth = x;
    e.imu.t_ns = x.t_ns;
    e.imu.gyro_rad_s = x.omega_B + bg + gauss3() * (noise.gyro_noise_rad_s_rthz / std::sqrt(dt));
    e.imu.accel_m_s2 = mat_t_vec(x.R, a_inertial - g_T) + ba +
                       gauss3() * (noise.accel_noise_m_s2_rthz / std::sqrt(dt));
    out.push_back(e);
  }
  // Vision captures start off the IMU grid so the sub-step offset is exercised.
  const double tv0 = 0.0137;
  const auto n_vis = static_cast<std::int64_t>((c.duration_s - tv0) * c.vision_rate_hz);
  for (std::int64_t k = 0; k < n_vis; ++k) {
    const double t = tv0 + static_cast<double>(k) / c.vision_rate_hz;
    Truth x = c.trajectory.at(t);
    x.t_ns = to_ns(t);
    x.p -= c.deck_at(t);
    x.v -= c.deck_velocity_at(t);
    Event e;
    e.kind = Event::Kind::kVision;
    e.truth = x;
    e.arrival_ns = x.t_ns + static_cast<std::int64_t>(std::llround(c.vision_delay_s * 1e9));
    VisionMeasurement& m = e.vision;
    m.t_capture_ns = x.t_ns;
    m.frame = static_cast<std::uint64_t>(k);
    m.status = VisionStatus::kOk;
    m.flags = c.vision_flags;
    m.target_from_body.p = x.p + gauss3() * c.vision_sigma_p_m;
    const Vec3 da = gauss3() * c.vision_sigma_att_rad;
    const EulerZyx em{x.e.roll_rad + da(0), x.e.pitch_rad + da(1), x.e.yaw_rad + da(2)};
    m.target_from_body.R = rotation_from_euler(em);
    m.covariance.setZero();
    for (int i = 0; i < 3; ++i) {
      m.covariance(i, i) = c.vision_sigma_p_m * c.vision_sigma_p_m;
      m.covariance(i + 3, i + 3) = c.vision_sigma_att_rad * c.vision_sigma_att_rad;
    }
    out.push_back(e);
  }
  if (c.range_rate_hz > 0.0) {
    const auto n_rng = static_cast<std::int64_t>(c.duration_s * c.range_rate_hz);
    for (std::int64_t k = 0; k < n_rng; ++k) {
      const double t = 0.0051 + static_cast<double>(k) / c.range_rate_hz;
      Truth x = c.trajectory.at(t);
      x.t_ns = to_ns(t);
      Event e;
      e.kind = Event::Kind::kRange;
      e.truth = x;
      e.arrival_ns = x.t_ns + 2'000'000;  // CAN is fast: 2 ms
      e.range.t_ns = x.t_ns;
      e.range.distance_m = -x.p(2) / x.R(2, 2) + n01(rng) * c.range_sigma_m;
      e.range.sigma_m = c.range_sigma_m;
      out.push_back(e);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Event& a, const Event& b) {
    return a.arrival_ns < b.arrival_ns ||
           (a.arrival_ns == b.arrival_ns && a.kind == Event::Kind::kImu &&
            b.kind != Event::Kind::kImu);
  });
  return out;
}

// Body-frame attitude error δθ with R_true = R_est · Exp(δθ).
inline Vec3 attitude_error(const Mat3& R_est, const Mat3& R_true) {
  return Quat::from_rotation(mat_mul(Mat3(R_est.transpose()), R_true)).rotation_vector();
}

}  // namespace deckhand::est::sim
