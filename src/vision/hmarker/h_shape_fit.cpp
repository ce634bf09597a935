#include "vision/hmarker/h_shape_fit.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "targets/target_file.h"

namespace deckhand::hmarker {

namespace {

constexpr int kShapeParams = 9;  // ω, δt, log width, log stroke, log crossbar
using VecS = Eigen::Matrix<double, kShapeParams, 1>;
using MatS = Eigen::Matrix<double, kShapeParams, kShapeParams>;
constexpr int kResiduals = 24 + 3 + 2;
using VecR = Eigen::Matrix<double, kResiduals, 1>;

std::array<Vec2, 12> shape_vertices(double L2, double width, double stroke, double crossbar) {
  const double W = width / 2, I = W - stroke, C = crossbar / 2;
  return {Vec2{-L2, -W}, Vec2{L2, -W}, Vec2{L2, -I}, Vec2{C, -I}, Vec2{C, I},   Vec2{L2, I},
          Vec2{L2, W},   Vec2{-L2, W}, Vec2{-L2, I}, Vec2{-C, I}, Vec2{-C, -I}, Vec2{-L2, -I}};
}

struct ShapeState {
  PlanarPose pose;
  double a_w = 0, a_s = 0, a_c = 0;  // log of fitted / file
};

ShapeState apply(const ShapeState& s, const VecS& d) {
  ShapeState o;
  o.pose = perturbed(s.pose, d.head<6>());
  o.a_w = s.a_w + d(6);
  o.a_s = s.a_s + d(7);
  o.a_c = s.a_c + d(8);
  return o;
}

bool residuals(const HModel& file, const std::array<Vec2, 12>& xn, const ShapeState& s, double fx,
               const ShapeFitParams& p, VecR& r) {
  const auto v = shape_vertices(file.length_m / 2, file.width_m * std::exp(s.a_w),
                                file.stroke_m * std::exp(s.a_s), file.crossbar_m * std::exp(s.a_c));
  for (int i = 0; i < 12; ++i) {
    const Vec2& m = v[static_cast<std::size_t>(i)];
    const Vec3 P = s.pose.R_CT * Vec3(m.x(), m.y(), 0) + s.pose.t_CT;
    if (!(P.z() > 1e-9)) {
      return false;
    }
    const Vec2 e = Vec2(P.x() / P.z(), P.y() / P.z()) - xn[static_cast<std::size_t>(i)];
    r(2 * i) = fx * e.x() / p.corner_sigma_px;
    r(2 * i + 1) = fx * e.y() / p.corner_sigma_px;
  }
  const double k = std::log1p(p.prior_share);
  r(24) = s.a_w / k;
  r(25) = s.a_s / k;
  r(26) = s.a_c / k;
  const double tilt = p.tilt_prior_deg > 0 ? deg_to_rad(p.tilt_prior_deg) : 0.0;
  r(27) = tilt > 0 ? s.pose.R_CT(0, 2) / tilt : 0.0;
  r(28) = tilt > 0 ? s.pose.R_CT(1, 2) / tilt : 0.0;
  return true;
}

double data_rms_px(const VecR& r, const ShapeFitParams& p) {
  return std::sqrt(r.head<24>().squaredNorm() / 12.0) * p.corner_sigma_px;
}

}  // namespace

HModel with_proportions(const HModel& m, double width_m, double stroke_m, double crossbar_m,
                        double ring_outer_m, double ring_width_m) {
  HMarkerTarget t;
  t.length_m = m.length_m;
  t.width_m = width_m;
  t.stroke_m = stroke_m;
  t.crossbar_height_m = crossbar_m;
  t.ring_outer_radius_m = ring_outer_m > 0 && ring_width_m > 0 ? ring_outer_m : 0;
  t.ring_width_m = ring_outer_m > 0 && ring_width_m > 0 ? ring_width_m : 0;
  t.polarity = m.polarity;
  return HModel::from_target(t);
}

ShapeFit fit_h_shape(const HModel& file, const std::array<Vec2, 12>& vertices_n,
                     const PlanarPose& initial, double fx, const ShapeFitParams& params) {
  ShapeFit out;
  out.model = file;
  out.pose = initial;
  out.error.fill(std::numeric_limits<double>::quiet_NaN());
  ShapeState s;
  s.pose = initial;
  VecR r;
  if (!residuals(file, vertices_n, s, fx, params, r)) {
    return out;
  }
  out.rms_file_px = data_rms_px(r, params);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  for (int it = 0; it < params.iterations; ++it) {
    Eigen::Matrix<double, kResiduals, kShapeParams> J;
    bool ok = true;
    for (int k = 0; k < kShapeParams && ok; ++k) {
      VecS d = VecS::Zero();
      const double h = k < 3 ? 1e-6 : (k < 6 ? 1e-6 * std::max(initial.t_CT.norm(), 1e-3) : 1e-6);
      d(k) = h;
      VecR rp;
      ok = residuals(file, vertices_n, apply(s, d), fx, params, rp);
      J.col(k) = (rp - r) / h;
    }
    if (!ok) {
      break;
    }
    const MatS JtJ = J.transpose() * J;
    const VecS g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 6 && !improved; ++tries) {
      MatS A = JtJ;
      for (int k = 0; k < kShapeParams; ++k) {
        A(k, k) *= 1 + lambda;
        A(k, k) += 1e-12;
      }
      const VecS d = A.ldlt().solve(-g);
      if (!d.allFinite()) {
        break;
      }
      const ShapeState n = apply(s, d);
      VecR rn;
      if (residuals(file, vertices_n, n, fx, params, rn) && rn.squaredNorm() < cost) {
        s = n;
        r = rn;
        cost = rn.squaredNorm();
        lambda = std::max(lambda / 10, 1e-9);
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) {
      break;
    }
  }
  const double lim = std::log1p(params.max_change);
  if (std::abs(s.a_w) > lim || std::abs(s.a_s) > lim || std::abs(s.a_c) > lim) {
    return out;
  }
  const double width = file.width_m * std::exp(s.a_w), stroke = file.stroke_m * std::exp(s.a_s),
               crossbar = file.crossbar_m * std::exp(s.a_c);
  if (!(2 * stroke < width) || !(crossbar < file.length_m)) {
    return out;
  }
  out.ok = true;
  out.pose = s.pose;
  out.rms_px = data_rms_px(r, params);
  out.model = with_proportions(file, width, stroke, crossbar, file.ring_outer_m,
                               file.ring_outer_m - file.ring_inner_m);
  out.error[0] = std::expm1(s.a_w);
  out.error[1] = std::expm1(s.a_s);
  out.error[2] = std::expm1(s.a_c);
  return out;
}

RingFit fit_ring(const ImageView& grey, const CameraModel& camera, const HModel& model,
                 const PlanarPose& pose, double r_lo, double r_hi) {
  RingFit out;
  constexpr int kRays = 48;
  constexpr int kMaxSamples = 512;
  std::array<double, kRays> r_in{}, r_out{};
  const double sgn = model.paint_sign();
  const double z = std::max(pose.t_CT.z(), 1e-3);
  const double px_per_m = camera.intrinsics().fx / z;
  const double step = std::max((r_hi - r_lo) / kMaxSamples, 0.6 / px_per_m);
  const int n = std::min(kMaxSamples, static_cast<int>((r_hi - r_lo) / step) + 1);
  if (n < 8) {
    return out;
  }
  const double want_width = model.has_ring() ? model.ring_outer_m - model.ring_inner_m : 0.1 * r_lo;
  std::array<double, kMaxSamples> v{}, dv{};
  std::array<double, kRays> extent{};  // how far each ray stays in view (metres)
  for (int k = 0; k < kRays; ++k) {
    const double a = 2 * kPi * k / kRays;
    const Vec2 dir(std::cos(a), std::sin(a));
    // A ray is sampled until it leaves the image: a ring cut by the frame edge is seen on the
    // rays that stay in view long enough.
    int nk = 0;
    for (int i = 0; i < n; ++i) {
      const Vec2 X = (r_lo + i * step) * dir;
      const auto u = camera.project(pose.R_CT * Vec3(X.x(), X.y(), 0) + pose.t_CT);
      if (!u || !(u->x() >= 0) || !(u->y() >= 0) || !(u->x() <= grey.width - 2) ||
          !(u->y() <= grey.height - 2)) {
        break;
      }
      nk = i + 1;
      const int ix = static_cast<int>(u->x()), iy = static_cast<int>(u->y());
      const double fx = u->x() - ix, fy = u->y() - iy;
      const std::uint8_t* r0 = grey.row(iy);
      const std::uint8_t* r1 = grey.row(iy + 1);
      v[static_cast<std::size_t>(i)] = sgn * ((1 - fy) * ((1 - fx) * r0[ix] + fx * r0[ix + 1]) +
                                              fy * ((1 - fx) * r1[ix] + fx * r1[ix + 1]));
    }
    extent[static_cast<std::size_t>(k)] = r_lo + (nk - 1) * step;
    if (nk < 8) {
      continue;
    }
    ++out.rays;
    // Derivative over ±1 px (central difference on the samples).
    const int hw = std::max(1, static_cast<int>(std::lround(1.0 / (step * px_per_m))));
    for (int i = 0; i < nk; ++i) {
      const int a0 = std::max(0, i - hw), a1 = std::min(nk - 1, i + hw);
      dv[static_cast<std::size_t>(i)] =
          a1 > a0 ? (v[static_cast<std::size_t>(a1)] - v[static_cast<std::size_t>(a0)]) /
                        ((a1 - a0) * step * px_per_m)
                  : 0;
    }
    // The paint band: a rise (deck → paint) then a fall, as wide as a ring of 0.4–2.5× the
    // described width, the pair with the strongest weaker edge.
    double best = 0;
    int bi = -1, bj = -1;
    const int wmin = std::max(1, static_cast<int>(0.4 * want_width / step));
    const int wmax = std::max(wmin + 1, static_cast<int>(2.5 * want_width / step));
    for (int i = 1; i + 1 < nk; ++i) {
      const double rise = dv[static_cast<std::size_t>(i)];
      if (rise < 6 || rise < dv[static_cast<std::size_t>(i - 1)] ||
          rise < dv[static_cast<std::size_t>(i + 1)]) {
        continue;
      }
      for (int j = i + wmin; j <= std::min(nk - 2, i + wmax); ++j) {
        const double fall = -dv[static_cast<std::size_t>(j)];
        if (fall < 6 || fall < -dv[static_cast<std::size_t>(j - 1)] ||
            fall < -dv[static_cast<std::size_t>(j + 1)]) {
          continue;
        }
        const double score = std::min(rise, fall);
        if (score > best) {
          best = score;
          bi = i;
          bj = j;
        }
      }
    }
    if (bi < 0) {
      continue;
    }
    auto peak = [&](int i, double s) {
      const double gm = s * dv[static_cast<std::size_t>(i - 1)],
                   g0 = s * dv[static_cast<std::size_t>(i)],
                   gp = s * dv[static_cast<std::size_t>(i + 1)];
      const double den = gm - 2 * g0 + gp;
      const double off = den < 0 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0;
      return r_lo + (i + off) * step;
    };
    r_in[static_cast<std::size_t>(out.rays_seen)] = peak(bi, 1.0);
    r_out[static_cast<std::size_t>(out.rays_seen)] = peak(bj, -1.0);
    ++out.rays_seen;
  }
  if (out.rays_seen < 8) {
    return out;
  }
  auto median = [](std::array<double, kRays> a, int m) {
    std::nth_element(a.begin(), a.begin() + m / 2, a.begin() + m);
    return a[static_cast<std::size_t>(m / 2)];
  };
  const double mi = median(r_in, out.rays_seen), mo = median(r_out, out.rays_seen);
  const double tol = std::max(2.0 / px_per_m, 0.03 * mo);
  int agree = 0;
  double si = 0, so = 0;
  for (int k = 0; k < out.rays_seen; ++k) {
    if (std::abs(r_in[static_cast<std::size_t>(k)] - mi) <= tol &&
        std::abs(r_out[static_cast<std::size_t>(k)] - mo) <= tol) {
      ++agree;
      si += r_in[static_cast<std::size_t>(k)];
      so += r_out[static_cast<std::size_t>(k)];
    }
  }
  // Most rays that reach past it agree on one circle: the ring (a ring cut by the frame edge
  // has fewer such rays, not fewer agreeing).
  int reach = 0;
  for (int k = 0; k < kRays; ++k) {
    reach += extent[static_cast<std::size_t>(k)] > mo + tol;
  }
  if (agree < 8 || agree < 0.5 * reach) {
    return out;
  }
  out.found = true;
  out.inner_m = si / agree;
  out.outer_m = so / agree;
  return out;
}

}  // namespace deckhand::hmarker
