#pragma once
// The flight `deckhand sitl` asks an ArduCopter for (docs/autopilot.md): wait for the link and
// for the EKF to use GPS, optionally set the simulator's speed-up, GUIDED, arm, take off to the
// take-off height at home, fly to the point `approach_offset_m` short of the target on the line
// from home, hold there briefly, LAND, and finish once the vehicle has disarmed on the ground.
// Commands are repeated until the autopilot's state shows them done (a lost command or a
// "temporarily rejected" is just tried again), each phase under a timeout.
//
// A value with no clock and no I/O: step() takes the autopilot's status and the time and hands
// the commands to send to a callback. Thread-bound to its caller.
#include <cstdint>
#include <functional>

#include "companion/autopilot_link.h"

namespace deckhand::companion {

enum class MissionPhase : std::uint8_t {
  kWaitLink,
  kWaitEkf,
  kSpeedup,
  kGuided,
  kArm,
  kTakeoff,
  kApproach,
  kLand,
  kLanded,
  kFailed,
};
const char* to_string(MissionPhase p) noexcept;

struct MissionPlan {
  double takeoff_m = 1.5;
  Vec2 target_ne = Vec2::Zero();  // the target's centre, NED from home [m]
  double approach_offset_m = 0.3;
  double speedup = 0.0;    // > 0: set SIM_SPEEDUP to this once the EKF is ready
  double settle_s = 1.0;   // hover at the approach point this long before LAND
  double arrive_m = 0.15;  // ... once this close to it
  double phase_timeout_s = 120.0;
};

// ArduCopter's modes and the EKF flags the mission waits for.
inline constexpr std::uint32_t kCopterGuided = 4;
inline constexpr std::uint32_t kCopterLand = 9;
inline constexpr std::uint16_t kEkfReadyFlags = 0x1F;  // attitude, velocity, position (abs)

class Mission {
 public:
  explicit Mission(const MissionPlan& plan) : plan_(plan) {}

  using Send = std::function<void(const OutgoingCommand&)>;
  // Advances the mission; sends what is due. Returns the phase after the step.
  MissionPhase step(const AutopilotStatus& s, std::int64_t now_ns, const Send& send);

  MissionPhase phase() const noexcept { return phase_; }
  // Why the mission failed (static text), or "".
  const char* failure() const noexcept { return failure_; }
  // The approach point (NED from home, at take-off height).
  Vec3 approach_point() const;
  // Seconds since the phase began.
  double phase_age_s(std::int64_t now_ns) const noexcept {
    return static_cast<double>(now_ns - phase_start_ns_) * 1e-9;
  }

 private:
  void enter(MissionPhase p, std::int64_t now_ns) noexcept;
  bool due(std::int64_t now_ns, double period_s) noexcept;

  MissionPlan plan_;
  MissionPhase phase_ = MissionPhase::kWaitLink;
  std::int64_t phase_start_ns_ = -1;
  std::int64_t last_sent_ns_ = 0;
  std::int64_t arrived_ns_ = -1;
  const char* failure_ = "";
};

// Helpers that build the commands (also for tests).
OutgoingCommand command_long(std::uint16_t command, std::array<float, 7> params);
OutgoingCommand set_mode(std::uint32_t custom_mode);
OutgoingCommand param_set(const char* name, float value);
OutgoingCommand position_target(const Vec3& p_ned);

}  // namespace deckhand::companion
