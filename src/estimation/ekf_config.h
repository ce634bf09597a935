#pragma once
// [ekf] section: the state estimator's parameters. SI units in the struct; the config file
// uses the units in the key names (degrees where a person reads them).
//
// The reader is inline so that deckhand_config (which reads every section of the daemon file)
// needs no link dependency on this library, which itself depends on deckhand_config.
// Value type; reentrant.
#include <cstdint>
#include <string>

#include "config/toml_reader.h"
#include "geometry/pose.h"

namespace deckhand {

enum class FilterKind : std::uint8_t {
  kErrorState,  // 15-state error-state EKF (position, velocity, attitude, gyro and accel bias)
  kPerAxis,     // Lin et al.'s 12-state baseline: position, velocity, acceleration, bias per axis
};

struct EkfConfig {
  FilterKind filter = FilterKind::kErrorState;

  // Sizing of the delayed-fusion buffer: measurements up to history_s late are fused at their
  // capture time (vision arrives 50–100 ms late).
  double imu_rate_hz = 200.0;
  double history_s = 0.25;

  // IMU noise model (continuous-time densities).
  double gyro_noise_rad_s_rthz = 0.003;
  double accel_noise_m_s2_rthz = 0.03;
  double gyro_bias_walk_rad_s2_rthz = 5e-5;
  double accel_bias_walk_m_s3_rthz = 5e-4;
  double gravity_m_s2 = 9.80665;
  // The target's own acceleration, as a white-noise density the relative velocity walks with
  // (0 for a still target; a heaving, rolling deck moves under the vehicle, which the IMU does
  // not see: without it the filter trusts its prediction over the camera and gates the deck out).
  double target_accel_noise_m_s2_rthz = 0.0;
  // The target's own velocity (a deck's heave and sway: zero-mean) as the filter carries it
  // (error_state only): learnt from the corrections vision makes to the relative velocity and
  // predicted to decay with this time constant, so that coasting the relative velocity gives
  // back what the deck had instead of keeping it. 0 = off (the target's velocity at the moment
  // of loss stays in the relative velocity, and the coasting height drifts by how much it has
  // changed since).
  double target_velocity_tau_s = 0.0;

  // Initial uncertainty.
  double init_velocity_sigma_m_s = 0.3;
  double init_tilt_sigma_rad = deg_to_rad(5.0);  // roll/pitch taken from gravity
  double init_gyro_bias_sigma_rad_s = deg_to_rad(1.0);
  double init_accel_bias_sigma_m_s2 = 0.3;
  double gravity_window_s = 0.5;  // accelerometer averaging for the initial tilt

  // Vision: the estimator's own 1σ, floored and scaled. The floors are per kind of estimator
  // (VisionSource). The H's (and any other's): its PnP couples position and tilt errors, which
  // the filter fuses as independent updates, so its σ is floored at 2 mm / 0.2° — with 0.1 mm
  // and 0.02° hover-h diverged (tilt NIS 4, 71 of 89 positions gated). The moiré's phases
  // measure position and tilt directly, each to its σ (calibrated per axis and altitude band,
  // test_moire_integrity); floored at 2 mm / 0.2° like the H, hover-moire's NIS read 0.32 / 0.08 /
  // 0.17 (position / yaw / tilt, bands around 3 / 1 / 2): the filter weighed its best sensor as
  // a poor one and held the hover to 0.51 cm where its own floors let it hold 0.14 cm.
  double vision_position_sigma_min_m = 0.002;
  double vision_attitude_sigma_min_rad = deg_to_rad(0.2);
  double moire_position_sigma_min_m = 0.0001;
  double moire_attitude_sigma_min_rad = deg_to_rad(0.02);
  double vision_noise_scale = 1.0;
  double vision_gate_probability = 0.999;
  double yaw_branch_max_sigma_rad = deg_to_rad(30.0);

  // Range along the body z axis.
  double range_sigma_m = 0.02;
  double range_min_m = 0.05;
  double range_max_m = 10.0;
  double range_max_tilt_rad = deg_to_rad(45.0);
  double range_gate_probability = 0.999;

  // Deck plane from the range camera: its own 1σ, floored (a plane through thousands of points
  // reports hundredths of a degree; the deck's flatness and the extrinsic are not that good).
  double deck_sigma_min_m = 0.003;
  double deck_tilt_sigma_min_rad = deg_to_rad(0.3);
  double deck_max_tilt_rad = deg_to_rad(40.0);
  double deck_gate_probability = 0.999;

  // Loss handling.
  double coasting_after_s = 0.2;    // no accepted vision for this long → status "coasting"
  double reset_after_loss_s = 1.0;  // reacquisition after this long → re-initialise position
  int reset_after_rejections = 10;  // consecutive gated vision positions → re-initialise

  // Sanity limits: samples outside them are rejected and counted.
  double max_gyro_rad_s = 35.0;
  double max_accel_m_s2 = 160.0;
  double max_imu_gap_s = 0.1;

  // Per-axis baseline (Lin et al.).
  double baseline_jerk_m_s3_rthz = 1.0;
  double baseline_accel_bias_walk_m_s3_rthz = 0.05;  // absorbs the body bias turning with yaw
  double baseline_tilt_gain_per_s = 0.5;  // complementary filter: gravity pulls roll/pitch
  double baseline_yaw_gain_per_s = 2.0;   // ... vision pulls yaw

  std::size_t history_slots() const {
    return static_cast<std::size_t>(imu_rate_hz * history_s) + 2;
  }
};

inline const char* to_string(FilterKind k) noexcept {
  return k == FilterKind::kPerAxis ? "per_axis" : "error_state";
}

// Reads [ekf]; every key optional. Throws ConfigError naming file, line and key.
inline EkfConfig read_ekf_config(TableReader& t) {
  EkfConfig c;
  c.filter = t.choice_or("filter", "error_state", {"error_state", "per_axis"}) == "per_axis"
                 ? FilterKind::kPerAxis
                 : FilterKind::kErrorState;
  c.imu_rate_hz = t.number_or("imu_rate_hz", c.imu_rate_hz, 10.0, 2000.0);
  c.history_s = t.number_or("history_s", c.history_s, 0.0, 1.0);
  c.gyro_noise_rad_s_rthz =
      t.number_or("gyro_noise_rad_s_rthz", c.gyro_noise_rad_s_rthz, 1e-6, 1.0);
  c.accel_noise_m_s2_rthz =
      t.number_or("accel_noise_m_s2_rthz", c.accel_noise_m_s2_rthz, 1e-6, 10.0);
  c.gyro_bias_walk_rad_s2_rthz =
      t.number_or("gyro_bias_walk_rad_s2_rthz", c.gyro_bias_walk_rad_s2_rthz, 0.0, 1.0);
  c.accel_bias_walk_m_s3_rthz =
      t.number_or("accel_bias_walk_m_s3_rthz", c.accel_bias_walk_m_s3_rthz, 0.0, 10.0);
  c.gravity_m_s2 = t.number_or("gravity_m_s2", c.gravity_m_s2, 9.7, 9.9);
  c.target_accel_noise_m_s2_rthz =
      t.number_or("target_accel_noise_m_s2_rthz", c.target_accel_noise_m_s2_rthz, 0.0, 10.0);
  c.target_velocity_tau_s =
      t.number_or("target_velocity_tau_s", c.target_velocity_tau_s, 0.0, 60.0);
  c.init_velocity_sigma_m_s =
      t.number_or("init_velocity_sigma_m_s", c.init_velocity_sigma_m_s, 1e-3, 10.0);
  c.init_tilt_sigma_rad =
      deg_to_rad(t.number_or("init_tilt_sigma_deg", rad_to_deg(c.init_tilt_sigma_rad), 0.01, 45));
  c.init_gyro_bias_sigma_rad_s = deg_to_rad(t.number_or(
      "init_gyro_bias_sigma_deg_s", rad_to_deg(c.init_gyro_bias_sigma_rad_s), 1e-4, 30.0));
  c.init_accel_bias_sigma_m_s2 =
      t.number_or("init_accel_bias_sigma_m_s2", c.init_accel_bias_sigma_m_s2, 1e-4, 5.0);
  c.gravity_window_s = t.number_or("gravity_window_s", c.gravity_window_s, 0.01, 10.0);
  c.vision_position_sigma_min_m =
      t.number_or("vision_position_sigma_min_m", c.vision_position_sigma_min_m, 1e-5, 1.0);
  c.vision_attitude_sigma_min_rad = deg_to_rad(t.number_or(
      "vision_attitude_sigma_min_deg", rad_to_deg(c.vision_attitude_sigma_min_rad), 1e-3, 30.0));
  c.moire_position_sigma_min_m =
      t.number_or("moire_position_sigma_min_m", c.moire_position_sigma_min_m, 1e-6, 1.0);
  c.moire_attitude_sigma_min_rad = deg_to_rad(t.number_or(
      "moire_attitude_sigma_min_deg", rad_to_deg(c.moire_attitude_sigma_min_rad), 1e-4, 30.0));
  c.vision_noise_scale = t.number_or("vision_noise_scale", c.vision_noise_scale, 0.1, 100.0);
  c.vision_gate_probability =
      t.number_or("vision_gate_probability", c.vision_gate_probability, 0.5, 0.999999);
  c.yaw_branch_max_sigma_rad = deg_to_rad(
      t.number_or("yaw_branch_max_sigma_deg", rad_to_deg(c.yaw_branch_max_sigma_rad), 1.0, 90.0));
  c.range_sigma_m = t.number_or("range_sigma_m", c.range_sigma_m, 1e-4, 1.0);
  c.range_min_m = t.number_or("range_min_m", c.range_min_m, 0.0, 100.0);
  c.range_max_m = t.number_or("range_max_m", c.range_max_m, 0.01, 100.0);
  if (c.target_velocity_tau_s > 0.0 && c.filter == FilterKind::kPerAxis) {
    t.fail("target_velocity_tau_s", "needs filter = \"error_state\" (per_axis does not carry it)");
  }
  if (c.range_max_m <= c.range_min_m) {
    t.fail("range_max_m", "must be greater than range_min_m");
  }
  c.range_max_tilt_rad =
      deg_to_rad(t.number_or("range_max_tilt_deg", rad_to_deg(c.range_max_tilt_rad), 1.0, 80.0));
  c.range_gate_probability =
      t.number_or("range_gate_probability", c.range_gate_probability, 0.5, 0.999999);
  c.deck_sigma_min_m = t.number_or("deck_sigma_min_m", c.deck_sigma_min_m, 1e-5, 1.0);
  c.deck_tilt_sigma_min_rad = deg_to_rad(
      t.number_or("deck_tilt_sigma_min_deg", rad_to_deg(c.deck_tilt_sigma_min_rad), 1e-3, 30.0));
  c.deck_max_tilt_rad =
      deg_to_rad(t.number_or("deck_max_tilt_deg", rad_to_deg(c.deck_max_tilt_rad), 1.0, 80.0));
  c.deck_gate_probability =
      t.number_or("deck_gate_probability", c.deck_gate_probability, 0.5, 0.999999);
  c.coasting_after_s = t.number_or("coasting_after_s", c.coasting_after_s, 0.0, 10.0);
  c.reset_after_loss_s = t.number_or("reset_after_loss_s", c.reset_after_loss_s, 0.05, 60.0);
  c.reset_after_rejections =
      static_cast<int>(t.integer_or("reset_after_rejections", c.reset_after_rejections, 1, 1000));
  c.max_gyro_rad_s =
      deg_to_rad(t.number_or("max_gyro_deg_s", rad_to_deg(c.max_gyro_rad_s), 10.0, 10000.0));
  c.max_accel_m_s2 = t.number_or("max_accel_m_s2", c.max_accel_m_s2, 10.0, 2000.0);
  c.max_imu_gap_s = t.number_or("max_imu_gap_s", c.max_imu_gap_s, 0.001, 10.0);
  c.baseline_jerk_m_s3_rthz =
      t.number_or("baseline_jerk_m_s3_rthz", c.baseline_jerk_m_s3_rthz, 1e-3, 100.0);
  c.baseline_accel_bias_walk_m_s3_rthz = t.number_or(
      "baseline_accel_bias_walk_m_s3_rthz", c.baseline_accel_bias_walk_m_s3_rthz, 0.0, 10.0);
  c.baseline_tilt_gain_per_s =
      t.number_or("baseline_tilt_gain_per_s", c.baseline_tilt_gain_per_s, 0.0, 100.0);
  c.baseline_yaw_gain_per_s =
      t.number_or("baseline_yaw_gain_per_s", c.baseline_yaw_gain_per_s, 0.0, 100.0);
  t.finish();
  return c;
}

}  // namespace deckhand
