#include "telemetry/nav_messages.h"

#include <cmath>

#include "estimation/det_math.h"

namespace deckhand::telemetry {

namespace {

Mat3 local_from_target(const TelemetryConfig& c) {
  return rotation_from_euler({0.0, 0.0, c.target_heading_rad});
}

std::array<float, 4> to_q(const Mat3& R) {
  const est::Quat q = est::Quat::from_rotation(R);
  return {static_cast<float>(q.w), static_cast<float>(q.x), static_cast<float>(q.y),
          static_cast<float>(q.z)};
}

float angular_size(double size_m, double distance_m) {
  return static_cast<float>(2.0 * std::atan2(0.5 * size_m, distance_m));
}

}  // namespace

LandingTarget landing_target_px4(const est::NavState& nav, const TelemetryConfig& c,
                                 std::uint64_t time_usec, const Vec3& vehicle_local_ned) {
  const Mat3 R_LT = local_from_target(c);
  const Vec3 target_L = vehicle_local_ned + est::mat_vec(R_LT, Vec3(-nav.p_TB));
  const Vec3 t_B = est::mat_t_vec(nav.R_TB, Vec3(-nav.p_TB));
  const double distance = est::norm(t_B);
  LandingTarget m;
  m.time_usec = time_usec;
  m.frame = kMavFrameLocalNed;
  m.target_num = c.target_num;
  m.angle_x = static_cast<float>(std::atan2(t_B(1), t_B(2)));
  m.angle_y = static_cast<float>(std::atan2(-t_B(0), t_B(2)));
  m.distance = static_cast<float>(distance);
  m.size_x = m.size_y = angular_size(c.target_size_m, distance);
  m.x = static_cast<float>(target_L(0));
  m.y = static_cast<float>(target_L(1));
  m.z = static_cast<float>(target_L(2));
  m.q = to_q(R_LT);  // the target's orientation in the local frame
  m.position_valid = nav.valid() ? 1 : 0;
  return m;
}

LandingTarget landing_target_ardupilot(const est::NavState& nav, const TelemetryConfig& c,
                                       std::uint64_t time_usec) {
  const Vec3 t_B = est::mat_t_vec(nav.R_TB, Vec3(-nav.p_TB));
  const double distance = est::norm(t_B);
  LandingTarget m;
  m.time_usec = time_usec;
  m.frame = kMavFrameBodyFrd;
  m.target_num = c.target_num;
  m.angle_x = static_cast<float>(std::atan2(t_B(1), t_B(2)));
  m.angle_y = static_cast<float>(std::atan2(-t_B(0), t_B(2)));
  m.distance = static_cast<float>(distance);
  m.size_x = m.size_y = angular_size(c.target_size_m, distance);
  m.x = static_cast<float>(t_B(0));
  m.y = static_cast<float>(t_B(1));
  m.z = static_cast<float>(t_B(2));
  m.q = to_q(Mat3(nav.R_TB.transpose()));  // R_BT: the target's orientation in the body frame
  m.position_valid = nav.valid() && distance > 0.0 ? 1 : 0;
  return m;
}

Attitude attitude_message(const est::NavState& nav, std::uint32_t time_boot_ms) {
  Attitude m;
  m.time_boot_ms = time_boot_ms;
  m.roll = static_cast<float>(nav.attitude.roll_rad);
  m.pitch = static_cast<float>(nav.attitude.pitch_rad);
  m.yaw = static_cast<float>(nav.attitude.yaw_rad);
  m.rollspeed = static_cast<float>(nav.omega_B(0));
  m.pitchspeed = static_cast<float>(nav.omega_B(1));
  m.yawspeed = static_cast<float>(nav.omega_B(2));
  return m;
}

LocalPositionNed local_position_message(const est::NavState& nav, const TelemetryConfig& c,
                                        std::uint32_t time_boot_ms) {
  const Mat3 R_LT = local_from_target(c);
  const Vec3 p = est::mat_vec(R_LT, nav.p_TB), v = est::mat_vec(R_LT, nav.v_T);
  LocalPositionNed m;
  m.time_boot_ms = time_boot_ms;
  m.x = static_cast<float>(p(0));
  m.y = static_cast<float>(p(1));
  m.z = static_cast<float>(p(2));
  m.vx = static_cast<float>(v(0));
  m.vy = static_cast<float>(v(1));
  m.vz = static_cast<float>(v(2));
  return m;
}

}  // namespace deckhand::telemetry
