#include "vision/nested/nested_factory.h"

#include <cmath>
#include <stdexcept>

#include "targets/nested_target.h"
#include "vision/hmarker/hmarker_estimator.h"
#include "vision/moire/moire_estimator.h"

namespace deckhand::nested {

namespace {

struct FamilyDefaults {
  double leave, ret, min_size;
};
// Measured on renders (docs/close-range.md): MT-1's lights must all be in view, and the inner
// cell reads as well as MT-1 wherever both are seen once its lights span 60 px (above ~0.5 m
// their PnP can seed a wrong coarse wrap), so it takes over early from there; the H is read with
// vertices up to ~170 px out of view, and as accurately as when whole, while the inner H's tilt
// is poor until it is large: the H is kept as long as it is seen.
constexpr FamilyDefaults kMoireDefaults{25.0, 60.0, 60.0};
constexpr FamilyDefaults kHDefaults{-150.0, -100.0, 40.0};

std::vector<Vec3> light_points(const MoireTarget& m, const Pose& T_M) {
  std::vector<Vec3> v;
  for (const MoireLight& l : m.lights) {
    v.push_back(T_M.apply(Vec3(l.position_m.x(), l.position_m.y(), 0.0)));
  }
  return v;
}

std::vector<Vec3> vertex_points(const HMarkerTarget& h, const Pose& T_M) {
  std::vector<Vec3> v;
  for (const Vec2& p : h.vertices()) {
    v.push_back(T_M.apply(Vec3(p.x(), p.y(), 0.0)));
  }
  return v;
}

}  // namespace

NestedSettings nested_settings_for(const TargetFile& target, const NestedConfig& c) {
  const FamilyDefaults d = target.is_moire() ? kMoireDefaults : kHDefaults;
  NestedSettings s;
  s.handover.leave_margin_px = c.leave_margin_px.value_or(d.leave);
  s.handover.return_margin_px = c.return_margin_px.value_or(d.ret);
  s.handover.inner_min_size_px = c.inner_min_size_px.value_or(d.min_size);
  if (!(s.handover.return_margin_px > s.handover.leave_margin_px)) {
    throw std::invalid_argument(
        "[nested] return_margin_px must be larger than leave_margin_px (the hysteresis band)");
  }
  s.prediction_max_age_s = c.prediction_max_age_s;
  s.history_max_gap_s = c.history_max_gap_s;
  s.retry_after_failure_s = c.retry_after_failure_s;
  return s;
}

hmarker::CascadeParams scaled_cascade(const hmarker::CascadeParams& p, double k) {
  hmarker::CascadeParams q = p;
  // curve_k(h) = curve(h/k) = a·k/(h + b·k) + c.
  for (hmarker::CascadeCurve* c : {&q.eps_px, &q.points, &q.roi_px}) {
    c->a *= k;
    c->b *= k;
  }
  for (int i = 0; i < q.n_hypotheses; ++i) {
    q.altitude_hypotheses_m[static_cast<std::size_t>(i)] *= k;
  }
  return q;
}

hmarker::HMarkerSettings inner_h_settings(const hmarker::HMarkerSettings& outer_settings,
                                          const HMarkerTarget& outer, const InnerMarker& in,
                                          const NestedConfig& c) {
  const auto& inner = std::get<HMarkerTarget>(in.target);
  hmarker::HMarkerSettings s = outer_settings;
  // The IMU's heading predicts the yaw in the inner frame: R_TB = R_TI·R_IB, so the deck's
  // heading seen from I is the outer's plus the inner frame's yaw.
  if (s.deck_yaw_rad) {
    *s.deck_yaw_rad += in.yaw_rad;
  }
  s.ring_cue = false;
  s.detector.min_altitude_m = c.inner_min_altitude_m.value_or(0.04);
  s.detector.max_altitude_m = c.inner_max_altitude_m.value_or(1.5);
  if (!(s.detector.max_altitude_m > s.detector.min_altitude_m)) {
    throw std::invalid_argument("[nested] inner altitude limits: max must exceed min");
  }
  s.detector.cascade = c.inner_cascade ? *c.inner_cascade
                                       : scaled_cascade(outer_settings.detector.cascade,
                                                        inner.length_m / outer.length_m);
  return s;
}

std::unique_ptr<NestedEstimator> make_nested_estimator(
    const CameraFile& camera, const TargetFile& target, const moire::MoireSettings& moire,
    const hmarker::HMarkerSettings& hmarker, const NestedConfig& config, const CameraMount& mount) {
  if (!target.inner) {
    throw std::invalid_argument(target.source + ": not a nested target (no [inner] table)");
  }
  const InnerMarker& in = *target.inner;
  MarkerSpec outer, inner;
  inner.target_from_marker = in.target_from_inner;
  if (const auto* m = std::get_if<MoireTarget>(&target.target)) {
    const auto& mi = std::get<MoireTarget>(in.target);
    outer.estimator =
        std::make_unique<moire::MoireEstimator>(camera.model, camera.sensor, *m, mount, moire);
    inner.estimator =
        std::make_unique<moire::MoireEstimator>(camera.model, camera.sensor, mi, mount, moire);
    outer.key_points_T = light_points(*m, Pose{});
    inner.key_points_T = light_points(mi, in.target_from_inner);
    inner.stateless = !config.inner_history.value_or(false);
  } else {
    const auto& h = std::get<HMarkerTarget>(target.target);
    const auto& hi = std::get<HMarkerTarget>(in.target);
    outer.estimator = std::make_unique<hmarker::HMarkerEstimator>(camera, h, hmarker, mount);
    inner.estimator = std::make_unique<hmarker::HMarkerEstimator>(
        camera, hi, inner_h_settings(hmarker, h, in, config), mount);
    outer.key_points_T = vertex_points(h, Pose{});
    inner.key_points_T = vertex_points(hi, in.target_from_inner);
    outer.half_turn_symmetric = inner.half_turn_symmetric = true;
    inner.stateless = !config.inner_history.value_or(false);
  }
  return std::make_unique<NestedEstimator>(camera.model, mount, std::move(outer), std::move(inner),
                                           nested_settings_for(target, config));
}

}  // namespace deckhand::nested
