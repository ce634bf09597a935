#include "vision/hmarker/hmarker_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/clock.h"

namespace deckhand::hmarker {

namespace {

double median_of(std::array<double, 32>& v, int n) {
  if (n == 0) {
    return 0;
  }
  std::sort(v.begin(), v.begin() + n);
  return n % 2
             ? v[static_cast<std::size_t>(n / 2)]
             : 0.5 * (v[static_cast<std::size_t>(n / 2 - 1)] + v[static_cast<std::size_t>(n / 2)]);
}

}  // namespace

const char* to_string(DetectPath p) noexcept {
  switch (p) {
    case DetectPath::kNone: return "none";
    case DetectPath::kTracking: return "tracking";
    case DetectPath::kCascade: return "cascade";
    case DetectPath::kFullFrame: return "full-frame";
    case DetectPath::kSmall: return "small";
    case DetectPath::kContour: return "contour";
  }
  return "?";
}

const char* to_string(Reject r) noexcept {
  switch (r) {
    case Reject::kNone: return "none";
    case Reject::kNoCandidate: return "no-candidate";
    case Reject::kPnp: return "pnp";
    case Reject::kAltitude: return "altitude";
    case Reject::kRefine: return "refine";
    case Reject::kInliers: return "inliers";
    case Reject::kEdges: return "edges";
    case Reject::kSigma: return "sigma";
    case Reject::kContrast: return "contrast";
  }
  return "?";
}

HMarkerDetector::HMarkerDetector(const CameraModel& camera, const HModel& model,
                                 const DetectorParams& params)
    : camera_(camera),
      model_(model),
      work_(model),
      base_fx_(camera.intrinsics().fx),
      params_(params),
      edlines_(camera.width(), camera.height(), params.edlines),
      cascade_(camera.width(), camera.height(), params.cascade),
      identifier_(model, params.identify),
      refiner_(camera, model, params.refine),
      segments_(params.edlines.max_segments),
      ideal_(params.edlines.max_segments),
      roi_segments_(HIdentifier::kMaxSegments),
      features_(params.edlines.max_segments),
      clusters_(64),
      candidates_(static_cast<std::size_t>(std::max(params.identify.max_hypotheses, 1)) + 4),
      contour_(camera, model, params.contour),
      contour_candidates_(6) {
  if (params.small.enabled) {
    small_ = std::make_unique<SmallMarkerSearch>(camera, model, params);
  }
}

void HMarkerDetector::set_pixel_grid(const Intrinsics& k, int width, int height,
                                     int gradient_threshold, int anchor_threshold,
                                     double max_sigma_px) noexcept {
  camera_.set_intrinsics(k);
  camera_.set_size(width, height);
  refiner_.set_pixel_grid(k, width, height);
  contour_.set_pixel_grid(k, width, height);
  edlines_.set_thresholds(gradient_threshold, anchor_threshold);
  // The refiner's edge threshold scales like EDLines' (a patch upsampled k× has k× weaker
  // derivatives per pixel; with the frame's threshold a blurred small H found no edge points).
  refiner_.set_min_gradient(params_.refine.min_gradient * gradient_threshold /
                            std::max(1, params_.edlines.gradient_threshold));
  params_.verify.max_sigma_px = max_sigma_px;
}

void HMarkerDetector::find_segments(const ImageView& grey, PixelRect roi) {
  edlines_.detect(grey, roi, segments_);
  ideal_.clear();
  const Intrinsics& k = camera_.intrinsics();
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const LineSegment& s = segments_[i];
    const auto a = camera_.undistort_pixel(s.p0);
    const auto b = camera_.undistort_pixel(s.p1);
    if (!a || !b) {
      continue;
    }
    IdealSegment q;
    q.a = {k.fx * a->x() + k.cx, k.fy * a->y() + k.cy};
    q.b = {k.fx * b->x() + k.cx, k.fy * b->y() + k.cy};
    q.length = (q.b - q.a).norm();
    if (!(q.length > 0)) {
      continue;
    }
    const Vec2 d = (q.b - q.a) / q.length;
    q.normal = {-d.y(), d.x()};
    if (q.normal.dot(s.normal) < 0) {
      q.normal = -q.normal;
    }
    q.source = static_cast<std::int32_t>(i);
    ideal_.push_back(q);
  }
}

PixelRect HMarkerDetector::predicted_h_box(const PlanarPose& pose) const {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const Vec2& v : work_.vertex) {
    const auto u = camera_.project(pose.R_CT * Vec3(v.x(), v.y(), 0) + pose.t_CT);
    if (!u) {
      return {};
    }
    x0 = std::min(x0, u->x());
    y0 = std::min(y0, u->y());
    x1 = std::max(x1, u->x());
    y1 = std::max(y1, u->y());
  }
  return PixelRect{static_cast<int>(std::floor(x0 + 0.5)), static_cast<int>(std::floor(y0 + 0.5)),
                   static_cast<int>(std::floor(x1 + 0.5)) + 1,
                   static_cast<int>(std::floor(y1 + 0.5)) + 1}
      .clipped(camera_.width(), camera_.height());
}

PixelRect HMarkerDetector::predicted_roi(const PlanarPose& pose, double extra_margin_px) const {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  auto add = [&](const Vec2& p) {
    const auto u = camera_.project(pose.R_CT * Vec3(p.x(), p.y(), 0) + pose.t_CT);
    if (u) {
      x0 = std::min(x0, u->x());
      y0 = std::min(y0, u->y());
      x1 = std::max(x1, u->x());
      y1 = std::max(y1, u->y());
    }
  };
  const double L = work_.x_lines[3], W = work_.y_lines[3];
  for (const Vec2& c : {Vec2(-L, -W), Vec2(L, -W), Vec2(L, W), Vec2(-L, W)}) {
    add(c);
  }
  if (params_.refine.use_ring && work_.has_ring()) {
    for (int k = 0; k < 16; ++k) {
      const double a = 2 * kPi * k / 16;
      add(work_.ring_outer_m * Vec2(std::cos(a), std::sin(a)));
    }
  }
  if (x1 < x0) {
    return {};
  }
  const double m = params_.roi_margin * std::max(x1 - x0, y1 - y0) + 16 + extra_margin_px;
  return PixelRect{static_cast<int>(x0 - m), static_cast<int>(y0 - m), static_cast<int>(x1 + m),
                   static_cast<int>(y1 + m)}
      .clipped(camera_.width(), camera_.height());
}

double HMarkerDetector::contrast(const ImageView& grey, const PlanarPose& pose) const {
  const double L = work_.x_lines[3], C = work_.x_lines[2], W = work_.y_lines[3],
               I = work_.y_lines[2], s = work_.stroke_m;
  std::array<double, 32> paint{}, deck{};
  int np = 0, nd = 0;
  auto value = [&](const Vec2& p, double& out) {
    const auto u = camera_.project(pose.R_CT * Vec3(p.x(), p.y(), 0) + pose.t_CT);
    if (!u || !camera_.in_image(*u, 1.0)) {
      return false;
    }
    const int x = static_cast<int>(std::lround(u->x())), y = static_cast<int>(std::lround(u->y()));
    if (x < 0 || y < 0 || x >= grey.width || y >= grey.height) {
      return false;
    }
    out = grey.row(y)[x];
    return true;
  };
  const double ym = 0.5 * (W + I);
  for (double fx : {-0.8, -0.4, 0.0, 0.4, 0.8}) {
    for (double sy : {-1.0, 1.0}) {
      double v;
      if (np < 32 && value({fx * L, sy * ym}, v)) {
        paint[static_cast<std::size_t>(np++)] = v;
      }
      if (nd < 32 && value({fx * L, sy * (W + 0.75 * s)}, v)) {
        deck[static_cast<std::size_t>(nd++)] = v;
      }
    }
  }
  for (double sx : {-1.0, 1.0}) {
    double v;
    if (np < 32 && value({0, sx * 0.5 * I}, v)) {
      paint[static_cast<std::size_t>(np++)] = v;
    }
    for (double fy : {-0.5, 0.0, 0.5}) {
      if (nd < 32 && value({sx * 0.5 * (C + L), fy * I}, v)) {
        deck[static_cast<std::size_t>(nd++)] = v;
      }
    }
    if (nd < 32 && value({sx * (L + 0.75 * s), 0.0}, v)) {
      deck[static_cast<std::size_t>(nd++)] = v;
    }
  }
  if (np < 3 || nd < 3) {
    return 0;
  }
  return work_.paint_sign() * (median_of(paint, np) - median_of(deck, nd));
}

double HMarkerDetector::paint_consistency(const ImageView& grey, const PlanarPose& pose) const {
  // A dense check of what the contrast medians sample sparsely: on a grid over the H's box, the
  // points well inside the paint must be on the paint's side of the midpoint between the two
  // medians, the points of the deck between and around the strokes on the deck's side. A
  // pattern fitted to tile joints or clutter has "deck" that is as bright as its "paint".
  const double L = work_.x_lines[3], W = work_.y_lines[3], s = work_.stroke_m;
  const double px_per_m = camera_.intrinsics().fx / std::max(pose.t_CT.z(), 1e-3);
  const double margin = std::max(0.25 * s, 1.2 / px_per_m);
  const double step = std::max({s / 2.5, 1.0 / px_per_m, (2 * L + 2 * s) / 24});
  std::array<std::uint8_t, 1024> pv{}, dv{};
  int np = 0, nd = 0;
  for (double x = -L - s + 0.5 * step; x < L + s && np < 1024 && nd < 1024; x += step) {
    for (double y = -W - s + 0.5 * step; y < W + s && np < 1024 && nd < 1024; y += step) {
      const Vec2 p(x, y);
      // Distance to the outline, approximately: the paint test at ± margin in x and y.
      const bool in = work_.inside_paint(p);
      bool clear = true;
      for (const Vec2& d : {Vec2(margin, 0), Vec2(-margin, 0), Vec2(0, margin), Vec2(0, -margin)}) {
        clear = clear && work_.inside_paint(p + d) == in;
      }
      if (!clear) {
        continue;
      }
      const auto u = camera_.project(pose.R_CT * Vec3(x, y, 0) + pose.t_CT);
      if (!u || !camera_.in_image(*u, 1.0)) {
        continue;
      }
      const int ix = static_cast<int>(std::lround(u->x())),
                iy = static_cast<int>(std::lround(u->y()));
      if (ix < 0 || iy < 0 || ix >= grey.width || iy >= grey.height) {
        continue;
      }
      (in ? pv[static_cast<std::size_t>(np++)] : dv[static_cast<std::size_t>(nd++)]) =
          grey.row(iy)[ix];
    }
  }
  if (np < 8 || nd < 8) {
    return 1.0;  // too few clear samples (a tiny H): the contrast medians decide
  }
  auto median8 = [](std::array<std::uint8_t, 1024> a, int n) {
    std::nth_element(a.begin(), a.begin() + n / 2, a.begin() + n);
    return double(a[static_cast<std::size_t>(n / 2)]);
  };
  const double mid = 0.5 * (median8(pv, np) + median8(dv, nd));
  const double sg = work_.paint_sign();
  int p_ok = 0, d_ok = 0;
  for (int i = 0; i < np; ++i) {
    p_ok += sg * (pv[static_cast<std::size_t>(i)] - mid) > 0;
  }
  for (int i = 0; i < nd; ++i) {
    d_ok += sg * (dv[static_cast<std::size_t>(i)] - mid) < 0;
  }
  // Paint may be hidden by an occluder (counted against it); the deck must look like a deck.
  const double paint_share = double(p_ok) / np, deck_share = double(d_ok) / nd;
  return std::min(paint_share / 0.6, deck_share / 0.75);
}

void HMarkerDetector::affine_test(Detection& d) const {
  // Least-squares affine map model (x, y) → normalised image of the 12 vertices.
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> Atb = Eigen::Matrix<double, 3, 2>::Zero();
  for (int i = 0; i < 12; ++i) {
    const Vec3 a(work_.vertex[static_cast<std::size_t>(i)].x(),
                 work_.vertex[static_cast<std::size_t>(i)].y(), 1.0);
    AtA += a * a.transpose();
    Atb += a * d.vertices_n[static_cast<std::size_t>(i)].transpose();
  }
  const Eigen::Matrix<double, 3, 2> X = AtA.ldlt().solve(Atb);
  Eigen::Matrix2d M;
  M << X(0, 0), X(1, 0), X(0, 1), X(1, 1);
  const double g = std::atan2(M(1, 0), M(0, 0));
  Eigen::Matrix2d Rm;
  Rm << std::cos(g), std::sin(g), -std::sin(g), std::cos(g);
  const Eigen::Matrix2d S = Rm * M;
  const double s = std::sqrt(std::abs(S.determinant()));
  if (s > 0) {
    d.affine_w = S(0, 0) / s;
    d.affine_a = S(0, 1) / s;
    d.affine_b = S(1, 0) / s;
    d.affine_h = S(1, 1) / s;
  }
}

void HMarkerDetector::use_model(const HModel& m) {
  work_ = m;
  refiner_.set_model(m);
}

namespace {

// Inliers recounted at a distance that grows with the H's size (VerifyParams::
// size_tolerance_share): the refiner counts within 1 px.
void rescore_refinement(RefineResult& a, const BoundedVector<EdgeSample>& samples, double tol) {
  if (!a.ok || !(tol > 1.0)) {
    return;
  }
  a.inliers_h = a.inliers_ring = 0;
  a.inliers_by_feature.fill(0);
  for (const EdgeSample& s : samples) {
    const bool inlier = std::abs(double(s.residual_px)) < tol;
    (s.feature < 12 ? a.inliers_h : a.inliers_ring) += inlier;
    a.inliers_by_feature[static_cast<std::size_t>(s.feature)] += inlier;
  }
}

}  // namespace

bool HMarkerDetector::finish(const ImageView& grey, const PnpResult& pnp, const DetectPrior& prior,
                             Detection& out) {
  const std::int64_t t0 = monotonic_ns();
  const double size_px =
      camera_.intrinsics().fx * work_.length_m / std::max(pnp.pose.t_CT.z(), 1e-3);
  const double tol = std::max(1.0, params_.verify.size_tolerance_share * size_px);
  RefineResult a = refiner_.refine(edlines_, pnp.pose);
  rescore_refinement(a, refiner_.samples(), tol);
  const double branch_angle =
      Eigen::AngleAxisd(pnp.pose.R_CT.transpose() * pnp.alternative.R_CT).angle();
  bool use_alt = false;
  PlanarPose alt_pose = pnp.alternative;
  if (branch_angle > deg_to_rad(0.3) && pnp.alternative.rms < 3.0 * pnp.pose.rms + 1e-12) {
    RefineResult b = refiner_.refine(edlines_, pnp.alternative);
    rescore_refinement(b, refiner_.samples(), tol);
    const double sa = a.ok ? a.inliers_h + a.inliers_ring : -1;
    const double sb = b.ok ? b.inliers_h + b.inliers_ring : -1;
    const bool tie =
        std::abs(sa - sb) <= params_.branch_tie_share * std::max(sa, sb) &&
        Eigen::AngleAxisd(a.pose.R_CT.transpose() * b.pose.R_CT).angle() > deg_to_rad(0.3);
    // Continuity by the plane normal z_T in C: the same for either labelling of the H's half
    // turn (an identification in the tracking region may number it the other way).
    const Vec3 za = a.pose.R_CT.col(2), zb = b.pose.R_CT.col(2);
    if (tie && prior.valid &&
        std::acos(std::clamp(za.dot(zb), -1.0, 1.0)) > 2 * prior.max_rotation_rad) {
      const double ca = prior.pose.R_CT.col(2).dot(za);
      const double cb = prior.pose.R_CT.col(2).dot(zb);
      use_alt = cb > ca;
      out.choice = PnpChoice::kContinuity;
    } else if (tie && prior.expected_z_T_in_C) {
      use_alt = b.pose.R_CT.col(2).dot(*prior.expected_z_T_in_C) >
                a.pose.R_CT.col(2).dot(*prior.expected_z_T_in_C);
      out.choice = PnpChoice::kGravity;
    } else {
      use_alt = sb > sa || (sb == sa && b.sigma_px < a.sigma_px);
      out.choice = tie ? PnpChoice::kUnresolved : PnpChoice::kReprojection;
    }
    if (use_alt) {
      alt_pose = a.pose;
      a = b;
    } else {
      alt_pose = b.pose;
    }
  } else {
    out.choice = pnp.choice;
  }
  out.stage_ns[5] += monotonic_ns() - t0;
  out.refine = a;
  if (!a.ok) {
    out.reject = Reject::kRefine;
    return false;
  }
  const VerifyParams& v = params_.verify;
  const double share = a.attempted_h > 0 ? double(a.inliers_h) / a.attempted_h : 0;
  const int attempted = a.attempted_h + a.attempted_ring;
  const double total_share = attempted > 0 ? double(a.inliers_h + a.inliers_ring) / attempted : 0;
  if (share < v.min_inlier_share || total_share < v.min_total_share) {
    out.reject = Reject::kInliers;
    return false;
  }
  if (a.edges_supported() < v.min_edges) {
    out.reject = Reject::kEdges;
    return false;
  }
  // The residual limit grows with the tolerance (tol^1.5: a bowed or folded large H's residual
  // scale grows faster than the inlier distance); the frame's 0.4 px below ~250 px.
  // A region whose outline already has the H's topology (the contour stage) may carry folds
  // and worn edges: up to 0.6 px.
  const double sigma_limit =
      std::max(v.max_sigma_px * tol * std::sqrt(tol), out.path == DetectPath::kContour ? 0.6 : 0.0);
  if (a.sigma_px > sigma_limit) {
    out.reject = Reject::kSigma;
    return false;
  }
  const double con = contrast(grey, a.pose);
  out.contrast_dn = con;
  // The freedom of fitted proportions is paid for by a denser check of the paint and the deck.
  if (con < v.min_contrast_dn || (work_fitted_ && paint_consistency(grey, a.pose) < 1.0)) {
    out.reject = Reject::kContrast;
    return false;
  }
  out.reject = Reject::kNone;
  out.found = true;
  out.pose = a.pose;
  out.vertex_pose = pnp.pose;
  out.alternative = alt_pose;
  out.refine = a;
  out.contrast_dn = con;
  for (int i = 0; i < 12; ++i) {
    const Vec2& m = work_.vertex[static_cast<std::size_t>(i)];
    const Vec3 P = a.pose.R_CT * Vec3(m.x(), m.y(), 0) + a.pose.t_CT;
    out.vertices_n[static_cast<std::size_t>(i)] = {P.x() / P.z(), P.y() / P.z()};
    out.vertices_px[static_cast<std::size_t>(i)] = camera_.project(P).value_or(Vec2::Zero());
  }
  affine_test(out);
  return true;
}

bool HMarkerDetector::try_candidate(const ImageView& grey, const HCandidate& cand,
                                    const DetectPrior& prior, Detection& out) {
  const std::int64_t t0 = monotonic_ns();
  const Intrinsics& k = camera_.intrinsics();
  std::array<Vec2, 12> xn{};
  for (int i = 0; i < 12; ++i) {
    const Vec2& p = cand.vertices[static_cast<std::size_t>(i)];
    xn[static_cast<std::size_t>(i)] = {(p.x() - k.cx) / k.fx, (p.y() - k.cy) / k.fy};
  }
  PnpPriors pri;
  if (prior.valid) {
    pri.previous_R_CT = &prior.pose.R_CT;
    pri.previous_max_rotation_rad = prior.max_rotation_rad;
  }
  if (prior.expected_z_T_in_C) {
    pri.expected_z_T_in_C = &*prior.expected_z_T_in_C;
  }
  PnpResult pnp = solve_planar_pnp(model_.vertex, xn, pri);
  out.stage_ns[4] += monotonic_ns() - t0;
  if (!pnp.ok || !(pnp.pose.t_CT.z() > 0)) {
    out.reject = Reject::kPnp;
    return false;
  }
  const double h = pnp.pose.t_CT.z();
  if (h < params_.min_altitude_m || h > params_.max_altitude_m) {
    out.reject = Reject::kAltitude;
    return false;
  }
  // The file's proportions are a prior: fitted with the pose where the corners say otherwise
  // (clearly: a likelihood-ratio margin, so an exact file stays exact).
  const PnpResult pnp_file = pnp;
  HModel m = model_;
  bool fitted = false;
  std::array<double, 5> err{0, 0, 0, 0, 0};
  // Only an H long enough for its proportions to show: under ~60 px (in the frame, not in an
  // upsampled patch) a few per cent of a stroke is a fraction of a pixel — the file's errors do
  // not matter there, and a fit would only turn corner noise and blur into a wrong shape and,
  // through it, a wrong range.
  const double frame_size_px = k.fx * model_.length_m / h / (k.fx / base_fx_);
  if (params_.shape.enabled && frame_size_px >= params_.shape.min_size_px) {
    const ShapeFit sf = fit_h_shape(model_, xn, pnp.pose, k.fx, params_.shape);
    const double c = params_.shape.corner_sigma_px;
    const double gain = 12.0 * (sf.rms_file_px * sf.rms_file_px - sf.rms_px * sf.rms_px) / (c * c);
    // ... and the corners fit the fitted model to about a pixel (a wrong assignment's corners
    // fit no H: its "better" shape is a distortion).
    const double size_px = k.fx * model_.length_m / h;
    const double fit_limit = std::max(1.5, 0.01 * size_px);  // folds shift corners by pixels
    if (sf.ok && gain > 16.0 && sf.rms_file_px > 0.35 && sf.rms_px <= fit_limit) {
      m = sf.model;
      fitted = true;  // measured; used only if the file's model does not verify (below)
      err[0] = sf.error[0];
      err[1] = sf.error[1];
      err[2] = sf.error[2];
      // Both branches again with the fitted model (the corners pin the pose better now).
      const PnpResult again = solve_planar_pnp(m.vertex, xn, pri);
      if (again.ok && again.pose.t_CT.z() > 0) {
        pnp = again;
      }
    }
  }
  // The ring where the file puts it, or where it is; not seen: tried as described, then
  // dropped if it is what fails.
  if (m.has_ring() && params_.refine.use_ring && params_.ring_fit) {
    const double hr = std::hypot(m.x_lines[3], m.y_lines[3]);
    const RingFit rf =
        fit_ring(grey, camera_, m, pnp.pose, std::max(1.04 * hr, 0.5 * m.ring_inner_m),
                 std::max(1.5 * m.ring_outer_m, 1.1 * hr));
    if (rf.found) {
      const double px_per_m = k.fx / h;
      const double w_file = m.ring_outer_m - m.ring_inner_m, w_fit = rf.outer_m - rf.inner_m;
      if (std::abs(rf.outer_m - m.ring_outer_m) * px_per_m >
              std::max(1.5, 0.01 * m.ring_outer_m * px_per_m) ||
          std::abs(w_fit - w_file) * px_per_m > 1.5) {
        err[3] = rf.outer_m / m.ring_outer_m - 1;
        err[4] = w_fit / w_file - 1;
        m = with_proportions(m, m.width_m, m.stroke_m, m.crossbar_m, rf.outer_m, w_fit);
      }
    }
  }
  // Attempts, first that verifies: the file's model as it is (an exact or nearly exact file
  // keeps exactly the behaviour it had); the measured proportions and ring; the same without
  // the ring — a described ring never makes a detection fail.
  const bool measured = fitted || std::abs(err[3]) > 0 || std::abs(err[4]) > 0;
  struct Attempt {
    const HModel* model;
    const PnpResult* pnp;
    bool fitted, dropped;
  };
  const HModel no_ring = with_proportions(m, m.width_m, m.stroke_m, m.crossbar_m, 0, 0);
  const bool ring_usable = m.has_ring() && params_.refine.use_ring;
  std::array<Attempt, 3> attempts{};
  int n_attempts = 0;
  attempts[static_cast<std::size_t>(n_attempts++)] = {&model_, &pnp_file, false, false};
  if (measured) {
    attempts[static_cast<std::size_t>(n_attempts++)] = {&m, &pnp, fitted, false};
  }
  if (ring_usable) {
    attempts[static_cast<std::size_t>(n_attempts++)] = {&no_ring, &pnp, fitted, true};
  }
  Detection d = out;
  Detection first = out;
  bool ok = false, dropped = false, used_fit = false;
  for (int i = 0; i < n_attempts && !ok; ++i) {
    const Attempt& at = attempts[static_cast<std::size_t>(i)];
    use_model(*at.model);
    work_fitted_ = at.fitted;
    d = out;
    d.stage_ns = i == 0 ? out.stage_ns : first.stage_ns;
    ok = finish(grey, *at.pnp, prior, d);
    if (i == 0) {
      first = d;
    } else {
      first.stage_ns = d.stage_ns;
    }
    dropped = ok && at.dropped;
    used_fit = ok && at.fitted;
  }
  if (!ok) {
    d = first;
    d.stage_ns = first.stage_ns;
  }
  if (!ok) {
    out.stage_ns = d.stage_ns;
    out.reject = d.reject;
    out.refine = d.refine;
    out.contrast_dn = d.contrast_dn;
    out.candidate = cand;
    out.vertex_pose = pnp_file.pose;
    use_model(model_);
    work_fitted_ = false;
    return false;
  }
  d.candidate = cand;
  d.shape_fitted = used_fit;
  d.ring_dropped = dropped;
  d.width_m = work_.width_m;
  d.stroke_m = work_.stroke_m;
  d.crossbar_m = work_.crossbar_m;
  d.ring_outer_m = work_.ring_outer_m;
  d.ring_width_m = work_.ring_outer_m - work_.ring_inner_m;
  if (dropped) {
    err[3] = err[4] = std::numeric_limits<double>::quiet_NaN();
  }
  d.proportion_error = err;
  out = d;
  use_model(model_);
  return true;
}

bool HMarkerDetector::try_contour(const ImageView& grey, const ThresholdResult& t,
                                  const DetectPrior& prior, Detection& r) {
  contour_.find(grey, t, contour_candidates_);
  r.contour_candidates += static_cast<std::uint32_t>(contour_candidates_.size());
  const Intrinsics& k = camera_.intrinsics();
  for (const HCandidate& cand : contour_candidates_) {
    // Gradient planes around the candidate (and its ring) for the refinement.
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    for (const Vec2& v : cand.vertices) {
      x0 = std::min(x0, v.x());
      y0 = std::min(y0, v.y());
      x1 = std::max(x1, v.x());
      y1 = std::max(y1, v.y());
    }
    const double reach = model_.has_ring() && params_.refine.use_ring
                             ? 1.6 * model_.ring_outer_m / model_.length_m
                             : 0.35;
    const double m = reach * std::max(x1 - x0, y1 - y0) + 16;
    const Vec2 c0 = camera_.normalized_to_pixel(
        camera_.distort_normalized({(x0 - k.cx) / k.fx, (y0 - k.cy) / k.fy}));
    const Vec2 c1 = camera_.normalized_to_pixel(
        camera_.distort_normalized({(x1 - k.cx) / k.fx, (y1 - k.cy) / k.fy}));
    const PixelRect roi = PixelRect{static_cast<int>(std::min(c0.x(), c1.x()) - m),
                                    static_cast<int>(std::min(c0.y(), c1.y()) - m),
                                    static_cast<int>(std::max(c0.x(), c1.x()) + m),
                                    static_cast<int>(std::max(c0.y(), c1.y()) + m)}
                              .clipped(std::min(grey.width, camera_.width()),
                                       std::min(grey.height, camera_.height()));
    if (roi.empty()) {
      continue;
    }
    edlines_.detect(grey, roi, segments_);
    ++r.identified;
    // The path is set before the attempt: finish() reads it (a contour candidate has the H's
    // topology and may carry a larger edge residual).
    r.path = DetectPath::kContour;
    if (try_candidate(grey, cand, prior, r)) {
      return true;
    }
    r.path = DetectPath::kNone;
  }
  return false;
}

const Detection& HMarkerDetector::detect(const ImageView& grey, const DetectPrior& prior) {
  result_ = Detection{};
  Detection& r = result_;
  r.reject = Reject::kNoCandidate;
  std::int64_t t = monotonic_ns();
  auto lap = [&](int stage) {
    const std::int64_t now = monotonic_ns();
    r.stage_ns[static_cast<std::size_t>(stage)] += now - t;
    t = now;
  };
  const PixelRect full = PixelRect::full(std::min(grey.width, camera_.width()),
                                         std::min(grey.height, camera_.height()));
  r.threshold = two_peak_threshold(grey, full, model_.polarity, params_.threshold);
  lap(0);
  const Intrinsics& k = camera_.intrinsics();
  Mat3 K;
  K << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  if (params_.tracking && prior.valid && small_) {
    // A small H is tracked in its own upsampled patch: at frame scale it would fail first.
    // The patch detector never tracks: the prior only breaks its IPPE ties (continuity, as
    // far as max_rotation_rad allows), so it is handed on as an acquisition prior.
    DetectPrior patch_prior = prior;
    patch_prior.acquire_with_prior = true;
    const PixelRect hbox = predicted_h_box(prior.pose);
    if (!hbox.empty() && std::max(hbox.width(), hbox.height()) < params_.small.track_below_px &&
        small_->search_region(grey, hbox, patch_prior, r, 0.3)) {
      r.path = DetectPath::kTracking;
      r.zoom = small_->stats().zoom;
      return r;
    }
  }
  if (params_.tracking && prior.valid && prior.track_region) {
    const PixelRect roi = predicted_roi(prior.pose, prior.roi_extra_margin_px);
    if (!roi.empty()) {
      find_segments(grey, roi);
      r.segments = static_cast<std::uint32_t>(ideal_.size());
      lap(1);
      Mat3 Hp;
      Hp.col(0) = prior.pose.R_CT.col(0);
      Hp.col(1) = prior.pose.R_CT.col(1);
      Hp.col(2) = prior.pose.t_CT;
      HCandidate c;
      bool ok = prior.fit_from_prior && identifier_.fit(ideal_, K * Hp, c);
      lap(3);
      if (ok && try_candidate(grey, c, prior, r)) {
        r.path = DetectPath::kTracking;
        r.identified = 1;
        return r;
      }
      identifier_.set_scale_range(0.6 * k.fx / prior.pose.t_CT.z(),
                                  1.6 * k.fx / prior.pose.t_CT.z());
      identifier_.identify(ideal_, candidates_);
      lap(3);
      for (const HCandidate& cand : candidates_) {
        ++r.identified;
        if (try_candidate(grey, cand, prior, r)) {
          r.path = DetectPath::kTracking;
          return r;
        }
      }
      t = monotonic_ns();
    }
  }
  // The full search: with the prior (altitude, continuity), or as a first frame (gravity only).
  DetectPrior first_frame;
  first_frame.expected_z_T_in_C = prior.expected_z_T_in_C;
  const DetectPrior& aq = prior.acquire_with_prior ? prior : first_frame;
  if (params_.contour.enabled) {
    // Scale-free candidates first (h_contour.h): the frame's threshold, then Otsu's when it
    // differs (uneven light moves the paint across one of them).
    const bool ok = try_contour(grey, r.threshold, aq, r);
    lap(2);
    if (ok) {
      return r;
    }
    ThresholdResult otsu = r.threshold;
    otsu.threshold_dn = otsu_threshold(grey_histogram(grey, full, params_.threshold.sample_step));
    otsu.method = ThresholdMethod::kOtsu;
    if (std::abs(otsu.threshold_dn - r.threshold.threshold_dn) >= 8) {
      const bool ok2 = try_contour(grey, otsu, aq, r);
      lap(2);
      if (ok2) {
        return r;
      }
    }
  }
  find_segments(grey, full);
  r.segments = static_cast<std::uint32_t>(ideal_.size());
  lap(1);
  features_.clear();
  for (const IdealSegment& s : ideal_) {
    features_.push_back(feature_point(s));
  }
  const double h_prior = aq.valid ? aq.pose.t_CT.z() : -1.0;
  cascade_.run({features_.data(), features_.size()}, grey, r.threshold, model_.polarity, h_prior,
               clusters_);
  r.clusters = cascade_.stats().clusters;
  r.cascade_passed = cascade_.stats().passed;
  r.roi_candidates = static_cast<std::uint32_t>(clusters_.size());
  lap(2);
  Detection best;
  double best_score = -1;
  auto examine = [&](std::span<const IdealSegment> segs, double min_scale, double max_scale) {
    identifier_.set_scale_range(min_scale, max_scale);
    identifier_.identify(segs, candidates_);
    lap(3);
    for (const HCandidate& cand : candidates_) {
      ++r.identified;
      Detection d = r;
      if (try_candidate(grey, cand, aq, d)) {
        const double score = d.refine.inliers_h + d.refine.inliers_ring;
        if (score > best_score) {
          best_score = score;
          best = d;
        }
      }
      r.stage_ns = d.stage_ns;
      r.reject = d.reject;
      r.refine = d.refine;
      r.candidate = d.candidate;
      r.vertex_pose = d.vertex_pose;
    }
    t = monotonic_ns();
  };
  int examined = 0;
  for (const ClusterCandidate& cl : clusters_) {
    if (examined++ >= params_.max_candidates) {
      break;
    }
    const double grow = 0.15 * cl.roi.width();
    roi_segments_.clear();
    for (const IdealSegment& s : ideal_) {
      const Vec2 m = s.mid();
      if (m.x() >= cl.roi.x0 - grow && m.x() <= cl.roi.x1 + grow && m.y() >= cl.roi.y0 - grow &&
          m.y() <= cl.roi.y1 + grow) {
        roi_segments_.push_back(s);
      }
    }
    examine({roi_segments_.data(), roi_segments_.size()}, 0.6 * k.fx / cl.altitude_m,
            1.6 * k.fx / cl.altitude_m);
  }
  DetectPath path = DetectPath::kCascade;
  if (best_score < 0 && params_.full_frame_fallback) {
    path = DetectPath::kFullFrame;
    // The scales the altitude limits allow, but no H shorter than 12 px (the small-marker
    // search's) nor longer than the frame's diagonal.
    const double diag = std::hypot(camera_.width(), camera_.height());
    // A cluttered large frame (paving joints, JPEG blocks) has thousands of segments, and the
    // pattern search grows with the fourth power of the lines: the longest kFullFrameSegments
    // (an H's outline is among the longest edges where it is large enough for this search;
    // smaller ones are the small-marker search's).
    std::span<const IdealSegment> segs{ideal_.data(), ideal_.size()};
    constexpr std::size_t kFullFrameSegments = 320;
    if (ideal_.size() > kFullFrameSegments) {
      // The length of the kFullFrameSegments-th longest, from a 1-px histogram; then those at
      // least that long, in their original order (deterministic).
      std::array<std::uint32_t, 1024> hist{};
      for (const IdealSegment& q : ideal_) {
        ++hist[static_cast<std::size_t>(std::clamp(static_cast<int>(q.length), 0, 1023))];
      }
      int cut = 1023;
      for (std::size_t above = 0; cut > 0; --cut) {
        above += hist[static_cast<std::size_t>(cut)];
        if (above >= kFullFrameSegments) {
          break;
        }
      }
      roi_segments_.clear();
      for (const IdealSegment& q : ideal_) {
        if (static_cast<int>(q.length) >= cut) {
          roi_segments_.push_back(q);
        }
      }
      segs = {roi_segments_.data(), roi_segments_.size()};
    }
    examine(segs, std::max(0.8 * k.fx / params_.max_altitude_m, 12.0 / model_.length_m),
            std::min(1.25 * k.fx / params_.min_altitude_m, 1.2 * diag / model_.length_m));
  }
  if (best_score >= 0) {
    best.stage_ns = r.stage_ns;
    best.segments = r.segments;
    best.identified = r.identified;
    r = best;
    r.path = path;
    return r;
  }
  if (small_ && small_->search(grey, aq, r)) {
    r.path = DetectPath::kSmall;
    r.zoom = small_->stats().zoom;
  }
  return r;
}

}  // namespace deckhand::hmarker
