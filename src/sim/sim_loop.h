#pragma once
// The closed loop of issue 9: the daemon's FlightCore (estimator, flight modes, controller —
// the code dh-estimator runs) flying the simulated quadrotor through the simulated trainer
// path, seeing the renderer's images through the real vision estimator and the simulated IMU.
//
// A discrete-event loop on a simulated clock: fixed physics step, and events due at their own
// rates — IMU sample, camera exposure (rendered at the vehicle's true pose relative to the deck,
// with motion blur, delivered to the flight core after the capture-to-delivery latency), flight
// core cycle, PPM frame (StickMapper → ChannelFrame → TrainerLink) and the scenario's events.
// One thread, fixed order, integer nanoseconds: a rerun gives the same bits.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "config/daemon_config.h"
#include "flight/flight_modes.h"
#include "geometry/camera_file.h"
#include "render/renderer.h"
#include "replay/estimator_factory.h"
#include "sim/deck_motion.h"
#include "sim/gust_model.h"
#include "sim/imu_model.h"
#include "sim/imu_wire.h"
#include "sim/trainer_link.h"
#include "sim/vehicle.h"
#include "targets/target_file.h"

namespace deckhand::sim {

// What happens to the sensors during a run (the failsafe scenarios).
enum class SimEventKind : std::uint8_t {
  kOcclusionStart,  // the camera sees no target (frames still come)
  kOcclusionEnd,
  kCameraStallStart,  // no frames at all
  kCameraStallEnd,
  kImuDropoutStart,  // no IMU samples
  kImuDropoutEnd,
};

struct SimEvent {
  double t_s = 0.0;
  SimEventKind kind = SimEventKind::kOcclusionStart;
};

// Which renderer makes the loop's frames: the loop renderer (render/loop_renderer.h, the
// default: an order of magnitude cheaper) or the full one (replay's and the vision tests').
// Targets the loop renderer does not know are rendered by the full one either way.
enum class CameraPath : std::uint8_t { kLoop, kFull };

struct SimSettings {
  DaemonConfig daemon = default_daemon_config();
  CameraFile camera;
  TargetFile target;
  replay::EstimatorSettings estimator;
  VehicleParams vehicle;
  VehicleState initial;  // in the deck frame at rest
  ImuErrors imu;
  double imu_rate_hz = 200.0;
  // The device on the wire: its protocol, baud and clock come from daemon.imu (the daemon's
  // own [imu], so device and driver agree); these are the unit's own constants.
  imu::gx1::Gains gx1_gains;
  double mip_accel_range_m_s2 = 0.0;  // 0: unlimited
  double mip_gyro_range_rad_s = 0.0;
  double camera_fps = 30.0;
  double camera_latency_s = 0.05;  // capture (mid-exposure) to delivery to the flight core
  double exposure_s = 0.004;       // motion blur over the exposure
  bool camera_noise = true;
  double camera_latency_jitter_s = 0.0;  // each frame's latency: latency_s ± this (uniform)
  double exposure_gain = 1.0;            // the scene's brightness at the sensor (lighting)
  std::array<render::LightAppearance, 5> moire_lights{};  // MT-1 lights' hotspots, brightness
  CameraPath camera_path = CameraPath::kLoop;
  TrainerLinkParams trainer;
  DeckMotionParams deck;
  Vec3 wind_T = Vec3::Zero();  // mean wind (the air's velocity in T)
  GustParams gusts;            // turbulence on top of it (off by default)
  double physics_step_s = 0.001;
  double duration_s = 10.0;
  double engage_at_s = 0.0;  // arm and engage (no pilot receiver in the loop)
  double land_at_s = -1.0;   // request the landing (< 0: never)
  std::vector<SimEvent> events;
  std::uint64_t seed = 1;
  // End the run this long after the land detector disarmed (< 0: run to duration_s).
  double stop_after_landing_s = -1.0;
};

// One flight-core cycle: truth, estimate, command.
struct SimRecord {
  double t_s = 0.0;
  Vec3 p_true = Vec3::Zero();   // vehicle in the deck frame T [m]
  Vec3 p_level = Vec3::Zero();  // ... in the level frame at the deck centre (deck heading)
  EulerZyx att_true;
  Vec3 v_true = Vec3::Zero();
  Vec3 p_est = Vec3::Zero();
  EulerZyx att_est;
  std::uint8_t nav_status = 0;
  flight::FlightMode mode = flight::FlightMode::kDisarmed;
  bool command_valid = false;
  StickCommand sticks;  // what the vehicle obeyed
  bool trainer_active = false;
  double deck_heave_m = 0.0;
  EulerZyx deck_att;
  bool on_ground = false;  // the skids on the deck (the vehicle's contact model)
  est::NisCounters nis;    // the estimator's NIS counters after this cycle (cumulative)
};

struct SimCounters {
  std::uint64_t frames = 0;       // exposures rendered
  std::uint64_t poses = 0;        // with a pose
  std::uint64_t imu_samples = 0;  // delivered to the flight core
  std::uint64_t imu_bytes = 0;    // on the simulated serial line (0 for protocol "none")
  std::uint64_t core_steps = 0;
  std::uint64_t ppm_frames = 0;
  std::uint64_t touchdowns = 0;
};

struct SimResult {
  std::vector<SimRecord> records;
  SimCounters counters;
  double first_event_s = -1.0;         // the first scenario event's time (< 0: none)
  std::vector<double> event_starts_s;  // each occlusion, stall or dropout's start
  bool level_frame = false;            // the flight core flew in the level deck frame
  double touchdown_speed_m_s = 0.0;    // relative to the deck, at the first touchdown
  double touchdown_t_s = -1.0;
  Vec3 touchdown_p = Vec3::Zero();
  EulerZyx touchdown_deck_att;
  double touchdown_tilt_rad = 0.0;  // the vehicle's z axis from the deck's normal at touchdown
  double disarmed_s = -1.0;         // the land detector's DISARMED after flying (< 0: never)
  bool full_renderer = false;       // the frames came from the full renderer
  // The target's yaw symmetry: 2 for an H (a half-turn is the same H), 1 otherwise. The
  // metrics' yaw error is taken modulo 360° / this.
  int yaw_symmetry = 1;
};

// Runs one scenario to its end. Throws std::invalid_argument for settings it cannot run.
SimResult run_sim(const SimSettings& s);

// RMS of the lateral (x, y) truth error from the deck centre (level frame) over [from_s, to_s].
double lateral_rms_m(const SimResult& r, double from_s, double to_s);

}  // namespace deckhand::sim
