#include "vision/nested/nested_handover.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace deckhand::nested {

Handover::Handover(const CameraModel& camera, const CameraMount& mount,
                   std::span<const Vec3> outer_T, std::span<const Vec3> inner_T,
                   const HandoverSettings& settings)
    : camera_(camera), mount_(mount), settings_(settings) {
  if (outer_T.empty() || inner_T.empty() || outer_T.size() > kMaxPoints ||
      inner_T.size() > kMaxPoints) {
    throw std::invalid_argument("nested handover: 1.." + std::to_string(kMaxPoints) +
                                " key points per marker");
  }
  if (!(settings.return_margin_px > settings.leave_margin_px)) {
    throw std::invalid_argument(
        "nested handover: return_margin_px must be larger than leave_margin_px (the hysteresis)");
  }
  std::copy(outer_T.begin(), outer_T.end(), outer_.begin());
  std::copy(inner_T.begin(), inner_T.end(), inner_.begin());
  n_outer_ = outer_T.size();
  n_inner_ = inner_T.size();
  // Beyond the image corners' normalised radius the distortion polynomial may fold back: such
  // points are out of view, whatever pixel the model gives them.
  const double w = camera.width() - 0.5, h = camera.height() - 0.5;
  for (const Vec2& c : {Vec2(-0.5, -0.5), Vec2(w, -0.5), Vec2(-0.5, h), Vec2(w, h)}) {
    const auto n = camera.undistort_pixel(c);
    const Vec2 xn = n ? *n : camera.pixel_to_normalized(c);
    max_radius2_n_ = std::max(max_radius2_n_, 2.25 * xn.squaredNorm());
  }
}

double Handover::margin_of(const Pose& T_C, const Vec3& p_T, Vec2* px) const noexcept {
  const Vec3 p_C = T_C.R.transpose() * (p_T - T_C.p);
  if (!(p_C.z() > 0)) {
    return -1e6;
  }
  const double x = p_C.x() / p_C.z(), y = p_C.y() / p_C.z();
  if (x * x + y * y > max_radius2_n_) {
    return -1e6;
  }
  const auto q = camera_.project(p_C);
  if (!q) {
    return -1e6;
  }
  *px = *q;
  const double left = q->x() + 0.5, top = q->y() + 0.5;
  const double right = camera_.width() - 0.5 - q->x(), bottom = camera_.height() - 0.5 - q->y();
  return std::min(std::min(left, right), std::min(top, bottom));
}

Visibility Handover::visibility(const Pose& target_from_body) const noexcept {
  const Pose T_C = target_from_body * mount_.body_from_camera;
  Visibility v;
  Vec2 px = Vec2::Zero();
  double m = 1e9;
  for (std::size_t i = 0; i < n_outer_; ++i) {
    m = std::min(m, margin_of(T_C, outer_[i], &px));
  }
  v.outer_margin_px = m;
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  m = 1e9;
  bool all = true;
  for (std::size_t i = 0; i < n_inner_; ++i) {
    const double mi = margin_of(T_C, inner_[i], &px);
    m = std::min(m, mi);
    if (mi <= -1e6) {
      all = false;
      continue;
    }
    x0 = std::min(x0, px.x());
    x1 = std::max(x1, px.x());
    y0 = std::min(y0, px.y());
    y1 = std::max(y1, px.y());
  }
  v.inner_margin_px = m;
  v.inner_size_px = all ? std::max(x1 - x0, y1 - y0) : 0.0;
  return v;
}

Source Handover::preferred(const Visibility& v, Source current) const noexcept {
  if (current == Source::kOuter) {
    return v.outer_margin_px < settings_.leave_margin_px &&
                   v.inner_size_px >= settings_.inner_min_size_px
               ? Source::kInner
               : Source::kOuter;
  }
  // The size has its own hysteresis: back to the outer only when the inner is 15 % smaller.
  return v.outer_margin_px >= settings_.return_margin_px ||
                 v.inner_size_px < kSizeHysteresis * settings_.inner_min_size_px
             ? Source::kOuter
             : Source::kInner;
}

}  // namespace deckhand::nested
