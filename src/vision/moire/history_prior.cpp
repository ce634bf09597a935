#include "vision/moire/history_prior.h"

#include <algorithm>

#include "vision/moire/det_linalg.h"

namespace deckhand::moire {

namespace {

constexpr double kMinDepthM = 0.05;   // nearer than this the bound is meaningless: first frame
constexpr double kFieldMargin = 0.2;  // normalised radius the lights may move outwards
constexpr double kCentroidPx = 2.0;   // a centroid's own jitter, added to the bound

}  // namespace

HistoryPrior assess_history(const HistoryInputs& in, const MotionBounds& bounds,
                            const CameraModel& camera, std::int64_t t_ns) {
  HistoryPrior p;
  p.had_history = in.last_lights != nullptr && in.last_lights->count > 0;
  if (!p.had_history) {
    return p;
  }
  p.dt_s = MotionBounds::seconds_between(in.last_t_ns, t_ns);
  if (!(p.dt_s >= 0.0)) {
    return p;  // time ran backwards (a seek, a reordered dump): nothing carries over
  }
  p.max_translation_m = bounds.max_translation_m(p.dt_s);
  p.max_rotation_rad = bounds.max_rotation_rad(p.dt_s);
  const double mt = p.max_translation_m, mr = p.max_rotation_rad;

  // Worst image motion of any light: |δm| ≤ δt·(1 + |m|)/z + δθ·(1 + |m|²) in normalised units.
  const Vec3 c = in.last_camera.camera_in_target();
  double z_min = 1e9, m_max = 0;
  for (const Vec2& L : in.layout) {
    const Vec3 q = mulv(in.last_camera.R_CT, Vec3(L.x(), L.y(), 0.0) - c);
    z_min = std::min(z_min, q.z());
    if (q.z() > 0) {
      m_max = std::max(m_max, det_sqrt(q.x() * q.x() + q.y() * q.y()) / q.z());
    }
  }
  const double z_lo = z_min - mt;
  if (!(z_lo > kMinDepthM)) {
    return p;
  }
  const double mm = m_max + kFieldMargin;
  const double motion_n = mt * (1.0 + mm) / z_lo + mr * (1.0 + mm * mm);
  const double f = std::max(camera.intrinsics().fx, camera.intrinsics().fy);
  p.motion_px = f * motion_n + kCentroidPx;

  // The search region: last frame's lights, grown by the larger of the configured margin and
  // the motion bound.
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9, sep = 1e9;
  const IdentifiedLights& last = *in.last_lights;
  for (int i = 0; i < kLightCount; ++i) {
    if (!last.present[static_cast<std::size_t>(i)]) {
      continue;
    }
    const Vec2& a = last.pixel[static_cast<std::size_t>(i)];
    x0 = std::min(x0, a.x());
    y0 = std::min(y0, a.y());
    x1 = std::max(x1, a.x());
    y1 = std::max(y1, a.y());
    for (int j = i + 1; j < kLightCount; ++j) {
      if (last.present[static_cast<std::size_t>(j)]) {
        const Vec2 d = a - last.pixel[static_cast<std::size_t>(j)];
        sep = std::min(sep, det_sqrt(d.x() * d.x() + d.y() * d.y()));
      }
    }
  }
  const double mx = std::max(in.roi_margin_px + in.roi_margin_frac * (x1 - x0), p.motion_px);
  const double my = std::max(in.roi_margin_px + in.roi_margin_frac * (y1 - y0), p.motion_px);
  p.roi = {static_cast<int>(std::max(-1.0, x0 - mx)), static_cast<int>(std::max(-1.0, y0 - my)),
           static_cast<int>(std::min(1e6, x1 + mx)) + 1,
           static_cast<int>(std::min(1e6, y1 + my)) + 1};
  // Lapsed when the motion alone could have carried a light anywhere in the image.
  if (x0 - p.motion_px <= 0 && y0 - p.motion_px <= 0 && x1 + p.motion_px >= camera.width() - 1 &&
      y1 + p.motion_px >= camera.height() - 1) {
    return p;
  }
  p.usable = true;
  // Nearest-prediction labels: certain for a candidate with one last position within the bound
  // (identify_lights checks each); pointless once the bound exceeds every separation.
  p.labels = p.motion_px < sep;
  // Fine principal-point wrap: the tilt's phase rate is 2πd/(nλ)·(1 + a²) at slope a (the
  // small-angle rate; the exact one is lower), a from the last optical axis plus the motion.
  const Vec3 axis = mulv(in.last_camera.R_TC(), Vec3(0, 0, 1));
  const double tilt = det_sqrt(axis.x() * axis.x() + axis.y() * axis.y()) / axis.z() + mr;
  const double rate = 2.0 * kDetPi * in.gap_m / (in.index * in.fine_wavelength_m);
  p.fine_wrap = rate * (1.0 + tilt * tilt) * mr < 0.5 * kDetPi;
  // Eq. 10: the constant-velocity prediction is off by at most twice the motion bound (the
  // velocity itself is bounded by it); one fine fringe is h·λ·n/d of camera travel.
  const double h_lo = -c.z() - mt;
  p.eq10 = h_lo > 0 && 2.0 * mt < 0.4 * h_lo * in.fine_wavelength_m * in.index / in.gap_m;
  return p;
}

bool branch_within_prior(const HistoryPrior& prior, const CameraPoseCT& a, const CameraPoseCT& b) {
  if (!prior.usable) {
    return false;
  }
  const Vec3 d = a.camera_in_target() - b.camera_in_target();
  return 2.0 * prior.max_translation_m < norm3(d);
}

}  // namespace deckhand::moire
