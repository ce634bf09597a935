#include "vision/hmarker/edge_refine.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "vision/hmarker/irls.h"

namespace deckhand::hmarker {

namespace {

// Bilinear read of an int16 plane at (x, y); caller checks bounds.
inline double bilinear(const Plane<std::int16_t>& p, double x, double y) {
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const double fx = x - ix, fy = y - iy;
  const std::int16_t* r0 = p.row(iy);
  const std::int16_t* r1 = p.row(iy + 1);
  return (1 - fy) * ((1 - fx) * r0[ix] + fx * r0[ix + 1]) +
         fy * ((1 - fx) * r1[ix] + fx * r1[ix + 1]);
}

}  // namespace

EdgeRefiner::EdgeRefiner(const CameraModel& camera, const HModel& model,
                         const EdgeRefineParams& params)
    : camera_(camera), model_(model), params_(params), samples_(params.max_samples) {}

bool EdgeRefiner::sample_one(const EdLinesDetector& planes, const PlanarPose& pose, const Vec2& X_T,
                             const Vec2& inward_T, int search_px, int feature) {
  const int R = search_px;
  const Vec3 P = pose.R_CT * Vec3(X_T.x(), X_T.y(), 0.0) + pose.t_CT;
  const Vec3 P2 =
      pose.R_CT * Vec3(X_T.x() + 1e-3 * inward_T.x(), X_T.y() + 1e-3 * inward_T.y(), 0.0) +
      pose.t_CT;
  const auto u = camera_.project(P);
  const auto u2 = camera_.project(P2);
  if (!u || !u2) {
    return false;
  }
  const Vec2 dir = (*u2 - *u).normalized();
  const PixelRect roi = planes.last_roi();
  const double lo_x = roi.x0 + 3, hi_x = roi.x1 - 5, lo_y = roi.y0 + 3, hi_y = roi.y1 - 5;
  const Vec2 e0 = *u - (R + 1) * dir, e1 = *u + (R + 1) * dir;
  if (std::min(e0.x(), e1.x()) < lo_x || std::max(e0.x(), e1.x()) > hi_x ||
      std::min(e0.y(), e1.y()) < lo_y || std::max(e0.y(), e1.y()) > hi_y) {
    return false;
  }
  ++attempt_counts_[static_cast<std::size_t>(feature)];
  const double sgn = model_.paint_sign() / 16.0;  // ×128 per DN/px → Sobel DN units
  std::array<double, 33> g{};
  int kbest = 0;
  const int n = 2 * R + 1;
  for (int k = 0; k < n; ++k) {
    const Vec2 p = *u + double(k - R) * dir;
    g[static_cast<std::size_t>(k)] = sgn * (bilinear(planes.gx(), p.x(), p.y()) * dir.x() +
                                            bilinear(planes.gy(), p.x(), p.y()) * dir.y());
    if (g[static_cast<std::size_t>(k)] > g[static_cast<std::size_t>(kbest)]) {
      kbest = k;
    }
  }
  if (kbest == 0 || kbest == n - 1 || g[static_cast<std::size_t>(kbest)] < params_.min_gradient) {
    return true;  // attempted, nothing found
  }
  const double gm = g[static_cast<std::size_t>(kbest - 1)], g0 = g[static_cast<std::size_t>(kbest)],
               gp = g[static_cast<std::size_t>(kbest + 1)];
  const double den = gm - 2 * g0 + gp;
  const double off = den < 0 ? 0.5 * (gm - gp) / den : 0.0;
  const Vec2 found = *u + (double(kbest - R) + off) * dir;
  const auto xn = camera_.undistort_pixel(found);
  if (!xn) {
    return true;
  }
  EdgeSample* s = samples_.emplace();
  if (s == nullptr) {
    return true;
  }
  s->xn = *xn;
  s->scale = static_cast<float>(camera_.intrinsics().fx / P.z());
  s->weight = 1;
  s->residual_px = 0;
  s->feature = static_cast<std::int16_t>(feature);
  return true;
}

void EdgeRefiner::sample(const EdLinesDetector& planes, const PlanarPose& pose, int search_px,
                         bool with_ring, RefineResult& res) {
  const int R = search_px;
  samples_.clear();
  attempt_counts_.fill(0);
  const double s_c = camera_.intrinsics().fx / std::max(pose.t_CT.z(), 1e-3);
  double perimeter_m = 0;
  for (const HEdge& e : model_.edge) {
    perimeter_m += e.length_m;
  }
  const bool ring = with_ring && params_.use_ring && model_.has_ring();
  if (ring) {
    perimeter_m += 2 * kPi * (model_.ring_outer_m + model_.ring_inner_m);
  }
  const double spacing =
      std::max(params_.sample_spacing_px, perimeter_m * s_c / double(params_.max_samples));
  for (int i = 0; i < 12; ++i) {
    const HEdge& e = model_.edge[static_cast<std::size_t>(i)];
    const Vec2 A = model_.vertex[static_cast<std::size_t>(e.a)];
    const Vec2 B = model_.vertex[static_cast<std::size_t>(e.b)];
    const double len_px = e.length_m * s_c;
    const double usable = len_px - 2 * params_.corner_margin_px;
    if (usable <= 0) {
      continue;
    }
    const int n = static_cast<int>(usable / spacing) + 1;
    for (int k = 0; k < n; ++k) {
      const double t =
          (params_.corner_margin_px + (n == 1 ? usable / 2 : k * usable / (n - 1))) / len_px;
      sample_one(planes, pose, A + t * (B - A), -e.outward, R, i);
    }
  }
  if (ring) {
    for (int c = 0; c < 2; ++c) {
      const double r = c == 0 ? model_.ring_outer_m : model_.ring_inner_m;
      const int n = static_cast<int>(2 * kPi * r * s_c / spacing);
      for (int k = 0; k < n; ++k) {
        const double a = 2 * kPi * k / n;
        const Vec2 radial{std::cos(a), std::sin(a)};
        sample_one(planes, pose, r * radial, c == 0 ? Vec2(-radial) : radial, R,
                   c == 0 ? kFeatureRingOuter : kFeatureRingInner);
      }
    }
  }
  res.attempted_by_feature = attempt_counts_;
}

double EdgeRefiner::iterate(PlanarPose& pose, bool tukey, Mat6* info, double* sigma) {
  const Vec3 r1 = pose.R_CT.col(0), r2 = pose.R_CT.col(1), r3 = pose.R_CT.col(2);
  const Vec3& t = pose.t_CT;
  const double r3t = r3.dot(t);
  const Vec3 r3xt = r3.cross(t);
  WeightedNormalEquations<6> ne;
  for (EdgeSample& s : samples_) {
    const Vec3 d(s.xn.x(), s.xn.y(), 1.0);
    const double r3d = r3.dot(d);
    if (!(r3d > 1e-9)) {
      s.weight = 0;
      continue;
    }
    const double lam = r3t / r3d;
    const Vec3 q = lam * d - t;
    const double X = r1.dot(q), Y = r2.dot(q);
    const Vec3 dlam_dw = (r3xt * r3d - r3t * r3.cross(d)) / (r3d * r3d);
    const Vec3 dlam_dt = r3 / r3d;
    Vec6 jX, jY;
    jX.head<3>() = r1.cross(q) + r1.dot(d) * dlam_dw;
    jX.tail<3>() = r1.dot(d) * dlam_dt - r1;
    jY.head<3>() = r2.cross(q) + r2.dot(d) * dlam_dw;
    jY.tail<3>() = r2.dot(d) * dlam_dt - r2;
    double res;
    Vec6 J;
    if (s.feature < 12) {
      const HEdge& e = model_.edge[static_cast<std::size_t>(s.feature)];
      if (e.along_x) {
        res = Y - model_.y_lines[static_cast<std::size_t>(e.line)];
        J = jY;
      } else {
        res = X - model_.x_lines[static_cast<std::size_t>(e.line)];
        J = jX;
      }
    } else {
      const double rho = std::sqrt(X * X + Y * Y);
      const double r = s.feature == kFeatureRingOuter ? model_.ring_outer_m : model_.ring_inner_m;
      res = rho - r;
      J = rho > 0 ? Vec6((X * jX + Y * jY) / rho) : Vec6(Vec6::Zero());
    }
    res *= double(s.scale);
    J *= double(s.scale);
    s.weight = static_cast<float>(ne.add(J, res, tukey, params_.huber_px, params_.tukey_px));
    s.residual_px = static_cast<float>(res);
  }
  ne.done();
  if (info) {
    *info = ne.JtJ;
  }
  if (sigma) {
    *sigma = ne.sigma();
  }
  if (ne.wsum < 12) {
    return -1;
  }
  Mat6 A = ne.JtJ;
  for (int k = 0; k < 6; ++k) {
    A(k, k) += 1e-9 * std::max(A(k, k), 1e-9);
  }
  const Vec6 delta = A.ldlt().solve(-ne.Jtr);
  if (!delta.allFinite()) {
    return -1;
  }
  pose = perturbed(pose, delta);
  return delta.head<3>().norm() + delta.tail<3>().norm() / std::max(t.z(), 1e-3);
}

RefineResult EdgeRefiner::refine(const EdLinesDetector& planes, const PlanarPose& initial) {
  RefineResult res;
  res.pose = initial;
  const int searches[3] = {params_.search_px, params_.ring_search_px, 2};
  for (int round = 0; round < 3; ++round) {
    sample(planes, res.pose, searches[round], round > 0, res);
    if (samples_.size() < 12) {
      return res;
    }
    for (int it = 0; it < params_.iterations; ++it) {
      const double step = iterate(res.pose, round > 0 || it >= 2, nullptr, nullptr);
      if (step < 0) {
        return res;
      }
      if (step < 1e-9) {
        break;
      }
    }
  }
  // Final weights, residuals and information at the solution (no update).
  PlanarPose probe = res.pose;
  Mat6 info;
  double sigma = 0;
  iterate(probe, true, &info, &sigma);
  res.information = info;
  res.sigma_px = sigma;
  res.inliers_by_feature.fill(0);
  for (const EdgeSample& s : samples_) {
    const bool inlier = std::abs(double(s.residual_px)) < 1.0;
    if (s.feature < 12) {
      ++res.samples_h;
      res.inliers_h += inlier;
    } else {
      ++res.samples_ring;
      res.inliers_ring += inlier;
    }
    res.inliers_by_feature[static_cast<std::size_t>(s.feature)] += inlier;
  }
  for (int f = 0; f < kFeatureCount; ++f) {
    (f < 12 ? res.attempted_h : res.attempted_ring) +=
        res.attempted_by_feature[static_cast<std::size_t>(f)];
  }
  res.ok = res.inliers_h >= 12;
  return res;
}

}  // namespace deckhand::hmarker
