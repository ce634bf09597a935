#pragma once
// The [dispersion] table of a scenario file (issue 20): what changes from one landing of a
// campaign to the next, and by how much. Each run draws its own values from the run's seed
// alone (campaign.h derives it from the campaign seed and the run index), so run k of a
// campaign is the same flight whatever the number of jobs.
//
// Conventions in the file: `*_pm` keys are uniform half-widths (value ± pm), relative when they
// have no unit (a fraction: 0.05 is ±5 %); `*_sigma_*` keys are 1σ of a normal draw; ranges are
// [lo, hi]. Zero (the default) leaves that quantity as the scenario states it.
//
// Free functions and value types; reentrant.
#include <array>
#include <cstdint>
#include <string>

#include "config/toml_reader.h"
#include "geometry/pose.h"
#include "sim/sim_loop.h"

namespace deckhand::sim {

struct Dispersion {
  // Release state, around [initial].
  Vec3 position_pm_m = Vec3::Zero();
  Vec3 velocity_sigma_m_s = Vec3::Zero();
  double yaw_pm_deg = 0.0;
  double tilt_sigma_deg = 0.0;  // roll and pitch at release
  // Air: a mean wind (speed uniform in the range, direction ± around wind_direction_deg, added
  // to the scenario's wind_m_s) and Dryden gusts at that wind (gust_model.h), σ scaled by
  // gust_intensity (0: none; 1: the standard's low-altitude σ) at gust_height_m (0: the
  // release height).
  std::array<double, 2> wind_speed_m_s{0.0, 0.0};
  double wind_direction_deg = 0.0;
  double wind_direction_pm_deg = 180.0;
  double gust_intensity = 0.0;
  double gust_height_m = 0.0;
  // IMU: turn-on biases, the noise densities (relative), the device's own attitude offset.
  double gyro_bias_sigma_deg_s = 0.0;
  double accel_bias_sigma_m_s2 = 0.0;
  double imu_noise_pm = 0.0;
  double ahrs_tilt_bias_sigma_deg = 0.0;
  // Camera: mean latency per run, its jitter per frame, exposure time (relative: the blur),
  // the scene's brightness at the sensor (relative: lighting and exposure together).
  double latency_pm_s = 0.0;
  double latency_jitter_s = 0.0;
  double exposure_pm = 0.0;
  double lighting_pm = 0.0;
  // MT-1 lights (issue 4's realistic lights): hotspot offset within this radius, brightness ±.
  double light_hotspot_m = 0.0;
  double light_brightness_pm = 0.0;
  // Deck: each component's amplitude and frequency (relative), phases uniform over the cycle.
  double heave_amplitude_pm = 0.0;
  double roll_amplitude_pm = 0.0;
  double pitch_amplitude_pm = 0.0;
  double deck_frequency_pm = 0.0;
  bool deck_random_phase = false;
  // Vehicle: mass and the rotors' thrust (relative); the daemon is not told.
  double mass_pm = 0.0;
  double thrust_pm = 0.0;
};

// Reads [dispersion] (every key optional; unknown keys and values out of range are errors
// naming file, line and key). `release_height_m` is the default gust height.
Dispersion read_dispersion(TableReader& t);

// What a run drew (the campaign CSV's columns), beside the settings it produced.
struct DispersionDraw {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_m_s = Vec3::Zero();
  double yaw_deg = 0.0;
  double wind_speed_m_s = 0.0, wind_direction_deg = 0.0;
  double gust_sigma_u_m_s = 0.0;
  Vec3 gyro_bias_deg_s = Vec3::Zero();
  Vec3 accel_bias_m_s2 = Vec3::Zero();
  double latency_s = 0.0, exposure_s = 0.0, lighting_gain = 1.0;
  double deck_heave_amplitude_m = 0.0, deck_roll_amplitude_deg = 0.0,
         deck_pitch_amplitude_deg = 0.0;
  double mass_kg = 0.0, max_thrust_n = 0.0;
};

// `base` with run `seed`'s draws applied; everything random inside the run (IMU noise, camera
// noise, gusts, jitter) is seeded from `seed` too.
SimSettings disperse(const SimSettings& base, const Dispersion& d, std::uint64_t seed,
                     DispersionDraw* draw = nullptr);

}  // namespace deckhand::sim
