#include "vision/hmarker/target_measure.h"

#include <charconv>
#include <cmath>
#include <memory>

#include "vision/hmarker/h_contour.h"
#include "vision/hmarker/h_shape_fit.h"
#include "vision/hmarker/hmarker_detector.h"

namespace deckhand::hmarker {

namespace {

// The generic H the search starts from: the ICAO helipad "H" (3 m × 1.8 m, 0.4 m strokes and
// crossbar), scaled to the given length; no ring.
HMarkerTarget generic_h(double length_m, MarkerPolarity polarity) {
  HMarkerTarget t;
  t.name = "generic";
  t.length_m = length_m;
  t.width_m = 0.6 * length_m;
  t.stroke_m = 0.1333 * length_m;
  t.crossbar_height_m = 0.1333 * length_m;
  t.ring_outer_radius_m = 0;
  t.ring_width_m = 0;
  t.polarity = polarity;
  return t;
}

std::string shortest(double v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// v rounded to a multiple of q = 1/n (n an integer): divided, not multiplied, so that the
// result is the double nearest the decimal (0.2481, not 0.24810000000000001).
double round_to(double v, double q) {
  const double n = std::round(1.0 / q);
  return std::round(v * n) / n;
}

}  // namespace

MeasuredTarget measure_target(const ImageView& grey, const CameraModel& camera, double length_m) {
  MeasuredTarget best;
  best.why = "no H-shaped region found (either polarity)";
  double best_score = -1;
  const PixelRect full =
      PixelRect::full(std::min(grey.width, camera.width()), std::min(grey.height, camera.height()));
  for (const MarkerPolarity pol : {MarkerPolarity::kLightOnDark, MarkerPolarity::kDarkOnLight}) {
    const HMarkerTarget seed = generic_h(length_m, pol);
    const HModel seed_model = HModel::from_target(seed);
    ContourParams cp;
    cp.fill_low = 0.35;
    cp.fill_high = 2.2;
    cp.max_deviation_share = 0.04;
    ContourCandidates contours(camera, seed_model, cp);
    BoundedVector<HCandidate> cands(6);
    const ThresholdResult t2 = two_peak_threshold(grey, full, pol, {});
    ThresholdResult to = t2;
    to.threshold_dn = otsu_threshold(grey_histogram(grey, full, 2));
    to.method = ThresholdMethod::kOtsu;
    for (const ThresholdResult& t : {t2, to}) {
      contours.find(grey, t, cands);
      for (const HCandidate& c : cands) {
        const Intrinsics& k = camera.intrinsics();
        std::array<Vec2, 12> xn{};
        for (int i = 0; i < 12; ++i) {
          const Vec2& p = c.vertices[static_cast<std::size_t>(i)];
          xn[static_cast<std::size_t>(i)] = {(p.x() - k.cx) / k.fx, (p.y() - k.cy) / k.fy};
        }
        const PnpResult pnp = solve_planar_pnp(seed_model.vertex, xn);
        if (!pnp.ok || !(pnp.pose.t_CT.z() > 0)) {
          continue;
        }
        ShapeFitParams sp;
        sp.prior_share = 0.6;
        sp.max_change = 0.9;
        sp.tilt_prior_deg = 5;
        sp.iterations = 20;
        ShapeFit sf = fit_h_shape(seed_model, xn, pnp.pose, k.fx, sp);
        if (!sf.ok) {
          continue;
        }
        // A second pass from the fitted shape (the prior's centre moves to it).
        sf = fit_h_shape(sf.model, xn, sf.pose, k.fx, sp);
        if (!sf.ok) {
          continue;
        }
        HMarkerTarget m = seed;
        m.name = "measured";
        m.width_m = sf.model.width_m;
        m.stroke_m = sf.model.stroke_m;
        m.crossbar_height_m = sf.model.crossbar_m;
        const double hr = std::hypot(0.5 * m.length_m, 0.5 * m.width_m);
        HModel probe = sf.model;
        // The ring search: widths of 4–25 % of the search radius.
        probe = with_proportions(probe, probe.width_m, probe.stroke_m, probe.crossbar_m, 1.3 * hr,
                                 0.1 * hr);
        const RingFit rf = fit_ring(grey, camera, probe, sf.pose, 1.04 * hr, 2.5 * length_m);
        if (rf.found) {
          m.ring_outer_radius_m = rf.outer_m;
          m.ring_width_m = rf.outer_m - rf.inner_m;
        }
        // The detector, built from the measured file, must find the H on this photo.
        DetectorParams dp;
        dp.small.enabled = false;
        dp.shape.enabled = false;  // the measured proportions as they are
        HMarkerDetector det(camera, HModel::from_target(m), dp);
        const Detection& d = det.detect(grey, {});
        if (!d.found) {
          if (best_score < 0) {
            best.why = std::string(
                           "an H-shaped region was found but the detector did not verify "
                           "it with the measured proportions (") +
                       to_string(d.reject) + ")";
          }
          continue;
        }
        const double score = d.refine.inliers_h + d.refine.inliers_ring;
        if (score <= best_score) {
          continue;
        }
        best_score = score;
        best.ok = true;
        best.why.clear();
        best.target = m;
        best.ring = rf.found && !d.ring_dropped;
        if (!best.ring) {
          best.target.ring_outer_radius_m = 0;
          best.target.ring_width_m = 0;
        }
        best.h_px = k.fx * length_m / d.pose.t_CT.z();
        best.tilt_deg = rad_to_deg(std::acos(std::clamp(d.pose.R_CT(2, 2), -1.0, 1.0)));
        best.corner_rms_px = sf.rms_px;
        best.edge_sigma_px = d.refine.sigma_px;
        best.edge_inliers = d.refine.inliers_h + d.refine.inliers_ring;
        best.edge_samples = d.refine.attempted_h + d.refine.attempted_ring;
        best.distance_m = d.pose.t_CT.norm();
      }
    }
  }
  return best;
}

std::string measured_target_text(const MeasuredTarget& m, const std::string& photo,
                                 const std::string& camera_path) {
  const HMarkerTarget& t = m.target;
  const double q = 1e-4;
  std::string s;
  s += "# Measured by `deckhand target measure` on " + photo + " (camera " + camera_path + "):\n";
  s += "# the H's length was given (" + shortest(t.length_m) +
       " m); width, stroke, crossbar, ring and polarity\n";
  s += "# were fitted on the photo: H " + shortest(round_to(m.h_px, 1)) + " px long, tilt " +
       shortest(round_to(m.tilt_deg, 0.1)) + " deg, corner fit RMS " +
       shortest(round_to(m.corner_rms_px, 0.01)) + " px, edge residual " +
       shortest(round_to(m.edge_sigma_px, 0.01)) + " px (" + std::to_string(m.edge_inliers) +
       " of " + std::to_string(m.edge_samples) + " edge samples on the outline).\n";
  s += "kind = \"h-marker\"\n";
  s += "name = \"measured from " + photo.substr(photo.find_last_of('/') + 1) + "\"\n";
  s += "length_m = " + shortest(round_to(t.length_m, q)) + "\n";
  s += "width_m = " + shortest(round_to(t.width_m, q)) + "\n";
  s += "stroke_m = " + shortest(round_to(t.stroke_m, q)) + "\n";
  s += "crossbar_height_m = " + shortest(round_to(t.crossbar_height_m, q)) + "\n";
  if (m.ring) {
    s += "ring_outer_radius_m = " + shortest(round_to(t.ring_outer_radius_m, q)) + "\n";
    s += "ring_width_m = " + shortest(round_to(t.ring_width_m, q)) + "\n";
  } else {
    s += "ring_outer_radius_m = 0      # no ring found around the H\n";
    s += "ring_width_m = 0\n";
  }
  s += std::string("polarity = \"") +
       (t.polarity == MarkerPolarity::kLightOnDark ? "light-on-dark" : "dark-on-light") + "\"\n";
  return s;
}

}  // namespace deckhand::hmarker
