#include "companion/geodetic.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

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

namespace {

// SIM_STATE's integer for the Location value `location` ((int32_t)(deg · 1e7) of the double
// deg = location · 1e-7, as the SITL computes it).
std::int32_t sitl_reported(std::int64_t location) {
  return static_cast<std::int32_t>(static_cast<double>(location) * 1.0e-7 * 1.0e7);
}

// The Location value behind a reported integer: r itself, or one away from zero (the round trip
// truncates toward zero); the candidate nearest `near` when both fit.
std::int64_t sitl_location(std::int32_t reported, double near) {
  const std::int64_t r = reported;
  const std::int64_t away = r < 0 ? r - 1 : r + 1;
  const bool r_fits = sitl_reported(r) == reported;
  const bool away_fits = sitl_reported(away) == reported;
  if (r_fits && away_fits) {
    return std::abs(static_cast<double>(away) - near) < std::abs(static_cast<double>(r) - near)
               ? away
               : r;
  }
  return away_fits ? away : r;
}

// The interval of x that truncation toward zero maps to d.
void truncation_cell(std::int64_t d, double& lo, double& hi) {
  lo = d > 0 ? static_cast<double>(d) : static_cast<double>(d) - 1.0;
  hi = d < 0 ? static_cast<double>(d) : static_cast<double>(d) + 1.0;
}

double clamp_to_cell(double v, std::int64_t d, double metres_per_unit) {
  double lo = 0, hi = 0;
  truncation_cell(d, lo, hi);
  return std::clamp(v, lo * metres_per_unit, hi * metres_per_unit);
}

// Metres per 1e-7 degree of longitude where the SITL offsets from lat0 by dlat units.
double sitl_east_scale(std::int32_t lat0, std::int64_t dlat) {
  // The SITL's own integer arithmetic (Location::offset): the middle latitude truncated.
  const std::int64_t mid_e7 = lat0 + dlat / 2;
  const double lat = static_cast<double>(mid_e7) * 1.0e-7 * (kPi / 180.0);
  return SitlPositionDecoder::kMetresPerE7 * std::max(std::cos(lat), 0.01);
}

}  // namespace

void SitlPositionDecoder::update(const telemetry::SimState& s, double t_s) noexcept {
  const Vec3 v(s.vn, s.ve, s.vd);
  const auto alt_cm = static_cast<std::int32_t>(std::lround(static_cast<double>(s.alt) * 100.0));
  if (!have_) {
    have_ = true;
    lat0_ = static_cast<std::int32_t>(sitl_location(s.lat_int, s.lat_int));
    lon0_ = static_cast<std::int32_t>(sitl_location(s.lon_int, s.lon_int));
    alt0_cm_ = alt_cm;
    p_ = raw_ = Vec3::Zero();
    p_(2) = -0.005;  // the altitude inside its centimetre [alt0, alt0 + 1): its middle
  } else {
    const double dt = std::clamp(t_s - t_s_, 0.0, 1.0);
    p_ += 0.5 * (v + v_) * dt;  // trapezoid over the interval
  }
  t_s_ = t_s;
  v_ = v;
  const std::int64_t dlat =
      sitl_location(s.lat_int, static_cast<double>(lat0_) + p_(0) / kMetresPerE7) - lat0_;
  const double east_scale = sitl_east_scale(lat0_, dlat);
  const std::int64_t dlon =
      sitl_location(s.lon_int, static_cast<double>(lon0_) + p_(1) / east_scale) - lon0_;
  p_(0) = clamp_to_cell(p_(0), dlat, kMetresPerE7);
  p_(1) = clamp_to_cell(p_(1), dlon, east_scale);
  // alt_cm = trunc(altitude in cm), positive: altitude in [alt_cm, alt_cm + 1) cm, so down from
  // alt0_cm in (alt0 − alt − 1, alt0 − alt] cm.
  const double d_hi = static_cast<double>(alt0_cm_ - alt_cm) * 0.01;
  p_(2) = std::clamp(p_(2), d_hi - 0.01, d_hi);
  raw_ =
      Vec3(static_cast<double>(dlat) * kMetresPerE7, static_cast<double>(dlon) * east_scale, d_hi);
}

TruthState truth_from_sim_state(const telemetry::SimState& s, const GeoOrigin& origin) {
  return truth_from_sim_state(s, ned_from_geodetic(origin, s.lat_int, s.lon_int, s.alt));
}

TruthState truth_from_sim_state(const telemetry::SimState& s, const Vec3& p_N) {
  TruthState t;
  t.p_N = p_N;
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
