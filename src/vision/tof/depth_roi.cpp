#include "vision/tof/depth_roi.h"

#include <algorithm>
#include <cmath>

namespace deckhand::tof {

bool DepthRoi::contains(double x, double y) const noexcept {
  if (count < 3) {
    return false;
  }
  // Inside a convex polygon: the same side of every edge (either winding).
  int sign = 0;
  for (int i = 0; i < count; ++i) {
    const Vec2& a = vertices[static_cast<std::size_t>(i)];
    const Vec2& b = vertices[static_cast<std::size_t>((i + 1) % count)];
    const double c = (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x());
    const int s = c > 0.0 ? 1 : (c < 0.0 ? -1 : 0);
    if (s == 0) {
      continue;
    }
    if (sign == 0) {
      sign = s;
    } else if (s != sign) {
      return false;
    }
  }
  return true;
}

void DepthRoi::bounds(int width, int height, int& x0, int& y0, int& x1, int& y1) const noexcept {
  x0 = y0 = 0;
  x1 = y1 = -1;
  double lx = 1e300, ly = 1e300, hx = -1e300, hy = -1e300;
  for (int i = 0; i < count; ++i) {
    const Vec2& p = vertices[static_cast<std::size_t>(i)];
    if (!p.allFinite()) {
      return;
    }
    lx = std::min(lx, p.x());
    ly = std::min(ly, p.y());
    hx = std::max(hx, p.x());
    hy = std::max(hy, p.y());
  }
  if (count < 3) {
    return;
  }
  // Clamped before the conversion: a vertex far outside the image must not overflow an int.
  const double w = width, h = height;
  x0 = static_cast<int>(std::clamp(std::ceil(lx), 0.0, w));
  y0 = static_cast<int>(std::clamp(std::ceil(ly), 0.0, h));
  x1 = static_cast<int>(std::clamp(std::floor(hx), -1.0, w - 1.0));
  y1 = static_cast<int>(std::clamp(std::floor(hy), -1.0, h - 1.0));
}

void DepthRoi::row_span(int y, int width, int& x0, int& x1) const noexcept {
  x0 = 0;
  x1 = -1;
  if (count < 3) {
    return;
  }
  double lo = 1e300, hi = -1e300;
  for (int i = 0; i < count; ++i) {
    const Vec2& a = vertices[static_cast<std::size_t>(i)];
    const Vec2& b = vertices[static_cast<std::size_t>((i + 1) % count)];
    if (!a.allFinite()) {
      return;
    }
    const double ya = a.y(), yb = b.y();
    if ((y < ya && y < yb) || (y > ya && y > yb)) {
      continue;
    }
    if (ya == yb) {  // a horizontal edge on this row: both ends
      lo = std::min({lo, a.x(), b.x()});
      hi = std::max({hi, a.x(), b.x()});
      continue;
    }
    const double x = a.x() + (b.x() - a.x()) * ((y - ya) / (yb - ya));
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  if (!(lo <= hi)) {
    return;
  }
  const double w = width;
  x0 = static_cast<int>(std::clamp(std::ceil(lo), 0.0, w));
  x1 = static_cast<int>(std::clamp(std::floor(hi), -1.0, w - 1.0));
  // The span's ends are computed, not tested: keep contains()'s verdict at the boundary.
  while (x0 <= x1 && !contains(x0, y)) {
    ++x0;
  }
  while (x1 >= x0 && !contains(x1, y)) {
    --x1;
  }
}

DepthRoi DepthRoi::window(int width, int height, double fraction) noexcept {
  const double f = std::clamp(fraction, 0.0, 1.0);
  const double cx = (width - 1) / 2.0, cy = (height - 1) / 2.0;
  const double hx = f * width / 2.0, hy = f * height / 2.0;
  DepthRoi r;
  r.vertices[0] = Vec2(cx - hx, cy - hy);
  r.vertices[1] = Vec2(cx + hx, cy - hy);
  r.vertices[2] = Vec2(cx + hx, cy + hy);
  r.vertices[3] = Vec2(cx - hx, cy + hy);
  r.count = 4;
  return r;
}

bool PaintMask::covers(const Vec3& p_D) const noexcept {
  const Vec3 p = target_from_depth.apply(p_D);
  const double x = p.x(), y = p.y(), m = margin_m;
  const HMarkerTarget& h = marker;
  if (h.ring_width_m > 0.0) {
    const double r = std::sqrt(x * x + y * y);
    if (r <= h.ring_outer_radius_m + m && r >= h.ring_outer_radius_m - h.ring_width_m - m) {
      return true;
    }
  }
  const double ax = std::abs(x), ay = std::abs(y);
  const bool upright =
      ax <= h.length_m / 2 + m && ay <= h.width_m / 2 + m && ay >= h.width_m / 2 - h.stroke_m - m;
  const bool crossbar = ax <= h.crossbar_height_m / 2 + m && ay <= h.width_m / 2 + m;
  return upright || crossbar;
}

PaintMask paint_mask(const DepthCamera& depth, const CameraMount& mount,
                     const Pose& target_from_body, const HMarkerTarget& marker, double margin_m) {
  PaintMask mask;
  mask.target_from_depth = camera_pose_in_target(target_from_body, mount) * depth.main_from_depth;
  mask.marker = marker;
  mask.margin_m = margin_m;
  return mask;
}

MarkerPoseSigma MarkerPoseSigma::from_covariance(const Eigen::Matrix<double, 6, 6>& c,
                                                 const MarkerPoseSigma& unknown) noexcept {
  const auto sd = [&](int i, double fallback) {
    const double v = c(i, i);
    return std::isfinite(v) && v >= 0.0 ? std::sqrt(v) : fallback;
  };
  MarkerPoseSigma s;
  s.lateral_m = std::max(sd(0, unknown.lateral_m), sd(1, unknown.lateral_m));
  s.height_m = sd(2, unknown.height_m);
  s.tilt_rad = std::max(sd(3, unknown.tilt_rad), sd(4, unknown.tilt_rad));
  s.yaw_rad = sd(5, unknown.yaw_rad);
  return s;
}

double paint_margin_m(const DepthCamera& depth, const CameraMount& mount,
                      const Pose& target_from_body, const HMarkerTarget& marker,
                      const MarkerPoseSigma& sigma, double age_s,
                      const PaintMarginSettings& settings) noexcept {
  // The depth camera's distance to the marker centre, and its pixel footprint there.
  const Pose T_D = camera_pose_in_target(target_from_body, mount) * depth.main_from_depth;
  const double range = std::max(0.0, T_D.p.norm());
  const auto& k = depth.model.intrinsics();
  const double footprint = range / std::max(1.0, std::min(k.fx, k.fy));
  const double reach =
      std::max(marker.ring_outer_radius_m, std::hypot(marker.length_m / 2.0, marker.width_m / 2.0));
  const double half_view = 0.5;  // tan of the view's half-angle, roughly (±27°)
  const double disp = std::sqrt(sigma.lateral_m * sigma.lateral_m +
                                range * range * sigma.tilt_rad * sigma.tilt_rad +
                                reach * reach * sigma.yaw_rad * sigma.yaw_rad +
                                half_view * half_view * sigma.height_m * sigma.height_m);
  const double age = std::max(0.0, age_s);
  const double motion =
      age * (settings.stale_speed_m_s + settings.stale_rate_rad_s * (range + reach));
  const double m =
      settings.base_m + settings.footprint_px * footprint + settings.pose_sigmas * disp + motion;
  return std::isfinite(m) ? std::clamp(m, 0.0, settings.max_m) : settings.max_m;
}

std::optional<DepthRoi> roi_from_marker(const DepthCamera& depth, const CameraMount& mount,
                                        const Pose& target_from_body, const HMarkerTarget& marker,
                                        double radius_scale, double margin_px) {
  const double half_diag = std::hypot(marker.length_m / 2.0, marker.width_m / 2.0);
  const double radius =
      (marker.ring_outer_radius_m > 0.0 ? marker.ring_outer_radius_m : half_diag) * radius_scale;
  if (!(radius > 0.0)) {
    return std::nullopt;
  }
  const Pose D_T =
      (camera_pose_in_target(target_from_body, mount) * depth.main_from_depth).inverse();
  DepthRoi roi;
  Vec2 centroid = Vec2::Zero();
  for (int i = 0; i < DepthRoi::kMax; ++i) {
    const double a = 2.0 * kPi * i / DepthRoi::kMax;
    const Vec3 p_D = D_T.apply(Vec3(radius * std::cos(a), radius * std::sin(a), 0.0));
    const auto px = depth.model.project(p_D);
    if (!px || !px->allFinite()) {
      return std::nullopt;
    }
    roi.vertices[static_cast<std::size_t>(i)] = *px;
    centroid += *px;
  }
  roi.count = DepthRoi::kMax;
  centroid /= DepthRoi::kMax;
  if (margin_px != 0.0) {
    for (Vec2& v : roi.vertices) {
      const Vec2 d = v - centroid;
      const double n = d.norm();
      if (n > 0.0) {
        v = centroid + d * std::max(0.0, (n + margin_px) / n);
      }
    }
  }
  return roi;
}

}  // namespace deckhand::tof
