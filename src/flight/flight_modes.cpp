#include "flight/flight_modes.h"

#include <algorithm>

namespace deckhand::flight {

namespace {

using M = FlightMode;
using E = FlightEvent;

// One row per allowed transition. Not listed = the event does nothing in that mode.
constexpr Transition kTransitions[] = {
    {M::kStandby, E::kDisarmRequest, M::kDisarmed, "disarm requested"},
    {M::kAcquire, E::kDisarmRequest, M::kDisarmed, "disarm requested"},
    {M::kHover, E::kDisarmRequest, M::kDisarmed, "disarm requested"},
    {M::kDescend, E::kDisarmRequest, M::kDisarmed, "disarm requested"},
    {M::kLand, E::kDisarmRequest, M::kDisarmed, "disarm requested"},
    {M::kTargetLost, E::kDisarmRequest, M::kDisarmed, "disarm requested"},
    {M::kFailsafe, E::kDisarmRequest, M::kDisarmed, "disarm requested"},

    {M::kAcquire, E::kPilotOverride, M::kStandby, "pilot override (sticks moved)"},
    {M::kHover, E::kPilotOverride, M::kStandby, "pilot override (sticks moved)"},
    {M::kDescend, E::kPilotOverride, M::kStandby, "pilot override (sticks moved)"},
    {M::kLand, E::kPilotOverride, M::kStandby, "pilot override (sticks moved)"},
    {M::kTargetLost, E::kPilotOverride, M::kStandby, "pilot override (sticks moved)"},
    {M::kFailsafe, E::kPilotOverride, M::kStandby, "pilot override (sticks moved)"},

    {M::kAcquire, E::kEngageReleased, M::kStandby, "engage switch released"},
    {M::kHover, E::kEngageReleased, M::kStandby, "engage switch released"},
    {M::kDescend, E::kEngageReleased, M::kStandby, "engage switch released"},
    {M::kLand, E::kEngageReleased, M::kStandby, "engage switch released"},
    {M::kTargetLost, E::kEngageReleased, M::kStandby, "engage switch released"},
    {M::kFailsafe, E::kEngageReleased, M::kStandby, "engage switch released"},

    {M::kDisarmed, E::kArmRequest, M::kStandby, "armed"},
    {M::kStandby, E::kEngageRequest, M::kAcquire, "engage requested"},
    {M::kAcquire, E::kTargetLocked, M::kHover, "target locked"},
    {M::kAcquire, E::kAcquireTimeout, M::kStandby, "no target within the acquire timeout"},
    {M::kHover, E::kLandRequest, M::kDescend, "land requested"},
    {M::kHover, E::kTargetLost, M::kTargetLost, "vision lost"},
    {M::kDescend, E::kTargetLost, M::kTargetLost, "vision lost"},
    {M::kDescend, E::kLandHeightReached, M::kLand, "land height reached"},
    {M::kDescend, E::kDeckTakeover, M::kLand,
     "marker lost near the deck: landing on the range camera's deck plane"},
    {M::kLand, E::kTouchdown, M::kDisarmed, "touchdown"},
    // A final descent that does not end is flown on an estimate that no longer knows where the
    // deck is (blind, on a deck that moves): bounded, then the pilot has it.
    {M::kLand, E::kLandTimeout, M::kStandby, "land time over: pilot has control"},
    {M::kTargetLost, E::kTargetLocked, M::kHover, "target reacquired"},
    {M::kTargetLost, E::kCoastTimeoutHold, M::kFailsafe, "coast time over: failsafe"},
    {M::kTargetLost, E::kCoastTimeoutPilot, M::kStandby, "coast time over: pilot has control"},
    {M::kFailsafe, E::kTargetLocked, M::kHover, "target reacquired"},
    {M::kFailsafe, E::kFailsafeTimeout, M::kStandby, "failsafe time over: pilot has control"},

    // Without the IMU the estimate has neither attitude nor prediction: no automatic action is
    // safe, so the pilot gets the vehicle back at once (the PPM failsafe policy applies).
    {M::kAcquire, E::kImuLost, M::kStandby, "IMU lost: pilot has control"},
    {M::kHover, E::kImuLost, M::kStandby, "IMU lost: pilot has control"},
    {M::kDescend, E::kImuLost, M::kStandby, "IMU lost: pilot has control"},
    {M::kLand, E::kImuLost, M::kStandby, "IMU lost: pilot has control"},
    {M::kTargetLost, E::kImuLost, M::kStandby, "IMU lost: pilot has control"},
    {M::kFailsafe, E::kImuLost, M::kStandby, "IMU lost: pilot has control"},
};

constexpr std::uint32_t bit(E e) {
  return 1u << static_cast<unsigned>(e);
}

// Priority order in which the events of one step are tried.
constexpr E kPriority[] = {
    E::kDisarmRequest,  E::kPilotOverride,   E::kEngageReleased,    E::kImuLost,
    E::kArmRequest,     E::kEngageRequest,   E::kTouchdown,         E::kDeckTakeover,
    E::kTargetLost,     E::kTargetLocked,    E::kCoastTimeoutHold,  E::kCoastTimeoutPilot,
    E::kAcquireTimeout, E::kFailsafeTimeout, E::kLandHeightReached, E::kLandRequest,
    E::kLandTimeout,
};
static_assert(std::size(kPriority) == kFlightEventCount);

bool engaged(M m) {
  return m != M::kDisarmed && m != M::kStandby;
}

}  // namespace

const Transition* transition_table(std::size_t& count) noexcept {
  count = std::size(kTransitions);
  return kTransitions;
}

const char* to_string(FlightMode m) noexcept {
  switch (m) {
    case M::kDisarmed: return "DISARMED";
    case M::kStandby: return "STANDBY";
    case M::kAcquire: return "ACQUIRE";
    case M::kHover: return "HOVER";
    case M::kDescend: return "DESCEND";
    case M::kLand: return "LAND";
    case M::kTargetLost: return "TARGET_LOST";
    case M::kFailsafe: return "FAILSAFE";
  }
  return "?";
}

const char* to_string(FlightEvent e) noexcept {
  switch (e) {
    case E::kDisarmRequest: return "disarm_request";
    case E::kPilotOverride: return "pilot_override";
    case E::kEngageReleased: return "engage_released";
    case E::kArmRequest: return "arm_request";
    case E::kEngageRequest: return "engage_request";
    case E::kTargetLocked: return "target_locked";
    case E::kTargetLost: return "target_lost";
    case E::kCoastTimeoutHold: return "coast_timeout_hold";
    case E::kCoastTimeoutPilot: return "coast_timeout_pilot";
    case E::kAcquireTimeout: return "acquire_timeout";
    case E::kFailsafeTimeout: return "failsafe_timeout";
    case E::kLandRequest: return "land_request";
    case E::kLandHeightReached: return "land_height_reached";
    case E::kTouchdown: return "touchdown";
    case E::kDeckTakeover: return "deck_takeover";
    case E::kImuLost: return "imu_lost";
    case E::kLandTimeout: return "land_timeout";
  }
  return "?";
}

FlightModeMachine::FlightModeMachine(const FlightConfig& config, bool bench_mode, LogChannel* log,
                                     FlightMode initial)
    : config_(config), bench_mode_(bench_mode), log_(log), mode_(initial) {
  last_.from = last_.to = initial;
}

std::size_t FlightModeMachine::history_size() const noexcept {
  return std::min<std::uint64_t>(transitions_, kHistory);
}

const TransitionRecord& FlightModeMachine::history(std::size_t i) const noexcept {
  const std::size_t n = history_size();
  return history_[(history_next_ + kHistory - n + i) % kHistory];
}

void FlightModeMachine::enter(FlightMode to, FlightEvent e, const char* reason, std::int64_t t_ns) {
  last_ = {t_ns, mode_, to, e, reason};
  history_[history_next_] = last_;
  history_next_ = (history_next_ + 1) % kHistory;
  ++transitions_;
  if (log_ != nullptr) {
    log_->log(LogLevel::kNotice, "flight: {} -> {} ({})", to_string(mode_), to_string(to), reason);
  }
  mode_ = to;
  since_ns_ = t_ns;
}

bool FlightModeMachine::apply(FlightEvent e, std::int64_t t_ns) {
  for (const Transition& t : kTransitions) {
    if (t.from == mode_ && t.event == e) {
      enter(t.to, e, t.reason, t_ns);
      return true;
    }
  }
  return false;
}

std::uint32_t FlightModeMachine::derive(const FlightInputs& in, const est::NavState& nav) {
  std::uint32_t ev = 0;
  const double in_mode_s = static_cast<double>(in.t_ns - since_ns_) * 1e-9;
  const bool tracking = nav.valid() && nav.since_vision_s() <= config_.lost_after_s;
  if (tracking && nav.sigma_p_m.maxCoeff() <= config_.lock_sigma_m) {
    if (tracking_since_ns_ < 0) {
      tracking_since_ns_ = in.t_ns;
    }
  } else {
    tracking_since_ns_ = -1;
  }
  const bool locked =
      tracking_since_ns_ >= 0 &&
      static_cast<double>(in.t_ns - tracking_since_ns_) * 1e-9 >= config_.lock_time_s;

  if (in.disarm_request)
    ev |= bit(E::kDisarmRequest);
  if (engaged(mode_) && in.pilot_override)
    ev |= bit(E::kPilotOverride);
  if (engaged(mode_) && !in.engage_request)
    ev |= bit(E::kEngageReleased);
  // Arm and engage act on the switch's rising edge: after a touchdown, an override or a
  // hand-back the pilot must cycle the switch, so a switch left on never re-engages by itself.
  if (in.arm_request && !prev_arm_ && !in.disarm_request)
    ev |= bit(E::kArmRequest);
  const bool imu_lost = static_cast<double>(in.imu_age_ns) * 1e-9 > config_.imu_lost_after_s;
  if (engaged(mode_) && imu_lost)
    ev |= bit(E::kImuLost);
  if (in.engage_request && !prev_engage_ && !in.pilot_override && !imu_lost)
    ev |= bit(E::kEngageRequest);
  if (locked)
    ev |= bit(E::kTargetLocked);
  if (!tracking)
    ev |= bit(E::kTargetLost);
  // Close to the deck the marker leaves the view (or is too close to resolve); the range
  // camera's plane still holds the height and tilt, which is what the last metre needs.
  if (!tracking && nav.valid() && -nav.p_TB(2) <= config_.deck_takeover_height_m &&
      nav.since_deck_s() <= config_.lost_after_s)
    ev |= bit(E::kDeckTakeover);
  // A reacquisition begun inside the coast time gets lock_time_s to confirm before the
  // failsafe: the estimate is fusing vision again, so the vehicle is no longer coasting blind,
  // and a 1 s occlusion should end in HOVER, not in a climb.
  const bool reacquiring =
      mode_ == M::kTargetLost && tracking && in_mode_s < config_.coast_time_s + config_.lock_time_s;
  if (in_mode_s >= config_.coast_time_s && !reacquiring) {
    ev |= bit(config_.failsafe == FailsafeAction::kPilot ? E::kCoastTimeoutPilot
                                                         : E::kCoastTimeoutHold);
  }
  if (in_mode_s >= config_.acquire_timeout_s)
    ev |= bit(E::kAcquireTimeout);
  if (in_mode_s >= config_.failsafe_max_s)
    ev |= bit(E::kFailsafeTimeout);
  if (in_mode_s >= config_.land_max_s)
    ev |= bit(E::kLandTimeout);
  if (in.land_request)
    ev |= bit(E::kLandRequest);
  if (nav.valid() && -nav.p_TB(2) <= config_.land_height_m)
    ev |= bit(E::kLandHeightReached);
  if (in.touchdown)
    ev |= bit(E::kTouchdown);
  return ev;
}

bool FlightModeMachine::step(const FlightInputs& in, const est::NavState& nav) {
  events_ = derive(in, nav);
  prev_arm_ = in.arm_request;
  prev_engage_ = in.engage_request;
  // Arming needs real-time scheduling unless configured for the bench: refuse (once per
  // request: arming is edge-triggered) with the reason in the log and the counter.
  if (mode_ == M::kDisarmed && (events_ & bit(E::kArmRequest)) != 0 && !in.realtime_ok &&
      !bench_mode_) {
    events_ &= ~bit(E::kArmRequest);
    ++arm_refusals_;
    if (log_ != nullptr) {
      log_->log(LogLevel::kWarning,
                "flight: arming refused: no real-time scheduling (SCHED_FIFO/mlockall) and "
                "realtime.bench_mode is off");
    }
  }
  for (E e : kPriority) {
    if ((events_ & bit(e)) != 0 && apply(e, in.t_ns)) {
      if (e == E::kTargetLocked) {
        tracking_since_ns_ = in.t_ns;  // a fresh lock is needed after the next loss
      }
      return true;
    }
  }
  return false;
}

}  // namespace deckhand::flight
