#include "vision/hmarker/hmarker_detector.h"

#include <algorithm>
#include <cmath>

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
      candidates_(static_cast<std::size_t>(std::max(params.identify.max_hypotheses, 1)) + 4) {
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
  edlines_.set_thresholds(gradient_threshold, anchor_threshold);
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
  for (const Vec2& v : model_.vertex) {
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
  const double L = model_.x_lines[3], W = model_.y_lines[3];
  for (const Vec2& c : {Vec2(-L, -W), Vec2(L, -W), Vec2(L, W), Vec2(-L, W)}) {
    add(c);
  }
  if (params_.refine.use_ring && model_.has_ring()) {
    for (int k = 0; k < 16; ++k) {
      const double a = 2 * kPi * k / 16;
      add(model_.ring_outer_m * Vec2(std::cos(a), std::sin(a)));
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
  const double L = model_.x_lines[3], C = model_.x_lines[2], W = model_.y_lines[3],
               I = model_.y_lines[2], s = model_.stroke_m;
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
  return model_.paint_sign() * (median_of(paint, np) - median_of(deck, nd));
}

void HMarkerDetector::affine_test(Detection& d) const {
  // Least-squares affine map model (x, y) → normalised image of the 12 vertices.
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> Atb = Eigen::Matrix<double, 3, 2>::Zero();
  for (int i = 0; i < 12; ++i) {
    const Vec3 a(model_.vertex[static_cast<std::size_t>(i)].x(),
                 model_.vertex[static_cast<std::size_t>(i)].y(), 1.0);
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

bool HMarkerDetector::finish(const ImageView& grey, const PnpResult& pnp, const DetectPrior& prior,
                             Detection& out) {
  const std::int64_t t0 = monotonic_ns();
  RefineResult a = refiner_.refine(edlines_, pnp.pose);
  const double branch_angle =
      Eigen::AngleAxisd(pnp.pose.R_CT.transpose() * pnp.alternative.R_CT).angle();
  bool use_alt = false;
  PlanarPose alt_pose = pnp.alternative;
  if (branch_angle > deg_to_rad(0.3) && pnp.alternative.rms < 3.0 * pnp.pose.rms + 1e-12) {
    RefineResult b = refiner_.refine(edlines_, pnp.alternative);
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
  if (a.sigma_px > v.max_sigma_px) {
    out.reject = Reject::kSigma;
    return false;
  }
  const double con = contrast(grey, a.pose);
  out.contrast_dn = con;
  if (con < v.min_contrast_dn) {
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
    const Vec2& m = model_.vertex[static_cast<std::size_t>(i)];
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
  const PnpResult pnp = solve_planar_pnp(model_.vertex, xn, pri);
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
  Detection d = out;
  if (!finish(grey, pnp, prior, d)) {
    out.stage_ns = d.stage_ns;
    out.reject = d.reject;
    out.refine = d.refine;
    out.contrast_dn = d.contrast_dn;
    out.candidate = cand;
    out.vertex_pose = pnp.pose;
    return false;
  }
  d.candidate = cand;
  out = d;
  return true;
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
    examine({ideal_.data(), ideal_.size()}, 0.8 * k.fx / params_.max_altitude_m,
            1.25 * k.fx / params_.min_altitude_m);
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
