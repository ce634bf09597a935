#include "vision/moire/moire_settings.h"

namespace deckhand::moire {

const char* to_string(MoireMode m) noexcept {
  return m == MoireMode::kMoire ? "moire" : "lights-only";
}

MoireSettings read_moire_settings(TableReader& t) {
  MoireSettings s;
  s.mode = t.choice_or("mode", "moire", {"moire", "lights-only"}) == "moire"
               ? MoireMode::kMoire
               : MoireMode::kLightsOnly;
  const std::string ch = t.choice_or("channel", "band-sum", {"luma", "band-sum", "green"});
  s.channel = ch == "luma"       ? SampleChannel::kLuma
              : ch == "band-sum" ? SampleChannel::kBandSum
                                 : SampleChannel::kGreen;
  s.linearize_gamma = t.boolean_or("linearize_gamma", s.linearize_gamma);
  const std::string dc =
      t.choice_or("dc", "least-squares", {"none", "mean-removal", "least-squares"});
  s.phase.dc = dc == "none"           ? DcHandling::kNone
               : dc == "mean-removal" ? DcHandling::kMeanRemoval
                                      : DcHandling::kLeastSquares;
  s.refraction = t.choice_or("refraction", "exact", {"exact", "small-angle"}) == "exact"
                     ? RefractionModel::kExact
                     : RefractionModel::kSmallAngle;
  s.plan.lines = static_cast<int>(t.integer_or("lines_per_window", s.plan.lines, 1, kMaxLines));
  s.plan.sample_spacing_px = t.number_or("sample_spacing_px", s.plan.sample_spacing_px, 0.25, 8.0);
  s.plan.edge_margin_px = t.number_or("edge_margin_px", s.plan.edge_margin_px, 0.0, 50.0);
  s.plan.max_segments_per_line = static_cast<int>(
      t.integer_or("max_segments_per_line", s.plan.max_segments_per_line, 2, kMaxKnotsPerLine - 1));
  s.phase.outlier_factor = t.number_or("outlier_factor", s.phase.outlier_factor, 1.5, 100.0);
  s.phase.min_kept_fraction =
      t.number_or("min_kept_fraction", s.phase.min_kept_fraction, 0.05, 1.0);
  s.phase.min_snr = t.number_or("min_snr", s.phase.min_snr, 0.0, 1000.0);
  s.lights.detect_threshold =
      static_cast<int>(t.integer_or("light_threshold", s.lights.detect_threshold, 1, 254));
  s.lights.weight_floor =
      static_cast<int>(t.integer_or("light_weight_floor", s.lights.weight_floor, 0, 254));
  if (s.lights.weight_floor >= s.lights.detect_threshold) {
    t.fail("light_weight_floor", "must be below light_threshold");
  }
  s.lights.min_area_px =
      static_cast<int>(t.integer_or("light_min_area_px", s.lights.min_area_px, 1, 100000));
  s.lights.max_area_px =
      static_cast<int>(t.integer_or("light_max_area_px", s.lights.max_area_px, 1, 1000000));
  s.tracking = t.boolean_or("tracking", s.tracking);
  s.roi_margin_px = t.number_or("roi_margin_px", s.roi_margin_px, 0.0, 10000.0);
  s.history_frames = static_cast<int>(t.integer_or("history_frames", s.history_frames, 0, 1000));
  s.max_light_residual_px =
      t.number_or("max_light_residual_px", s.max_light_residual_px, 0.1, 100.0);
  read_motion_bounds(t, s.motion);
  s.cross_check_sigmas = t.number_or("cross_check_sigmas", s.cross_check_sigmas, 1.0, 1000.0);
  s.imu_tilt_sigma_rad =
      deg_to_rad(t.number_or("imu_tilt_sigma_deg", rad_to_deg(s.imu_tilt_sigma_rad), 0.0, 30.0));
  s.imu_hint_max_age_s = t.number_or("imu_hint_max_age_s", s.imu_hint_max_age_s, 0.0, 1.0);
  s.sigma.centroid_px = t.number_or("sigma_centroid_px", s.sigma.centroid_px, 0.01, 20.0);
  s.sigma.phase_floor_rad = t.number_or("sigma_phase_floor_rad", s.sigma.phase_floor_rad, 0.0, 1.0);
  t.finish();
  return s;
}

}  // namespace deckhand::moire
