#include "vision/hmarker/hmarker_settings.h"

#include <sstream>

#include "core/number_text.h"

namespace deckhand::hmarker {

const char* to_string(HMarkerMode m) noexcept {
  return m == HMarkerMode::kCorners ? "corners" : "lines";
}

namespace {

CascadeCurve read_curve(TableReader& t, std::string_view key, const CascadeCurve& fallback) {
  if (!t.has(key)) {
    return fallback;
  }
  const auto v = t.numbers(key, 3, 3, -1e6, 1e6);
  return {v[0], v[1], v[2]};
}

}  // namespace

CascadeParams read_cascade_params(TableReader& t) {
  CascadeParams p;
  p.min_pts = static_cast<int>(t.integer_or("min_pts", p.min_pts, 2, 100));
  p.eps_px = read_curve(t, "eps_px", p.eps_px);
  p.points = read_curve(t, "points", p.points);
  p.points_delta = t.number_or("points_delta", p.points_delta, 0.0, 1e4);
  p.roi_px = read_curve(t, "roi_px", p.roi_px);
  p.white_ratio = t.number_or("white_ratio", p.white_ratio, 0.0, 1.0);
  p.white_delta = t.number_or("white_delta", p.white_delta, 0.0, 1.0);
  p.in_roi_share = t.number_or("in_roi_share", p.in_roi_share, 0.0, 1.0);
  p.min_junctions = static_cast<int>(t.integer_or("min_junctions", p.min_junctions, 0, 12));
  p.local_threshold = t.boolean_or("local_threshold", p.local_threshold);
  if (t.has("altitude_hypotheses_m")) {
    const auto h =
        t.numbers("altitude_hypotheses_m", 1, p.altitude_hypotheses_m.size(), 0.05, 100.0);
    p.n_hypotheses = static_cast<int>(h.size());
    for (std::size_t i = 0; i < h.size(); ++i) {
      p.altitude_hypotheses_m[i] = h[i];
    }
  }
  // Sanity: the curves must give positive sizes over the hypotheses (a mistyped sign would
  // silently disable the cascade).
  for (int i = 0; i < p.n_hypotheses; ++i) {
    const double h = p.altitude_hypotheses_m[static_cast<std::size_t>(i)];
    if (!(p.eps_px(h) > 0) || !(p.roi_px(h) > 0) || !(p.points(h) > 0)) {
      t.fail("eps_px", "cascade curves must be positive at every altitude hypothesis (h = " +
                           std::to_string(h) + " m)");
    }
  }
  t.finish();
  return p;
}

CascadeParams load_cascade_file(const std::string& path) {
  TomlDocument doc = TomlDocument::load(path);
  TableReader root = doc.root();
  TableReader c = root.table("cascade");
  CascadeParams p = read_cascade_params(c);
  root.finish();
  return p;
}

std::string cascade_params_text(const CascadeParams& p, const std::string& comment) {
  // Numbers for people: the shortest text that reads back as the same double.
  std::ostringstream os;
  const auto n = [](double v) { return shortest_text(v); };
  if (!comment.empty()) {
    std::istringstream in(comment);
    for (std::string line; std::getline(in, line);) {
      os << "# " << line << "\n";
    }
  }
  auto curve = [&](const char* k, const CascadeCurve& c, const char* what) {
    os << k << " = [" << n(c.a) << ", " << n(c.b) << ", " << n(c.c) << "]  # " << what << "\n";
  };
  os << "[cascade]\n";
  os << "min_pts = " << p.min_pts << "\n";
  curve("eps_px", p.eps_px, "eq. 3: a / (h + b) + c, pixels");
  curve("points", p.points, "eq. 4: feature points in the marker's cluster");
  os << "points_delta = " << n(p.points_delta) << "  # δ1\n";
  curve("roi_px", p.roi_px, "eq. 5: ROI side, pixels");
  os << "white_ratio = " << n(p.white_ratio) << "  # eq. 6\n";
  os << "white_delta = " << n(p.white_delta) << "  # δ2\n";
  os << "in_roi_share = " << n(p.in_roi_share) << "  # layer 3\n";
  os << "min_junctions = " << p.min_junctions << "  # layer 4\n";
  os << "local_threshold = " << (p.local_threshold ? "true" : "false") << "\n";
  os << "altitude_hypotheses_m = [";
  for (int i = 0; i < p.n_hypotheses; ++i) {
    os << (i ? ", " : "") << n(p.altitude_hypotheses_m[static_cast<std::size_t>(i)]);
  }
  os << "]\n";
  return os.str();
}

HMarkerSettings read_hmarker_settings(TableReader& t) {
  HMarkerSettings s;
  s.mode = t.choice_or("mode", "lines", {"lines", "corners"}) == "corners" ? HMarkerMode::kCorners
                                                                           : HMarkerMode::kLines;
  DetectorParams& d = s.detector;
  d.tracking = t.boolean_or("tracking", d.tracking);
  s.attitude_gate = t.choice_or("attitude_gate", "always", {"always", "affine"}) == "affine"
                        ? AttitudeGate::kAffine
                        : AttitudeGate::kAlways;
  s.affine_scale_threshold =
      t.number_or("affine_scale_threshold", s.affine_scale_threshold, 0.0, 1.0);
  s.affine_shear_threshold =
      t.number_or("affine_shear_threshold", s.affine_shear_threshold, 0.0, 1.0);
  d.min_altitude_m = t.number_or("min_altitude_m", d.min_altitude_m, 0.05, 100.0);
  d.max_altitude_m = t.number_or("max_altitude_m", d.max_altitude_m, 0.05, 100.0);
  if (d.max_altitude_m <= d.min_altitude_m) {
    t.fail("max_altitude_m", "must be greater than min_altitude_m");
  }
  d.identify.min_aspect = t.number_or("min_aspect", d.identify.min_aspect, 0.1, 1.0);
  d.identify.max_aspect = t.number_or("max_aspect", d.identify.max_aspect, 1.0, 10.0);
  d.refine.use_ring = t.boolean_or("use_ring", d.refine.use_ring);
  d.full_frame_fallback = t.boolean_or("full_frame_fallback", d.full_frame_fallback);
  d.small.enabled = t.boolean_or("small_marker", d.small.enabled);
  d.small.max_candidates =
      static_cast<int>(t.integer_or("small_marker_candidates", d.small.max_candidates, 1, 64));
  d.small.track_below_px =
      static_cast<int>(t.integer_or("small_marker_track_below_px", d.small.track_below_px, 0, 400));
  d.edlines.gradient_threshold =
      static_cast<int>(t.integer_or("gradient_threshold", d.edlines.gradient_threshold, 4, 1000));
  VerifyParams& v = d.verify;
  v.min_inlier_share = t.number_or("min_inlier_share", v.min_inlier_share, 0.0, 1.0);
  v.min_total_share = t.number_or("min_total_share", v.min_total_share, 0.0, 1.0);
  v.min_edges = static_cast<int>(t.integer_or("min_edges", v.min_edges, 0, 12));
  v.max_sigma_px = t.number_or("max_sigma_px", v.max_sigma_px, 0.01, 10.0);
  v.min_contrast_dn = t.number_or("min_contrast_dn", v.min_contrast_dn, 0.0, 255.0);
  // Issue 19 (hmdetect): the scale-free contour stage, the fitted proportions, the ring.
  d.contour.enabled = t.boolean_or("contour_candidates", d.contour.enabled);
  d.shape.enabled = t.boolean_or("fit_proportions", d.shape.enabled);
  d.shape.prior_share = t.number_or("proportion_prior", d.shape.prior_share, 0.005, 1.0);
  d.ring_fit = t.boolean_or("measure_ring", d.ring_fit);
  v.size_tolerance_share = t.number_or("size_tolerance_share", v.size_tolerance_share, 0.0, 0.05);
  s.yaw_continuity_s = t.number_or("yaw_continuity_s", s.yaw_continuity_s, 0.0, 3600.0);
  if (t.has("deck_yaw_deg")) {
    s.deck_yaw_rad = deg_to_rad(t.number("deck_yaw_deg", -360.0, 360.0));
  }
  s.ring_cue = t.boolean_or("ring_cue", s.ring_cue);
  s.ring_cue_max_age_s = t.number_or("ring_cue_max_age_s", s.ring_cue_max_age_s, 0.0, 60.0);
  if (t.has("ring_cue_yaw_drift_deg_s")) {
    s.ring_cue_yaw_drift_rad_s = deg_to_rad(t.number("ring_cue_yaw_drift_deg_s", 0.0, 3600.0));
  }
  RingCueParams& rc = s.ring;
  rc.min_coverage = t.number_or("ring_min_coverage", rc.min_coverage, 0.0, 1.0);
  if (t.has("ring_min_span_deg")) {
    rc.min_span_rad = deg_to_rad(t.number("ring_min_span_deg", 0.0, 360.0));
  }
  rc.max_rms_px = t.number_or("ring_max_rms_px", rc.max_rms_px, 0.01, 10.0);
  rc.min_gradient = t.number_or("ring_min_gradient", rc.min_gradient, 0.5, 255.0);
  rc.search_fraction = t.number_or("ring_search_fraction", rc.search_fraction, 0.01, 1.0);
  // Integrity (issue 18): one block, the keys of motion_bounds.h and the cross-check.
  read_motion_bounds(t, s.motion);
  s.cross_check = t.boolean_or("cross_check", s.cross_check);
  s.cross_check_sigmas = t.number_or("cross_check_sigmas", s.cross_check_sigmas, 1.0, 100.0);
  s.sigma_scale = t.number_or("sigma_scale", s.sigma_scale, 0.01, 100.0);
  s.sigma_edge_correlation =
      t.number_or("sigma_edge_correlation", s.sigma_edge_correlation, 0.0, 1.0);
  s.sigma_floor_px = t.number_or("sigma_floor_px", s.sigma_floor_px, 0.0, 10.0);
  s.vertex_sigma_scale = t.number_or("vertex_sigma_scale", s.vertex_sigma_scale, 0.01, 100.0);
  s.max_sigma_lateral_m = t.number_or("max_sigma_lateral_m", s.max_sigma_lateral_m, 1e-5, 10.0);
  s.sigma_gate_lengths = t.number_or("sigma_gate_lengths", s.sigma_gate_lengths, 0.1, 10000.0);
  if (t.has("max_sigma_tilt_deg")) {
    s.max_sigma_tilt_rad = deg_to_rad(t.number("max_sigma_tilt_deg", 1e-3, 90.0));
  }
  if (t.has("cascade_file")) {
    std::string path = t.string("cascade_file");
    if (!path.empty() && path[0] != '/') {
      const std::string& src = t.source();
      const auto slash = src.find_last_of('/');
      if (slash != std::string::npos) {
        path = src.substr(0, slash + 1) + path;
      }
    }
    d.cascade = load_cascade_file(path);
  }
  if (auto c = t.optional_table("cascade")) {
    if (t.has("cascade_file")) {
      t.fail("cascade", "give either cascade_file or [hmarker.cascade], not both");
    }
    d.cascade = read_cascade_params(*c);
  }
  t.finish();
  return s;
}

}  // namespace deckhand::hmarker
