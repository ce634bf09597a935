#include "vision/hmarker/ring_cue.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "vision/hmarker/irls.h"

namespace deckhand::hmarker {

namespace {

constexpr int kBins = 72;           // 5° bins of the perimeter for the coverage check
constexpr int kMaxHalfWindow = 60;  // the profile buffer's bound on the search half-window

// Bilinear read of a GREY view at (x, y); the caller keeps (x, y) within [0, w−2] × [0, h−2].
inline double bilinear(const ImageView& g, double x, double y) {
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const double fx = x - ix, fy = y - iy;
  const std::uint8_t* r0 = g.row(iy) + ix;
  const std::uint8_t* r1 = g.row(iy + 1) + ix;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

// SplitMix64: a fixed-seed integer generator, so RANSAC draws the same samples on every build
// and architecture (no <random> distributions, whose output is implementation-defined).
struct SplitMix64 {
  std::uint64_t s;
  std::uint64_t next() noexcept {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) noexcept { return static_cast<std::size_t>(next() % n); }
};

double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// C ← T with the circle's centre and normal and the x_T direction of `prior` projected onto
// the new plane (a circle says nothing about the heading).
PlanarPose pose_from_circle(const CirclePose& c, const PlanarPose& prior) {
  const Vec3 n = c.normal.normalized();
  Vec3 x = prior.R_CT.col(0);
  x -= x.dot(n) * n;
  if (x.norm() < 1e-6) {
    x = prior.R_CT.col(1).cross(n);
  }
  x.normalize();
  PlanarPose p;
  p.R_CT.col(0) = x;
  p.R_CT.col(1) = n.cross(x);
  p.R_CT.col(2) = n;
  p.t_CT = c.centre;
  return p;
}

}  // namespace

const char* to_string(RingReject r) noexcept {
  switch (r) {
    case RingReject::kNone: return "none";
    case RingReject::kNoRing: return "no-ring";
    case RingReject::kPoints: return "points";
    case RingReject::kEllipse: return "ellipse";
    case RingReject::kConic: return "conic";
    case RingReject::kRefine: return "refine";
    case RingReject::kCoverage: return "coverage";
    case RingReject::kSpan: return "span";
    case RingReject::kRms: return "rms";
    case RingReject::kPrior: return "prior";
  }
  return "?";
}

Mat3 conic_matrix(const ConicCoeffs& c) noexcept {
  Mat3 Q;
  Q << c(0), c(1) / 2, c(3) / 2, c(1) / 2, c(2), c(4) / 2, c(3) / 2, c(4) / 2, c(5);
  return Q;
}

std::optional<ConicCoeffs> fit_ellipse_direct(std::span<const Vec2> points,
                                              std::span<const double> weights) {
  auto weight = [&](std::size_t i) { return weights.empty() ? 1.0 : weights[i]; };
  // Centre and scale the points: the scatter matrices of raw normalised coordinates (|x| ~ 0.1)
  // span many orders of magnitude between x⁴ and 1.
  double sw = 0;
  Vec2 m = Vec2::Zero();
  int count = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double w = weight(i);
    if (w > 0) {
      sw += w;
      m += w * points[i];
      ++count;
    }
  }
  if (count < 5) {
    return std::nullopt;
  }
  m /= sw;
  double spread = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double w = weight(i);
    if (w > 0) {
      spread += w * (points[i] - m).norm();
    }
  }
  spread /= sw;
  if (!(spread > 0)) {
    return std::nullopt;
  }
  const double k = 1 / spread;
  Mat3 S1 = Mat3::Zero(), S2 = Mat3::Zero(), S3 = Mat3::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double w = weight(i);
    if (!(w > 0)) {
      continue;
    }
    const Vec2 q = k * (points[i] - m);
    const Vec3 d1(q.x() * q.x(), q.x() * q.y(), q.y() * q.y());
    const Vec3 d2(q.x(), q.y(), 1.0);
    S1 += w * d1 * d1.transpose();
    S2 += w * d1 * d2.transpose();
    S3 += w * d2 * d2.transpose();
  }
  // Halíř & Flusser: eliminate the linear part (a2 = T a1), then the 3×3 generalised eigen
  // problem of the quadratic part under the ellipse constraint 4ac − b² = 1.
  const double det3 = S3.determinant();
  if (!(std::abs(det3) > 1e-12 * std::pow(S3.trace(), 3))) {
    return std::nullopt;  // collinear points
  }
  const Mat3 T = -S3.inverse() * S2.transpose();
  const Mat3 M = S1 + S2 * T;
  Mat3 Mc;
  Mc.row(0) = M.row(2) / 2;
  Mc.row(1) = -M.row(1);
  Mc.row(2) = M.row(0) / 2;
  const Eigen::EigenSolver<Mat3> es(Mc);
  if (es.info() != Eigen::Success) {
    return std::nullopt;
  }
  int best = -1;
  double best_cond = 0;
  for (int j = 0; j < 3; ++j) {
    const Vec3 v = es.eigenvectors().col(j).real();
    const double cond = 4 * v(0) * v(2) - v(1) * v(1);
    // Exactly one eigenvector satisfies the constraint in exact arithmetic; with rounding the
    // others can come out barely positive, so take the clearest.
    if (cond > best_cond) {
      best_cond = cond;
      best = j;
    }
  }
  if (best < 0) {
    return std::nullopt;
  }
  const Vec3 a1 = es.eigenvectors().col(best).real();
  const Vec3 a2 = T * a1;
  ConicCoeffs cn;
  cn << a1, a2;
  // Back to the input coordinates: q = k (p − m), so Q = Nᵀ Q_q N with N the normalisation.
  Mat3 N;
  N << k, 0, -k * m.x(), 0, k, -k * m.y(), 0, 0, 1;
  const Mat3 Q = N.transpose() * conic_matrix(cn) * N;
  ConicCoeffs c;
  c << Q(0, 0), 2 * Q(0, 1), Q(1, 1), 2 * Q(0, 2), 2 * Q(1, 2), Q(2, 2);
  const double norm = c.norm();
  if (!(norm > 0) || !c.allFinite()) {
    return std::nullopt;
  }
  return ConicCoeffs(c / norm);
}

double sampson_distance(const Mat3& Q, const Vec2& p) noexcept {
  const Vec3 x(p.x(), p.y(), 1.0);
  const Vec3 Qx = Q * x;
  const double g = 2 * Qx.head<2>().norm();
  return g > 0 ? std::abs(x.dot(Qx)) / g : std::numeric_limits<double>::infinity();
}

std::optional<std::array<CirclePose, 2>> circle_poses_from_conic(const Mat3& Q_in, double radius) {
  // The rays through the ellipse form the cone Xᵀ Q X = 0. In Q's eigenframe, with eigenvalues
  // λ1 ≥ λ2 > 0 > λ3, λ1x² + λ2y² + λ3z² = λ2|X|² + (λ1−λ2)x² − (λ2−λ3)z², and the planes
  // √(λ1−λ2) x ± √(λ2−λ3) z = const cut it in circles (the product term is constant on them):
  // the two normals (±√(λ1−λ2), 0, √(λ2−λ3)) / √(λ1−λ3). The distance that gives the known radius
  // is d = r λ2 / √(−λ1 λ3), the centre (d / (λ2 √(λ1−λ3))) (±√(λ1−λ2) λ3, 0, √(λ2−λ3) λ1).
  Mat3 Q = 0.5 * (Q_in + Q_in.transpose());
  Eigen::SelfAdjointEigenSolver<Mat3> es(Q);
  if (es.info() != Eigen::Success) {
    return std::nullopt;
  }
  Vec3 L = es.eigenvalues();
  Mat3 V = es.eigenvectors();
  if (L(1) < 0) {  // two negative: the same cone with the opposite sign
    Q = -Q;
    es.compute(Q);
    L = es.eigenvalues();
    V = es.eigenvectors();
  }
  const double l1 = L(2), l2 = L(1), l3 = L(0);
  const double scale = std::max(std::abs(l1), std::abs(l3));
  if (!(l3 < 0) || !(l2 > 1e-12 * scale)) {
    return std::nullopt;  // not a real ellipse's cone
  }
  const double a = std::sqrt(std::max(l1 - l2, 0.0));
  const double b = std::sqrt(l2 - l3);
  const double s = std::sqrt(l1 - l3);
  const double d = radius * l2 / std::sqrt(-l1 * l3);
  std::array<CirclePose, 2> out;
  for (int k = 0; k < 2; ++k) {
    const double sg = k == 0 ? 1.0 : -1.0;
    const Vec3 n_e(sg * a / s, 0.0, b / s);
    const Vec3 c_e = d / (l2 * s) * Vec3(sg * a * l3, 0.0, b * l1);
    Vec3 n = V.col(2) * n_e(0) + V.col(1) * n_e(1) + V.col(0) * n_e(2);
    Vec3 c = V.col(2) * c_e(0) + V.col(1) * c_e(1) + V.col(0) * c_e(2);
    if (c.z() < 0) {  // the eigenvectors' signs are arbitrary: the circle is in front
      c = -c;
      n = -n;
    }
    if (n.dot(c) < 0) {
      n = -n;  // away from the camera, as z_T
    }
    out[static_cast<std::size_t>(k)] = {c, n.normalized()};
  }
  return out;
}

RingCue::RingCue(const CameraModel& camera, const HModel& model, const RingCueParams& params)
    : camera_(camera), model_(model), params_(params) {
  params_.max_search_px = std::clamp(params_.max_search_px, 1, kMaxHalfWindow);
  params_.min_search_px = std::clamp(params_.min_search_px, 1, params_.max_search_px);
  params_.fine_search_px = std::clamp(params_.fine_search_px, 1, kMaxHalfWindow);
  params_.max_normals = std::max(params_.max_normals, 16);
  // Up to two peaks per normal in the wide search.
  const auto per_circle = static_cast<std::size_t>(2 * params_.max_normals);
  points_ = BoundedVector<EdgePoint>(2 * per_circle);
  for (int c = 0; c < 2; ++c) {
    xy_[static_cast<std::size_t>(c)] = BoundedVector<Vec2>(per_circle);
    w_[static_cast<std::size_t>(c)] = BoundedVector<double>(per_circle);
    idx_[static_cast<std::size_t>(c)] = BoundedVector<std::uint32_t>(per_circle);
  }
}

bool RingCue::search_one(const ImageView& grey, const PlanarPose& pose, double r,
                         const Vec2& radial, int circle, int half_window, int max_peaks) {
  // Into the paint: inward across the outer edge, outward across the inner one.
  const Vec2 into_paint = circle == 0 ? Vec2(-radial) : radial;
  const Vec2 X = r * radial;
  const Vec3 P = pose.R_CT * Vec3(X.x(), X.y(), 0.0) + pose.t_CT;
  const Vec2 X2 = X + 1e-3 * into_paint;
  const Vec3 P2 = pose.R_CT * Vec3(X2.x(), X2.y(), 0.0) + pose.t_CT;
  const auto u = camera_.project(P);
  const auto u2 = camera_.project(P2);
  if (!u || !u2 || !((*u2 - *u).norm() > 0)) {
    return false;
  }
  const Vec2 dir = (*u2 - *u).normalized();
  const Vec2 tan(-dir.y(), dir.x());
  const int R = half_window;
  // The whole profile (±(R+1) along, ±1 across) must be readable.
  const double lo_x = 0, hi_x = grey.width - 2.001, lo_y = 0, hi_y = grey.height - 2.001;
  for (const Vec2& e : {Vec2(*u - (R + 1.5) * dir), Vec2(*u + (R + 1.5) * dir)}) {
    for (const double o : {-1.0, 1.0}) {
      const Vec2 p = e + o * tan;
      if (p.x() < lo_x || p.x() > hi_x || p.y() < lo_y || p.y() > hi_y) {
        return false;
      }
    }
  }
  ++attempted_[static_cast<std::size_t>(circle)];
  // Profile averaged over three parallel lines (noise), then the central difference.
  std::array<double, 2 * kMaxHalfWindow + 3> prof{};
  const int n = 2 * R + 3;
  for (int k = 0; k < n; ++k) {
    const Vec2 p = *u + double(k - R - 1) * dir;
    prof[static_cast<std::size_t>(k)] =
        (bilinear(grey, p.x() - tan.x(), p.y() - tan.y()) + bilinear(grey, p.x(), p.y()) +
         bilinear(grey, p.x() + tan.x(), p.y() + tan.y())) /
        3;
  }
  const double sgn = model_.paint_sign() / 2;
  std::array<double, 2 * kMaxHalfWindow + 1> g{};
  const int m = 2 * R + 1;
  for (int k = 0; k < m; ++k) {
    g[static_cast<std::size_t>(k)] =
        sgn * (prof[static_cast<std::size_t>(k + 2)] - prof[static_cast<std::size_t>(k)]);
  }
  // The strongest local maxima with the paint's polarity (two in the wide search: an occluder's
  // or clutter's edge may beat the ring's on this normal; RANSAC sorts them out).
  std::array<int, 2> best{-1, -1};
  for (int k = 1; k + 1 < m; ++k) {
    const double v = g[static_cast<std::size_t>(k)];
    if (v < params_.min_gradient || v < g[static_cast<std::size_t>(k - 1)] ||
        v <= g[static_cast<std::size_t>(k + 1)]) {
      continue;
    }
    if (best[0] < 0 || v > g[static_cast<std::size_t>(best[0])]) {
      best[1] = best[0];
      best[0] = k;
    } else if (best[1] < 0 || v > g[static_cast<std::size_t>(best[1])]) {
      best[1] = k;
    }
  }
  for (int j = 0; j < max_peaks; ++j) {
    const int kb = best[static_cast<std::size_t>(j)];
    if (kb < 0) {
      break;
    }
    const double gm = g[static_cast<std::size_t>(kb - 1)], g0 = g[static_cast<std::size_t>(kb)],
                 gp = g[static_cast<std::size_t>(kb + 1)];
    const double den = gm - 2 * g0 + gp;
    const double off = den < 0 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0;
    const Vec2 found = *u + (double(kb - R) + off) * dir;
    const auto xn = camera_.undistort_pixel(found);
    if (!xn) {
      continue;
    }
    EdgePoint* ep = points_.emplace();
    if (ep == nullptr) {
      return true;
    }
    ep->xn = *xn;
    ep->scale = static_cast<float>(camera_.intrinsics().fx / P.z());
    ep->residual_px = 0;
    ep->weight = 0;
    ep->circle = static_cast<std::uint8_t>(circle);
    ep->inlier = false;
  }
  return true;
}

void RingCue::search(const ImageView& grey, const PlanarPose& pose, bool wide) {
  points_.clear();
  attempted_.fill(0);
  const double s_c = camera_.intrinsics().fx / std::max(pose.t_CT.z(), 1e-3);
  for (int c = 0; c < 2; ++c) {
    const double r = c == 0 ? model_.ring_outer_m : model_.ring_inner_m;
    const double r_px = r * s_c;
    const int n = std::clamp(static_cast<int>(2 * kPi * r_px / params_.sample_spacing_px), 16,
                             params_.max_normals);
    const int half = wide
                         ? std::clamp(static_cast<int>(std::lround(params_.search_fraction * r_px)),
                                      params_.min_search_px, params_.max_search_px)
                         : params_.fine_search_px;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * kPi * (k + 0.5) / n;
      search_one(grey, pose, r, Vec2(std::cos(a), std::sin(a)), c, half, wide ? 2 : 1);
    }
  }
  for (int c = 0; c < 2; ++c) {
    xy_[static_cast<std::size_t>(c)].clear();
    w_[static_cast<std::size_t>(c)].clear();
    idx_[static_cast<std::size_t>(c)].clear();
  }
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const auto c = static_cast<std::size_t>(points_[i].circle);
    xy_[c].push_back(points_[i].xn);
    w_[c].push_back(0.0);
    idx_[c].push_back(static_cast<std::uint32_t>(i));
  }
}

std::optional<ConicCoeffs> fit_ellipse_ransac(std::span<const Vec2> points, double threshold,
                                              int iterations, std::uint64_t seed,
                                              std::size_t min_inliers, std::span<double> inlier) {
  const std::size_t N = points.size();
  if (N < std::max<std::size_t>(min_inliers, 5) || inlier.size() < N) {
    return std::nullopt;
  }
  auto count_inliers = [&](const Mat3& Q) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < N; ++i) {
      k += sampson_distance(Q, points[i]) < threshold;
    }
    return k;
  };
  // One point from each fifth of the list: five neighbours fix an ellipse very poorly.
  SplitMix64 rng{seed};
  std::size_t best_n = 0;
  Mat3 best_Q = Mat3::Zero();
  for (int it = 0; it < iterations; ++it) {
    std::array<Vec2, 5> sample;
    for (std::size_t j = 0; j < 5; ++j) {
      const std::size_t lo = j * N / 5, hi = (j + 1) * N / 5;
      sample[j] = points[lo + rng.below(std::max<std::size_t>(hi - lo, 1))];
    }
    const auto conic = fit_ellipse_direct(sample);
    if (!conic) {
      continue;
    }
    const Mat3 Q = conic_matrix(*conic);
    const std::size_t n = count_inliers(Q);
    if (n > best_n) {
      best_n = n;
      best_Q = Q;
      if (10 * n >= 9 * N) {
        break;  // nearly all points agree: more draws cannot do better
      }
    }
  }
  if (best_n < min_inliers) {
    return std::nullopt;
  }
  // Refit on the consensus, twice (the refit's inliers can grow).
  std::optional<ConicCoeffs> fit;
  const std::span<const double> w(inlier.data(), N);
  for (int round = 0; round < 2; ++round) {
    for (std::size_t i = 0; i < N; ++i) {
      inlier[i] = sampson_distance(best_Q, points[i]) < threshold ? 1.0 : 0.0;
    }
    fit = fit_ellipse_direct(points, w);
    if (!fit) {
      return std::nullopt;
    }
    best_Q = conic_matrix(*fit);
  }
  std::size_t n_in = 0;
  for (std::size_t i = 0; i < N; ++i) {
    inlier[i] = sampson_distance(best_Q, points[i]) < threshold ? 1.0 : 0.0;
    n_in += inlier[i] > 0;
  }
  if (n_in < min_inliers) {
    return std::nullopt;
  }
  return fit;
}

int choose_circle(const std::array<CirclePose, 2>& sols, const Vec3& prior_normal,
                  const Vec3* expected_z_T_in_C, double ambiguity_rad, RingChoice* choice) {
  const double a0 = angle_between(sols[0].normal, prior_normal);
  const double a1 = angle_between(sols[1].normal, prior_normal);
  if (expected_z_T_in_C != nullptr && std::abs(a0 - a1) < ambiguity_rad) {
    if (choice) {
      *choice = RingChoice::kGravity;
    }
    return angle_between(sols[0].normal, *expected_z_T_in_C) <=
                   angle_between(sols[1].normal, *expected_z_T_in_C)
               ? 0
               : 1;
  }
  if (choice) {
    *choice = RingChoice::kContinuity;
  }
  return a0 <= a1 ? 0 : 1;
}

bool RingCue::ransac(int circle, ConicCoeffs& best_conic) {
  const auto c = static_cast<std::size_t>(circle);
  const std::size_t N = xy_[c].size();
  const auto fit = fit_ellipse_ransac(std::span<const Vec2>(xy_[c].data(), N),
                                      params_.ransac_threshold_px / camera_.intrinsics().fx,
                                      params_.ransac_iterations, 0x5EED0000ull + c,
                                      static_cast<std::size_t>(std::max(params_.min_points, 5)),
                                      std::span<double>(w_[c].data(), N));
  if (!fit) {
    return false;
  }
  for (std::size_t i = 0; i < N; ++i) {
    points_[idx_[c][i]].inlier = w_[c][i] > 0;
  }
  best_conic = *fit;
  return true;
}

double RingCue::refine(PlanarPose& pose, int iterations, Mat5* info, double* sigma) {
  // Distances on the target plane, in pixels, of the back-projected edge points from their
  // circle; parameters (u1, u2, δt) — rotation about the in-plane axes and translation. The
  // rotation about the normal changes no distance and is left out (yaw is not observable).
  double last_step = -1;
  for (int it = 0; it <= iterations; ++it) {
    const bool final_pass = it == iterations;
    const bool tukey = it >= 2;
    const Vec3 r1 = pose.R_CT.col(0), r2 = pose.R_CT.col(1), r3 = pose.R_CT.col(2);
    const Vec3& t = pose.t_CT;
    const double r3t = r3.dot(t);
    const Vec3 r3xt = r3.cross(t);
    WeightedNormalEquations<5> ne;
    for (EdgePoint& s : points_) {
      if (!s.inlier) {
        s.weight = 0;
        continue;
      }
      const Vec3 d(s.xn.x(), s.xn.y(), 1.0);
      const double r3d = r3.dot(d);
      if (!(r3d > 1e-9) || !(r3t > 0)) {
        s.weight = 0;
        continue;
      }
      const double lam = r3t / r3d;
      const Vec3 q = lam * d - t;
      const double X = r1.dot(q), Y = r2.dot(q);
      const double rho = std::sqrt(X * X + Y * Y);
      if (!(rho > 0)) {
        s.weight = 0;
        continue;
      }
      const Vec3 dlam_dw = (r3xt * r3d - r3t * r3.cross(d)) / (r3d * r3d);
      const Vec3 dlam_dt = r3 / r3d;
      const Vec3 jXw = r1.cross(q) + r1.dot(d) * dlam_dw;
      const Vec3 jXt = r1.dot(d) * dlam_dt - r1;
      const Vec3 jYw = r2.cross(q) + r2.dot(d) * dlam_dw;
      const Vec3 jYt = r2.dot(d) * dlam_dt - r2;
      const Vec3 jw = (X * jXw + Y * jYw) / rho;
      const Vec3 jt = (X * jXt + Y * jYt) / rho;
      const double radius = s.circle == 0 ? model_.ring_outer_m : model_.ring_inner_m;
      const double sc = s.scale;
      const double res = (rho - radius) * sc;
      Vec5 J;
      J << jw.dot(r1), jw.dot(r2), jt;
      J *= sc;
      s.weight = static_cast<float>(ne.add(J, res, tukey, params_.huber_px, params_.tukey_px));
      s.residual_px = static_cast<float>(res);
    }
    ne.done();
    if (final_pass) {
      if (info) {
        *info = ne.JtJ;
      }
      if (sigma) {
        *sigma = ne.sigma();
      }
      return ne.wsum >= 12 ? std::max(last_step, 0.0) : -1;
    }
    if (ne.wsum < 12) {
      return -1;
    }
    Mat5 A = ne.JtJ;
    for (int k = 0; k < 5; ++k) {
      A(k, k) += 1e-9 * std::max(A(k, k), 1e-9);
    }
    const Vec5 delta = A.ldlt().solve(-ne.Jtr);
    if (!delta.allFinite()) {
      return -1;
    }
    Vec6 d6;
    d6.head<3>() = delta(0) * r1 + delta(1) * r2;
    d6.tail<3>() = delta.tail<3>();
    pose = perturbed(pose, d6);
    last_step = delta.head<2>().norm() + delta.tail<3>().norm() / std::max(t.z(), 1e-3);
  }
  return last_step;
}

void RingCue::support(const PlanarPose& pose, RingCueResult& res) const {
  std::array<bool, kBins> bin{};
  const Vec3 r1 = pose.R_CT.col(0), r2 = pose.R_CT.col(1), r3 = pose.R_CT.col(2);
  const double r3t = r3.dot(pose.t_CT);
  double r2sum = 0;
  int n = 0;
  for (const EdgePoint& s : points_) {
    if (!s.inlier) {
      continue;
    }
    ++n;
    r2sum += double(s.residual_px) * double(s.residual_px);
    (s.circle == 0 ? res.inliers_outer : res.inliers_inner) += 1;
    const Vec3 d(s.xn.x(), s.xn.y(), 1.0);
    const Vec3 q = (r3t / r3.dot(d)) * d - pose.t_CT;
    double a = std::atan2(r2.dot(q), r1.dot(q));
    if (a < 0) {
      a += 2 * kPi;
    }
    bin[static_cast<std::size_t>(std::min(kBins - 1, static_cast<int>(a / (2 * kPi) * kBins)))] =
        true;
  }
  res.rms_px = n > 0 ? std::sqrt(r2sum / n) : 0;
  int supported = 0;
  for (const bool b : bin) {
    supported += b;
  }
  res.coverage = double(supported) / kBins;
  // Span: the full turn minus the longest run of empty bins (circularly).
  int longest = 0;
  if (supported == 0) {
    longest = kBins;
  } else {
    int start = 0;
    while (!bin[static_cast<std::size_t>(start)]) {
      ++start;
    }
    int run = 0;
    for (int k = 1; k <= kBins; ++k) {
      if (bin[static_cast<std::size_t>((start + k) % kBins)]) {
        run = 0;
      } else {
        longest = std::max(longest, ++run);
      }
    }
  }
  res.span_rad = 2 * kPi * double(kBins - longest) / kBins;
}

const RingCueResult& RingCue::find(const ImageView& grey, const PlanarPose& prior,
                                   const Vec3* expected_z_T_in_C) {
  result_ = RingCueResult{};
  RingCueResult& res = result_;
  if (!model_.has_ring()) {
    res.reject = RingReject::kNoRing;
    return res;
  }
  // 1–2: wide search around the prediction, an ellipse per edge circle.
  search(grey, prior, true);
  ConicCoeffs conic_outer, conic_inner;
  const bool outer = ransac(0, conic_outer);
  const bool inner = ransac(1, conic_inner);
  if (!outer && !inner) {
    res.reject = points_.size() < static_cast<std::size_t>(params_.min_points)
                     ? RingReject::kPoints
                     : RingReject::kEllipse;
    return res;
  }
  // 3: the circle's two poses from the better-supported conic (the outer one when it fitted:
  // larger, so better conditioned).
  const auto sols = outer ? circle_poses_from_conic(conic_matrix(conic_outer), model_.ring_outer_m)
                          : circle_poses_from_conic(conic_matrix(conic_inner), model_.ring_inner_m);
  if (!sols) {
    res.reject = RingReject::kConic;
    return res;
  }
  const Vec3 n_prior = prior.R_CT.col(2);
  const int pick =
      choose_circle(*sols, n_prior, expected_z_T_in_C, params_.ambiguity_rad, &res.choice);
  res.circle = (*sols)[static_cast<std::size_t>(pick)];
  res.alternative = (*sols)[static_cast<std::size_t>(1 - pick)];
  PlanarPose pose = pose_from_circle(res.circle, prior);
  // 4: refine on the consensus of both circles, search again narrowly from the result (points
  // the first search missed or mislabelled), refine on those.
  if (refine(pose, params_.iterations, nullptr, nullptr) < 0) {
    res.reject = RingReject::kRefine;
    return res;
  }
  search(grey, pose, false);
  for (EdgePoint& s : points_) {
    s.inlier = true;
  }
  double sigma = 0;
  Mat5 info;
  if (refine(pose, params_.iterations, &info, &sigma) < 0) {
    res.reject = RingReject::kRefine;
    return res;
  }
  for (EdgePoint& s : points_) {
    s.inlier = s.inlier && s.weight > 0 && std::abs(double(s.residual_px)) < params_.inlier_px;
  }
  res.pose = pose;
  res.information = info;
  res.sigma_px = sigma;
  res.points = static_cast<int>(points_.size());
  res.attempted_outer = attempted_[0];
  res.attempted_inner = attempted_[1];
  // 5: checks.
  support(pose, res);
  if (res.inliers_outer + res.inliers_inner < params_.min_points) {
    res.reject = RingReject::kPoints;
    return res;
  }
  if (res.coverage < params_.min_coverage) {
    res.reject = RingReject::kCoverage;
    return res;
  }
  if (res.span_rad < params_.min_span_rad) {
    res.reject = RingReject::kSpan;
    return res;
  }
  if (res.rms_px > params_.max_rms_px) {
    res.reject = RingReject::kRms;
    return res;
  }
  const double range = pose.t_CT.norm(), range_prior = prior.t_CT.norm();
  const double ratio = range / std::max(range_prior, 1e-6);
  if (ratio > params_.max_range_ratio || ratio < 1 / params_.max_range_ratio ||
      (pose.t_CT - prior.t_CT).norm() > params_.max_shift_share * range_prior ||
      (pose.t_CT - prior.t_CT).norm() >
          limit_shift_m_ + prior.t_CT.norm() * std::min(limit_rotation_rad_, kPi) ||
      angle_between(pose.R_CT.col(2), n_prior) > params_.max_normal_change_rad ||
      angle_between(pose.R_CT.col(2), n_prior) > limit_rotation_rad_) {
    res.reject = RingReject::kPrior;
    return res;
  }
  res.ok = true;
  return res;
}

}  // namespace deckhand::hmarker
