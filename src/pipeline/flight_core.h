#pragma once
// What dh-estimator decides each cycle, with the time passed in instead of read: the state
// estimator fed with IMU, vision, deck-plane and range samples, the flight modes, the set-point
// and the landing controller. No threads, no clock, no allocation after construction. The
// daemon's Pipeline calls it from its estimator loop; the simulator (sim/sim_loop.h) calls it on
// a simulated clock — so what flies in simulation is what flies on the vehicle.
#include <cstdint>

#include "config/daemon_config.h"
#include "control/disturbance_observer.h"
#include "control/landing_controller.h"
#include "core/log.h"
#include "estimation/deck_observer.h"
#include "estimation/state_estimator.h"
#include "flight/flight_modes.h"
#include "flight/pilot_input.h"
#include "pipeline/stages.h"

namespace deckhand::pipeline {

// Arm, engage and land when there is no pilot receiver (bench, dry run, simulation).
struct OperatorRequests {
  bool arm = false;
  bool engage = false;
  bool land = false;
};

// One cycle's outcome.
struct CoreCommand {
  bool valid = false;  // false: deckhand is not flying (the PPM sink sends its failsafe)
  Sticks sticks;
  flight::FlightMode mode = flight::FlightMode::kDisarmed;
};

class FlightCore {
 public:
  FlightCore(const DaemonConfig& config, LogChannel* log);

  // Before the first step: an IMU that never speaks counts as silent from `now_ns` on.
  void start(std::int64_t now_ns) noexcept { newest_imu_ns_ = now_ns; }

  void add_imu(const est::ImuSample& s) noexcept;
  // Fused at its capture time (delayed fusion), or held until the IMU catches up. True when it
  // carried a pose (newest_capture_ns() moved on). On a moving deck ([deck_motion] moving) the
  // pose is first re-expressed in the level deck frame; one the IMU's attitude cannot level is
  // not fused (counted in vision_unlevelled()).
  bool add_vision(const VisionMeasurement& m) noexcept;
  void add_deck_plane(const est::DeckPlaneSample& d) noexcept { state_.add_deck_plane(d); }
  void add_range(const est::RangeSample& r) noexcept { state_.add_range(r); }

  // `pilot`: the receiver's newest frame, or nullptr without a receiver (then `ops` decides).
  // `realtime_ok`: the daemon got its real-time scheduling (the modes refuse to arm without it
  // unless the config is for bench use).
  CoreCommand step(std::int64_t now_ns, const flight::PilotFrame* pilot, OperatorRequests ops,
                   bool realtime_ok) noexcept;

  const est::NavState& nav() const noexcept { return state_.nav(); }
  flight::FlightMode mode() const noexcept { return modes_.mode(); }
  const est::StateEstimator& estimator() const noexcept { return state_; }
  const flight::FlightModeMachine& modes() const noexcept { return modes_; }
  const flight::PilotInterpreter& pilot() const noexcept { return pilot_; }
  const est::DeckObserver& deck() const noexcept { return deck_; }
  // The air's horizontal acceleration of the vehicle as the accelerometer sees it [m/s², T].
  const Vec2& drag_estimate() const noexcept { return drag_.estimate_T(); }
  std::uint64_t vision_unlevelled() const noexcept { return vision_unlevelled_; }
  // LAND on a moving deck: whether the final descent has been started (a lull was predicted).
  bool final_descent() const noexcept { return final_descent_; }
  // Capture time of the newest pose behind the commands (0: none yet).
  std::int64_t newest_capture_ns() const noexcept { return newest_capture_ns_; }

  // The modes in which deckhand holds the sticks.
  static bool flying(flight::FlightMode mode) noexcept;

 private:
  control::Setpoint setpoint_for(flight::FlightMode mode, std::int64_t now_ns) noexcept;

  bool lull_ahead(std::int64_t now_ns, double height_m) const noexcept;
  bool touched_down(const est::NavState& nav, std::int64_t now_ns) noexcept;
  // The height comes from a measurement (vision within the EKF's coasting time, or the deck
  // plane within touchdown_time_s), not from the IMU alone.
  bool height_measured(const est::NavState& nav) const noexcept;

  FlightConfig flight_config_;
  DeckMotionConfig deck_config_;
  double gravity_m_s2_;
  double failsafe_velocity_sigma_m_s_;  // FAILSAFE damps the velocity while its σ is below
  // The collective this vehicle hovers at (mass and thrust as they are, not as configured): a
  // 1 s low-pass of the height loop's level-equivalent output in HOVER and DESCEND while a
  // measurement holds the height. Caps LAND's blind last decimetres and sets the land detector's
  // "pressing" line.
  double trim_collective_;
  // The accelerometer's specific force magnitude, low-passed (0.1 s): near g, the vehicle is
  // not accelerating — resting, at the thrust the land detector calls "pressing".
  double specific_force_lp_m_s2_;
  std::int64_t last_imu_lp_ns_ = 0;
  std::int64_t last_trim_ns_ = 0;
  est::StateEstimator state_;
  est::DeckObserver deck_;
  flight::FlightModeMachine modes_;
  control::LandingController controller_;
  control::DisturbanceObserver drag_;  // [control.xy] drag_feedforward
  bool drag_feedforward_ = false;
  bool view_lean_ = false;  // [control.xy] view_lean
  double view_lean_tau_s_ = 2.0;
  Vec2 lean_accel_T_ = Vec2::Zero();  // the air's force, low-passed for the lean [m/s², T]
  bool bias_in_target_axes_ = false;  // the per-axis filter keeps its accel bias in T
  flight::PilotInterpreter pilot_;
  StickCommand last_sticks_;
  bool was_flying_ = false;
  std::int64_t newest_imu_ns_ = 0;
  std::int64_t newest_capture_ns_ = 0;
  double descent_z_m_ = 0.0;  // set-point height while descending (z down, negative above)
  // The lateral set-point: walks to the target centre at flight.approach_speed_m_s, from
  // wherever the vehicle was when deckhand took over or the target came back into view, so a
  // reacquisition far off-centre is a steady approach, not a full-tilt step.
  Vec2 setpoint_xy_ = Vec2::Zero();
  std::uint64_t vision_unlevelled_ = 0;
  bool final_descent_ = false;
  std::int64_t touchdown_since_ns_ = -1;
  std::int64_t blind_since_ns_ = -1;  // LAND without a measured height since (-1: not blind)
  std::int64_t last_setpoint_ns_ = 0;
};

}  // namespace deckhand::pipeline
