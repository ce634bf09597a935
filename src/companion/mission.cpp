#include "companion/mission.h"

#include <cmath>
#include <cstring>

#include "core/clock.h"

namespace deckhand::companion {

namespace tm = deckhand::telemetry;

const char* to_string(MissionPhase p) noexcept {
  switch (p) {
    case MissionPhase::kWaitLink: return "wait-link";
    case MissionPhase::kWaitEkf: return "wait-ekf";
    case MissionPhase::kSpeedup: return "speedup";
    case MissionPhase::kGuided: return "guided";
    case MissionPhase::kArm: return "arm";
    case MissionPhase::kTakeoff: return "takeoff";
    case MissionPhase::kApproach: return "approach";
    case MissionPhase::kLand: return "land";
    case MissionPhase::kLanded: return "landed";
    case MissionPhase::kFailed: return "failed";
  }
  return "?";
}

OutgoingCommand command_long(std::uint16_t command, std::array<float, 7> params) {
  OutgoingCommand c;
  c.kind = OutgoingCommand::Kind::kCommandLong;
  c.command.command = command;
  c.command.param = params;
  return c;
}

OutgoingCommand set_mode(std::uint32_t custom_mode) {
  // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED (1), then the autopilot's own mode number.
  return command_long(tm::kCmdDoSetMode, {1.0F, static_cast<float>(custom_mode), 0, 0, 0, 0, 0});
}

OutgoingCommand param_set(const char* name, float value) {
  OutgoingCommand c;
  c.kind = OutgoingCommand::Kind::kParamSet;
  c.param.param_value = value;
  const std::size_t n = std::min(std::strlen(name), c.param.param_id.size());
  std::memcpy(c.param.param_id.data(), name, n);
  return c;
}

OutgoingCommand position_target(const Vec3& p) {
  OutgoingCommand c;
  c.kind = OutgoingCommand::Kind::kPositionTarget;
  c.position.coordinate_frame = tm::kMavFrameLocalNed;
  // Position only: ignore velocity (bits 3-5), acceleration (6-8), yaw (10) and yaw rate (11).
  c.position.type_mask = 0x0DF8;
  c.position.x = static_cast<float>(p(0));
  c.position.y = static_cast<float>(p(1));
  c.position.z = static_cast<float>(p(2));
  return c;
}

Vec3 Mission::approach_point() const {
  const double d = plan_.target_ne.norm();
  Vec2 p = Vec2::Zero();
  if (d > plan_.approach_offset_m) {
    p = plan_.target_ne * ((d - plan_.approach_offset_m) / d);
  }
  return {p(0), p(1), -plan_.takeoff_m};
}

void Mission::enter(MissionPhase p, std::int64_t now_ns) noexcept {
  phase_ = p;
  phase_start_ns_ = now_ns;
  last_sent_ns_ = 0;
  arrived_ns_ = -1;
}

bool Mission::due(std::int64_t now_ns, double period_s) noexcept {
  if (last_sent_ns_ != 0 && static_cast<double>(now_ns - last_sent_ns_) * 1e-9 < period_s) {
    return false;
  }
  last_sent_ns_ = now_ns;
  return true;
}

MissionPhase Mission::step(const AutopilotStatus& s, std::int64_t now_ns, const Send& send) {
  if (phase_start_ns_ < 0) {
    enter(MissionPhase::kWaitLink, now_ns);
  }
  if (phase_ == MissionPhase::kLanded || phase_ == MissionPhase::kFailed) {
    return phase_;
  }
  if (phase_age_s(now_ns) > plan_.phase_timeout_s) {
    failure_ = "a mission phase timed out";
    enter(MissionPhase::kFailed, now_ns);
    return phase_;
  }
  const Vec3 p(s.local.x, s.local.y, s.local.z);
  switch (phase_) {
    case MissionPhase::kWaitLink:
      if (s.heartbeat_ok && s.have_local) {
        enter(MissionPhase::kWaitEkf, now_ns);
      }
      break;
    case MissionPhase::kWaitEkf:
      if ((s.ekf_flags & kEkfReadyFlags) == kEkfReadyFlags) {
        enter(plan_.speedup > 0 ? MissionPhase::kSpeedup : MissionPhase::kGuided, now_ns);
      }
      break;
    case MissionPhase::kSpeedup:
      send(param_set("SIM_SPEEDUP", static_cast<float>(plan_.speedup)));
      enter(MissionPhase::kGuided, now_ns);
      break;
    case MissionPhase::kGuided:
      if (s.custom_mode == kCopterGuided) {
        enter(MissionPhase::kArm, now_ns);
      } else if (due(now_ns, 1.0)) {
        send(set_mode(kCopterGuided));
      }
      break;
    case MissionPhase::kArm:
      if (s.armed) {
        enter(MissionPhase::kTakeoff, now_ns);
      } else if (due(now_ns, 1.5)) {
        if (s.custom_mode != kCopterGuided) {
          send(set_mode(kCopterGuided));
        }
        send(command_long(tm::kCmdComponentArmDisarm, {1.0F, 0, 0, 0, 0, 0, 0}));
      }
      break;
    case MissionPhase::kTakeoff:
      if (!s.armed) {  // disarmed itself (the take-off came too late): arm again
        enter(MissionPhase::kArm, now_ns);
      } else if (-p(2) >= 0.95 * plan_.takeoff_m) {
        enter(MissionPhase::kApproach, now_ns);
      } else if (due(now_ns, 2.0) && -p(2) < 0.2) {
        send(command_long(tm::kCmdNavTakeoff,
                          {0, 0, 0, 0, 0, 0, static_cast<float>(plan_.takeoff_m)}));
      }
      break;
    case MissionPhase::kApproach: {
      const Vec3 a = approach_point();
      const double d = (p.head<2>() - a.head<2>()).norm();
      const double v = Vec3(s.local.vx, s.local.vy, s.local.vz).norm();
      if (d < plan_.arrive_m && v < 0.2) {
        if (arrived_ns_ < 0) {
          arrived_ns_ = now_ns;
        } else if (static_cast<double>(now_ns - arrived_ns_) * 1e-9 >= plan_.settle_s) {
          enter(MissionPhase::kLand, now_ns);
          break;
        }
      }
      if (due(now_ns, 1.0)) {
        send(position_target(a));
      }
      break;
    }
    case MissionPhase::kLand:
      if (s.custom_mode == kCopterLand && !s.armed) {
        enter(MissionPhase::kLanded, now_ns);
      } else if (s.custom_mode != kCopterLand && due(now_ns, 1.0)) {
        send(set_mode(kCopterLand));
      }
      break;
    case MissionPhase::kLanded:
    case MissionPhase::kFailed: break;
  }
  return phase_;
}

}  // namespace deckhand::companion
