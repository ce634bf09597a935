#pragma once
// Measurement tools for the physics tests. They look at rendered pixels and at the camera model
// only; the optics they compare against (ray/plane intersection, Snell in vector form) are
// written here again with Eigen, independently of the renderer's scalar code.
#include <Eigen/Dense>
#include <cmath>
#include <optional>
#include <vector>

#include "render_test_support.h"

namespace deckhand::render::test {

struct ViewGeometry {
  CameraModel camera;
  Pose T_TC;  // camera pose in the target frame

  ViewGeometry(const CameraModel& cam, const Pose& target_from_body)
      : camera(cam), T_TC(camera_pose_in_target(target_from_body, CameraMount::spec_default())) {}

  // Unit ray direction in T through a (distorted) pixel.
  std::optional<Vec3> ray(const Vec2& px) const {
    const auto xn = camera.undistort_pixel(px);
    if (!xn) {
      return std::nullopt;
    }
    return (T_TC.R * Vec3(xn->x(), xn->y(), 1.0)).normalized();
  }
  // Where a pixel's ray meets the target's top surface (z = 0).
  std::optional<Vec2> board_point(const Vec2& px) const {
    const auto d = ray(px);
    if (!d || d->z() <= 0) {
      return std::nullopt;
    }
    const double t = -T_TC.p.z() / d->z();
    const Vec3 p = T_TC.p + t * *d;
    return Vec2(p.x(), p.y());
  }
  std::optional<Vec2> pixel_of(const Vec3& p_T) const {
    return camera.project(T_TC.R.transpose() * (p_T - T_TC.p));
  }
};

// A pose at `altitude_m` with the given attitude, placed so that the optical axis meets the
// target at `aim` (tilting without moving would swing the target out of view).
inline Pose aimed_pose(double altitude_m, double roll_deg, double pitch_deg, double yaw_deg,
                       Vec2 aim = Vec2::Zero()) {
  Pose p = pose_from_xyz_rpy_deg(0, 0, -altitude_m, roll_deg, pitch_deg, yaw_deg);
  const Vec3 axis = camera_pose_in_target(p, CameraMount::spec_default()).R.col(2);
  const double s = altitude_m / axis.z();
  p.p = Vec3(aim.x() - s * axis.x(), aim.y() - s * axis.y(), -altitude_m);
  return p;
}

// The lateral advance of a ray through the gap, by the vector form of Snell's law:
// t = η·i − (η·cosθi − cosθt)·n, with n the surface normal into the target (+z).
inline Vec2 snell_shift(const Vec3& incident_unit, double n, double gap_m) {
  const Vec3 nz(0, 0, 1);
  const double eta = 1.0 / n;
  const double ci = incident_unit.dot(nz);
  const double ct = std::sqrt(1.0 - eta * eta * (1.0 - ci * ci));
  const Vec3 t = eta * incident_unit - (eta * ci - ct) * nz;
  const Vec3 advance = t * (gap_m / t.z());
  return {advance.x(), advance.y()};
}

// Moiré fringe of two 50 %-duty rulings with the bottom one seen shifted by φ periods: the
// fraction of light through both (SPEC §3), a triangle wave.
inline double fringe(double phi) {
  return 0.5 - std::fabs(phi - std::round(phi));
}

// Least-squares a + b·g_i; returns the RMS residual (and a, b).
inline double fit_affine(const std::vector<double>& g, const std::vector<double>& y, double* a_out,
                         double* b_out) {
  const std::size_t n = g.size();
  double sg = 0, sy = 0, sgg = 0, sgy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sg += g[i];
    sy += y[i];
    sgg += g[i] * g[i];
    sgy += g[i] * y[i];
  }
  const double den = n * sgg - sg * sg;
  const double b = den != 0 ? (n * sgy - sg * sy) / den : 0;
  const double a = (sy - b * sg) / n;
  double rss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = y[i] - (a + b * g[i]);
    rss += r * r;
  }
  if (a_out) {
    *a_out = a;
  }
  if (b_out) {
    *b_out = b;
  }
  return std::sqrt(rss / n);
}

// Fits y ≈ a + b·fringe(t/P + φ0) with P in [p_lo, p_hi] (grid, then golden section) and φ0 in
// [0, 1); returns the period and (optionally) the phase and RMS residual.
struct TriangleFit {
  double period = 0, phase = 0, rms = 0, amplitude = 0;
};
inline TriangleFit fit_triangle(const std::vector<double>& t, const std::vector<double>& y,
                                double p_lo, double p_hi) {
  std::vector<double> g(t.size());
  const auto cost = [&](double period, double& best_phase, double& amp) {
    double best = 1e300;
    for (int k = 0; k < 400; ++k) {
      const double ph = k / 400.0;
      for (std::size_t i = 0; i < t.size(); ++i) {
        g[i] = fringe(t[i] / period + ph);
      }
      double a = 0, b = 0;
      const double r = fit_affine(g, y, &a, &b);
      if (r < best && b > 0) {
        best = r;
        best_phase = ph;
        amp = b;
      }
    }
    return best;
  };
  TriangleFit fit;
  double best = 1e300;
  double centre = p_lo;
  for (int k = 0; k <= 80; ++k) {
    const double p = p_lo + (p_hi - p_lo) * k / 80.0;
    double ph = 0, amp = 0;
    const double c = cost(p, ph, amp);
    if (c < best) {
      best = c;
      centre = p;
    }
  }
  double lo = centre - (p_hi - p_lo) / 80.0, hi = centre + (p_hi - p_lo) / 80.0;
  const double gr = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 40; ++it) {
    const double m1 = hi - gr * (hi - lo), m2 = lo + gr * (hi - lo);
    double ph = 0, amp = 0;
    if (cost(m1, ph, amp) < cost(m2, ph, amp)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  fit.period = 0.5 * (lo + hi);
  fit.rms = cost(fit.period, fit.phase, fit.amplitude);
  return fit;
}

}  // namespace deckhand::render::test
