#include "companion/geodetic.h"

#include <cmath>

namespace deckhand::companion {

namespace {
constexpr double kWgs84A = 6378137.0;
constexpr double kWgs84E2 = 6.69437999014e-3;
constexpr double kE7ToRad = 1e-7 * kPi / 180.0;

Mat3 skew_exp(const Vec3& w) {
  const double th = w.norm();
  if (th < 1e-12) {
    return Mat3::Identity();
  }
  const Vec3 k = w / th;
  Mat3 K;
  K << 0, -k(2), k(1), k(2), 0, -k(0), -k(1), k(0), 0;
  return Mat3::Identity() + std::sin(th) * K + (1.0 - std::cos(th)) * K * K;
}
}  // namespace

Vec3 ned_from_geodetic(const GeoOrigin& o, std::int32_t lat_e7, std::int32_t lon_e7, double alt_m) {
  const double lat0 = static_cast<double>(o.lat_e7) * kE7ToRad;
  const double s = std::sin(lat0);
  const double w = std::sqrt(1.0 - kWgs84E2 * s * s);
  const double r_meridian = kWgs84A * (1.0 - kWgs84E2) / (w * w * w);
  const double r_normal = kWgs84A / w;
  // Integer differences first: no precision lost at large coordinates.
  const double dlat = static_cast<double>(static_cast<std::int64_t>(lat_e7) - o.lat_e7) * kE7ToRad;
  std::int64_t dlon_e7 = static_cast<std::int64_t>(lon_e7) - o.lon_e7;
  if (dlon_e7 > 1'800'000'000) {
    dlon_e7 -= 3'600'000'000;
  } else if (dlon_e7 < -1'800'000'000) {
    dlon_e7 += 3'600'000'000;
  }
  const double dlon = static_cast<double>(dlon_e7) * kE7ToRad;
  return {dlat * r_meridian, dlon * r_normal * std::cos(lat0), -(alt_m - o.alt_m)};
}

TruthState truth_from_sim_state(const telemetry::SimState& s, const GeoOrigin& origin,
                                const Vec2& fix_NE) {
  TruthState t;
  t.p_N = ned_from_geodetic(origin, s.lat_int, s.lon_int, s.alt);
  t.p_N.head<2>() += fix_NE;
  t.R_NB = rotation_from_euler(
      {static_cast<double>(s.roll), static_cast<double>(s.pitch), static_cast<double>(s.yaw)});
  t.v_N = Vec3(s.vn, s.ve, s.vd);
  t.omega_B = Vec3(s.xgyro, s.ygyro, s.zgyro);
  return t;
}

Pose target_from_body(const TruthState& truth, const TargetPlacement& target) {
  const Mat3 R_NT = rotation_from_euler({0.0, 0.0, target.yaw_rad});
  Pose p;
  p.R = R_NT.transpose() * truth.R_NB;
  p.p = R_NT.transpose() * (truth.p_N - target.p_N);
  return p;
}

Pose target_from_body_after(const TruthState& truth, const TargetPlacement& target, double dt_s) {
  TruthState t = truth;
  t.p_N += truth.v_N * dt_s;
  t.R_NB = truth.R_NB * skew_exp(truth.omega_B * dt_s);
  return target_from_body(t, target);
}

}  // namespace deckhand::companion
