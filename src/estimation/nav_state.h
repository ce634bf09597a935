#pragma once
// What the estimator publishes at IMU rate (control, flight modes, telemetry read it), and the
// counters that make its decisions visible. Value types; reentrant. NavState is copied through
// a Mailbox from the estimator thread to its readers.
#include <cstdint>
#include <limits>

#include "estimation/nis.h"
#include "geometry/pose.h"

namespace deckhand::est {

enum class NavStatus : std::uint8_t {
  kUninitialised,  // no good vision pose yet (or no IMU): nothing is known
  kTracking,       // vision accepted within coasting_after_s
  kCoasting,       // IMU-only prediction since the last accepted vision
};

const char* to_string(NavStatus s) noexcept;

// Decisions taken by a filter while fusing. They are part of the filter state, so a late
// measurement that makes the filter replay its recent past recounts exactly as if it had
// arrived on time (nothing is counted twice).
struct FusionCounters {
  std::uint32_t imu_steps = 0;
  std::uint32_t vision_accepted = 0;
  std::uint32_t vision_rejected = 0;         // position innovation outside the chi-square gate
  std::uint32_t vision_waiting_for_imu = 0;  // a pose before enough IMU data to initialise
  std::uint32_t yaw_accepted = 0;
  std::uint32_t yaw_rejected = 0;
  std::uint32_t yaw_branch_flips = 0;  // an H yaw taken modulo 180° onto the filter's branch
  std::uint32_t tilt_accepted = 0;
  std::uint32_t tilt_rejected = 0;
  std::uint32_t range_accepted = 0;
  std::uint32_t range_rejected = 0;  // outside the gate
  std::uint32_t range_invalid = 0;   // out of limits, too tilted, or before initialisation
  std::uint32_t deck_accepted = 0;   // range-camera deck planes
  std::uint32_t deck_rejected = 0;   // outside the gate
  std::uint32_t deck_invalid = 0;    // non-finite, beyond the limits, or before initialisation
  std::uint32_t initialisations = 0;
  std::uint32_t resets_after_loss = 0;
  std::uint32_t resets_after_rejections = 0;
  std::uint32_t consecutive_rejections = 0;  // current run of gated vision positions
  double last_vision_nis = 0.0;              // NIS of the last vision position innovation
  double last_range_nis = 0.0;
  double last_deck_nis = 0.0;
  NisCounters nis;  // every update's NIS, per kind (estimation/nis.h)
};

struct NavState {
  std::int64_t t_ns = 0;  // time of the newest IMU sample fused
  NavStatus status = NavStatus::kUninitialised;
  Vec3 p_TB = Vec3::Zero();  // [m], target frame
  Vec3 v_T = Vec3::Zero();   // [m/s], target frame
  Mat3 R_TB = Mat3::Identity();
  EulerZyx attitude;               // of R_TB
  Vec3 omega_B = Vec3::Zero();     // bias-corrected body rate [rad/s]
  Vec3 gyro_bias = Vec3::Zero();   // [rad/s], body
  Vec3 accel_bias = Vec3::Zero();  // [m/s²], body (error-state) or target axes (per-axis)
  Vec3 sigma_p_m = Vec3::Zero();
  Vec3 sigma_v_m_s = Vec3::Zero();
  Vec3 sigma_att_rad = Vec3::Zero();  // roll, pitch, yaw (approximately, small tilt)
  std::int64_t t_last_vision_ns = 0;  // capture time of the last accepted vision position
  std::int64_t t_last_deck_ns = -1;   // ... of the last accepted range-camera deck plane (-1: none)
  FusionCounters counters;

  bool valid() const noexcept { return status != NavStatus::kUninitialised; }
  // Seconds since the last accepted deck plane (infinite when there has been none).
  double since_deck_s() const noexcept {
    return valid() && t_last_deck_ns >= 0 ? static_cast<double>(t_ns - t_last_deck_ns) * 1e-9
                                          : std::numeric_limits<double>::infinity();
  }
  // Seconds since the last accepted vision position (0 before initialisation).
  double since_vision_s() const noexcept {
    return valid() ? static_cast<double>(t_ns - t_last_vision_ns) * 1e-9 : 0.0;
  }
};

}  // namespace deckhand::est
