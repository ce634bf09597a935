#include "telemetry/landing_target.h"

#include <cmath>

namespace deckhand::telemetry {

bool make_landing_target(const Vec3& t_B, std::uint64_t time_usec, const LandingTargetSettings& c,
                         const VehicleInLocal& vehicle, LandingTarget& out) noexcept {
  if (!t_B.allFinite() || t_B(2) <= 0.0) {
    return false;
  }
  const double distance = t_B.norm();
  LandingTarget m;
  m.time_usec = time_usec;
  m.target_num = c.target_num;
  m.angle_x = static_cast<float>(std::atan2(t_B(1), t_B(2)));
  m.angle_y = static_cast<float>(-std::atan2(t_B(0), t_B(2)));
  m.distance = static_cast<float>(distance);
  m.size_x = m.size_y = static_cast<float>(2.0 * std::atan2(0.5 * c.target_size_m, distance));
  m.type = 2;  // LANDING_TARGET_TYPE_VISION_FIDUCIAL
  Vec3 xyz = t_B;
  switch (c.form) {
    case LandingTargetForm::kArduPilot:
      m.frame = kMavFrameBodyFrd;
      m.position_valid = 0;
      break;
    case LandingTargetForm::kArduPilotPosition:
      m.frame = kMavFrameBodyFrd;
      m.position_valid = 1;
      break;
    case LandingTargetForm::kPx4:
      m.frame = kMavFrameLocalNed;
      m.position_valid = 1;
      xyz = vehicle.p_N + vehicle.R_NB * t_B;
      break;
  }
  m.x = static_cast<float>(xyz(0));
  m.y = static_cast<float>(xyz(1));
  m.z = static_cast<float>(xyz(2));
  out = m;
  return true;
}

}  // namespace deckhand::telemetry
