#pragma once
// The flight-mode state machine, as an explicit transition table (kTransitions in
// flight_modes.cpp, one row per allowed transition, each with its reason):
//
//   DISARMED ─arm→ STANDBY ─engage→ ACQUIRE ─locked→ HOVER ─land→ DESCEND ─low→ LAND ─touch→
//   DISARMED;   DESCEND ─H lost near the deck, deck plane fresh→ LAND;
//   HOVER/DESCEND ─lost→ TARGET_LOST ─coast timeout→ FAILSAFE (hold, climb) or
//   STANDBY (hand back);  TARGET_LOST/FAILSAFE ─locked→ HOVER;  any engaged mode ─pilot
//   override or engage released→ STANDBY;  any armed mode ─disarm→ DISARMED.
//
// Each step turns the inputs and the estimate into events, in priority order (disarm, then
// pilot override, ...); the first event with a row for the current mode fires. Pilot override
// therefore always wins over everything but disarming. Arming is refused (and the refusal
// recorded, logged and counted) without real-time scheduling unless bench mode is on.
// Every transition is logged through the LogChannel with its reason and kept as a value.
//
// Thread-bound to the estimator+control thread; no allocation.
#include <array>
#include <cstdint>

#include "core/log.h"
#include "estimation/nav_state.h"
#include "flight/flight_config.h"

namespace deckhand::flight {

enum class FlightMode : std::uint8_t {
  kDisarmed,
  kStandby,  // armed, the pilot flies, deckhand estimates
  kAcquire,  // engaged, the pilot still flies, deckhand waits for a confident fix
  kHover,    // deckhand flies: to and over the hover point
  kDescend,
  kLand,        // final descent below the vision envelope, on the estimator (and range)
  kTargetLost,  // coasting on the estimator, set-point held
  kFailsafe,    // hold or climb, level, looking for the target
};
inline constexpr int kFlightModeCount = 8;

enum class FlightEvent : std::uint8_t {
  kDisarmRequest,
  kPilotOverride,
  kEngageReleased,
  kArmRequest,
  kEngageRequest,
  kTargetLocked,
  kTargetLost,
  kCoastTimeoutHold,   // coast time over, failsafe = hold or climb
  kCoastTimeoutPilot,  // coast time over, failsafe = pilot
  kAcquireTimeout,
  kFailsafeTimeout,
  kLandRequest,
  kLandHeightReached,
  kTouchdown,
  kDeckTakeover,  // vision lost close to the deck while the range camera's plane is fresh
  kImuLost,       // no IMU sample for imu_lost_after_s: no attitude, no rates, no prediction
  kLandTimeout,   // LAND for land_max_s without touching down: the pilot gets it back
};
inline constexpr int kFlightEventCount = 17;

const char* to_string(FlightMode m) noexcept;
const char* to_string(FlightEvent e) noexcept;

struct FlightInputs {
  std::int64_t t_ns = 0;
  bool arm_request = false;     // pilot's arm switch (acts on its rising edge)
  bool disarm_request = false;  // pilot's disarm / kill
  bool engage_request = false;  // pilot's "deckhand" switch: on-edge engages, off hands back
  bool land_request = false;    // pilot's or ground station's land command (level)
  bool pilot_override = false;  // sticks moved beyond the dead band while engaged
  bool realtime_ok = false;     // realtime_report(): memory locked and every thread SCHED_FIFO
  bool touchdown = false;       // on the ground (Autopilot derives it)
  std::int64_t imu_age_ns = 0;  // now − the newest IMU sample (the pipeline's figure)
};

struct TransitionRecord {
  std::int64_t t_ns = 0;
  FlightMode from = FlightMode::kDisarmed;
  FlightMode to = FlightMode::kDisarmed;
  FlightEvent event = FlightEvent::kDisarmRequest;
  const char* reason = "";  // static text
};

struct Transition {
  FlightMode from;
  FlightEvent event;
  FlightMode to;
  const char* reason;
};

// The table, for documentation and the table test.
const Transition* transition_table(std::size_t& count) noexcept;

class FlightModeMachine {
 public:
  FlightModeMachine(const FlightConfig& config, bool bench_mode, LogChannel* log = nullptr,
                    FlightMode initial = FlightMode::kDisarmed);

  // Derives this step's events and fires the first one the table allows. Returns true on a
  // transition.
  bool step(const FlightInputs& in, const est::NavState& nav);
  // Fires one event through the table (no derivation): true on a transition.
  bool apply(FlightEvent e, std::int64_t t_ns);

  FlightMode mode() const noexcept { return mode_; }
  std::int64_t mode_since_ns() const noexcept { return since_ns_; }
  const TransitionRecord& last_transition() const noexcept { return last_; }
  std::uint64_t transitions() const noexcept { return transitions_; }
  std::uint64_t arm_refusals() const noexcept { return arm_refusals_; }
  // Events derived by the last step(), as a bit set indexed by FlightEvent.
  std::uint32_t last_events() const noexcept { return events_; }
  // Recent transitions, oldest first (up to kHistory).
  static constexpr std::size_t kHistory = 16;
  std::size_t history_size() const noexcept;
  const TransitionRecord& history(std::size_t i) const noexcept;

 private:
  std::uint32_t derive(const FlightInputs& in, const est::NavState& nav);
  void enter(FlightMode to, FlightEvent e, const char* reason, std::int64_t t_ns);

  FlightConfig config_;
  bool bench_mode_;
  LogChannel* log_;
  FlightMode mode_;
  std::int64_t since_ns_ = 0;
  std::int64_t tracking_since_ns_ = -1;
  bool prev_arm_ = false;
  bool prev_engage_ = false;
  TransitionRecord last_;
  std::uint64_t transitions_ = 0;
  std::uint64_t arm_refusals_ = 0;
  std::uint32_t events_ = 0;
  std::array<TransitionRecord, kHistory> history_{};
  std::size_t history_next_ = 0;
};

}  // namespace deckhand::flight
