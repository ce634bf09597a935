#include "vision/hmarker/hmarker_estimator.h"

#include <cmath>
#include <limits>

#include "core/clock.h"
#include "vision/hmarker/h_shape_fit.h"

namespace deckhand::hmarker {

namespace {

constexpr std::string_view kExtraNames[kExCount] = {
    "path",           "yaw_source",   "threshold_dn",    "bimodal",     "segments",
    "clusters",       "cascade_rois", "inliers_h",       "attempted_h", "inliers_ring",
    "attempted_ring", "edges",        "sigma_px",        "contrast_dn", "affine_w",
    "affine_h",       "affine_a",     "affine_b",        "lines_seen",  "range_m",
    "reject",         "pnp_choice",   "ring_coverage",   "ring_rms_px", "ring_reject",
    "cross_check",    "history",      "displacement_px", "weak"};
constexpr std::string_view kStageNames[7] = {"threshold", "segments", "cascade", "identify",
                                             "pnp",       "refine",   "ring"};
constexpr double kPathRing = 20;  // CSV column `path` of a ring-only fix (10: corners mode)
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kHintMaxAgeNs = 500'000'000;
constexpr std::int64_t kYawRateMaxGapNs = 250'000'000;  // H fixes further apart give no rate
constexpr double kVertexFloorPx = 0.15;       // the vertex-only PnP's σ per vertex, at least
constexpr std::size_t kMinCheckVertices = 6;  // seen vertices the cross-check needs
// The edges tell the IPPE branches apart when the chosen one has this many times the other's
// edge inliers (5× the detector's tie margin).
constexpr double kEdgesDecideRatio = 1.1;

Mat3 rotz(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

}  // namespace

HMarkerEstimator::HMarkerEstimator(const CameraFile& camera, const HMarkerTarget& target,
                                   const HMarkerSettings& settings, const CameraMount& mount)
    : camera_(camera.model),
      model_(HModel::from_target(target)),
      settings_(settings),
      mount_(mount),
      alt_refiner_(camera.model, model_, settings.detector.refine),
      luma_(camera.model.width(), camera.model.height()) {
  sigma_model_.scale = settings_.sigma_scale;
  sigma_model_.edge_correlation = settings_.sigma_edge_correlation;
  sigma_model_.floor_px = settings_.sigma_floor_px;
  if (settings_.mode == HMarkerMode::kCorners) {
    baseline_ = std::make_unique<CornerBaseline>(camera_, model_, settings_.corners);
  }
  // The line detector exists in both modes (its result feeds the diagnostics in lines mode).
  detector_ = std::make_unique<HMarkerDetector>(camera_, model_, settings_.detector);
  // The corners baseline stays what a plain threshold + contour + PnP pipeline finds: no cue.
  if (settings_.ring_cue && model_.has_ring() && settings_.mode == HMarkerMode::kLines) {
    ring_ = std::make_unique<RingCue>(camera_, model_, settings_.ring);
  }
}

std::unique_ptr<PoseEstimator> make_h_marker_estimator(const CameraFile& camera,
                                                       const HMarkerTarget& target,
                                                       const HMarkerSettings& settings,
                                                       const CameraMount& mount) {
  return std::make_unique<HMarkerEstimator>(camera, target, settings, mount);
}

std::span<const std::string_view> HMarkerEstimator::extra_column_names() const {
  return {kExtraNames, kExCount};
}

std::span<const std::string_view> HMarkerEstimator::stage_names() const {
  return {kStageNames, 7};
}

void HMarkerEstimator::reset() {
  have_prev_ = false;
  have_latest_ = false;
  have_yaw_rate_ = false;
  imu_at_prev_valid_ = false;
  yaw_anchored_ = false;
}

void HMarkerEstimator::set_attitude_hint(const EulerZyx& imu_attitude, std::int64_t t_ns) {
  hint_ = imu_attitude;
  hint_t_ns_ = t_ns;
  have_hint_ = true;
}

Pose HMarkerEstimator::body_from_camera_pose(const PlanarPose& pose_CT) const {
  return body_pose_in_target(pose_CT.target_from_camera(), mount_);
}

void HMarkerEstimator::fill_covariance(VisionMeasurement& m, const PlanarPose& pose_CT,
                                       const Mat6& info, double sigma) {
  // Σ of the pose parameters (ω, δt in C) from the normal equations (corners baseline), pushed
  // through the output map numerically. The residual scale has a floor: a perfect fit to few
  // points must not claim more than the image can support.
  Eigen::LDLT<Mat6> ldlt(info);
  if (ldlt.info() != Eigen::Success || !(info.diagonal().minCoeff() > 0)) {
    return;
  }
  const Mat6 cov_params = sigma * sigma * ldlt.solve(Mat6::Identity());
  m.covariance = output_covariance(pose_CT, cov_params, mount_);
  frame_noise_ = pose_noise(cov_params, HSigmaModel{.axis_scale = {1, 1, 1, 1, 1, 1}});
}

std::optional<Vec3> HMarkerEstimator::gravity_in_camera(std::int64_t t_ns) const {
  if (!have_hint_ || std::abs(t_ns - hint_t_ns_) > kHintMaxAgeNs) {
    return std::nullopt;
  }
  // Gravity aid for the IPPE / circle choice: a roughly level deck's z axis is the world's down.
  const Mat3 R_WB = rotation_from_euler({hint_.roll_rad, hint_.pitch_rad, 0.0});
  const Vec3 down_B = R_WB.transpose() * Vec3::UnitZ();
  return Vec3(mount_.body_from_camera.R.transpose() * down_B);
}

bool HMarkerEstimator::measure(const ImageView& grey, VisionMeasurement& m, PlanarPose& pose_CT,
                               const HistoryValidity* history) {
  DetectPrior prior;
  // The latest fix of either kind (after ring-only frames it is where the marker now is), used
  // only as far as its validity reaches (hmarker_integrity.h); the search after a failed
  // tracking attempt is always a first frame's.
  // The frame-scale region only while it stays a region (history->track); a small H's patch
  // around its predicted box whenever the prior is recent (a patch found by it is verified
  // like any other, and the consistency test below judges the pose).
  if (history && history->have) {
    prior.valid = true;
    prior.track_region = history->track;
    prior.pose = latest_pose_CT_;
    prior.fit_from_prior = history->fit;
    prior.roi_extra_margin_px = history->displacement_px;
    prior.max_rotation_rad = history->max_rotation_rad;
    prior.acquire_with_prior = false;
  }
  prior.expected_z_T_in_C = gravity_in_camera(m.t_capture_ns);
  auto& x = m.extra;
  if (settings_.mode == HMarkerMode::kCorners) {
    PnpPriors pri;
    if (prior.valid && prior.track_region) {
      pri.previous_R_CT = &prior.pose.R_CT;
      pri.previous_max_rotation_rad = prior.max_rotation_rad;
    }
    if (prior.expected_z_T_in_C) {
      pri.expected_z_T_in_C = &*prior.expected_z_T_in_C;
    }
    const CornerBaselineResult& r = baseline_->detect(grey, pri);
    x[kExPath] = 10;
    x[kExThreshold] = r.threshold.threshold_dn;
    x[kExBimodal] = r.threshold.bimodal() ? 1 : 0;
    if (!r.threshold.bimodal()) {
      m.flags |= kFlagNotBimodal;
    }
    if (!r.found) {
      return false;
    }
    pose_CT = r.pnp.pose;
    x[kExRange] = pose_CT.t_CT.z();
    x[kExChoice] = static_cast<double>(r.pnp.choice);
    fill_covariance(m, pose_CT, r.pnp.information,
                    std::max(r.pnp.pose.rms, 0.05 / camera_.intrinsics().fx));
    m.flags |= kFlagAttitudeFromVision;
    return true;
  }
  const Detection& d = detector_->detect(grey, prior);
  for (std::size_t i = 0; i < d.stage_ns.size() && i < m.stage_ns.size(); ++i) {
    m.stage_ns[i] = d.stage_ns[i];
  }
  x[kExPath] = static_cast<double>(d.path);
  x[kExThreshold] = d.threshold.threshold_dn;
  x[kExBimodal] = d.threshold.bimodal() ? 1 : 0;
  x[kExSegments] = d.segments;
  x[kExClusters] = d.clusters;
  x[kExCascadeRois] = d.roi_candidates;
  x[kExReject] = static_cast<double>(d.reject);
  if (!d.threshold.bimodal()) {
    m.flags |= kFlagNotBimodal;
  }
  if (!d.found) {
    return false;
  }
  pose_CT = d.pose;
  const RefineResult& rr = d.refine;
  x[kExInliersH] = rr.inliers_h;
  x[kExAttemptedH] = rr.attempted_h;
  x[kExInliersRing] = rr.inliers_ring;
  x[kExAttemptedRing] = rr.attempted_ring;
  x[kExEdges] = rr.edges_supported();
  x[kExSigma] = rr.sigma_px;
  x[kExContrast] = d.contrast_dn;
  x[kExAffineW] = d.affine_w;
  x[kExAffineH] = d.affine_h;
  x[kExAffineA] = d.affine_a;
  x[kExAffineB] = d.affine_b;
  x[kExLinesSeen] = d.candidate.lines_seen;
  x[kExRange] = pose_CT.t_CT.z();
  x[kExChoice] = static_cast<double>(d.choice);
  if (d.path == DetectPath::kTracking) {
    m.flags |= kFlagTracking;
    ++stats_.tracking;
  } else if (d.path == DetectPath::kCascade) {
    ++stats_.cascade;
  } else {
    ++stats_.full_frame;
  }
  if (d.candidate.reconstructed) {
    m.flags |= kFlagReconstructed;
  }
  if (d.ring_dropped) {
    m.flags |= kFlagRingDropped;  // the file's ring did not fit this image (issue 19)
  }
  if (rr.attempted_h > 0 && rr.inliers_h < 0.9 * rr.attempted_h) {
    m.flags |= kFlagPartialTarget;
  }
  Mat6 cov_params;
  if (h_pose_covariance(rr, sigma_model_, cov_params)) {
    m.covariance = h_output_covariance(pose_CT, cov_params, mount_, sigma_model_);
    frame_noise_ = pose_noise(cov_params, sigma_model_);
  }
  // Lin et al. eq. 9: an undeformed pattern means a plane parallel to the image: 4-DoF.
  const bool level = settings_.attitude_gate == AttitudeGate::kAffine &&
                     std::abs(d.affine_w / d.affine_h - 1.0) < settings_.affine_scale_threshold &&
                     std::abs(d.affine_a) < settings_.affine_shear_threshold &&
                     std::abs(d.affine_b) < settings_.affine_shear_threshold;
  if (level) {
    // Nearest pose whose optical axis is the target normal; the target centre stays where the
    // camera saw it (t_CT).
    const Pose T_C = pose_CT.target_from_camera();
    const Vec3 a = T_C.R.col(2);
    const Vec3 axis = a.cross(Vec3::UnitZ());
    const double s = axis.norm(), c = a.dot(Vec3::UnitZ());
    Mat3 Rmin = Mat3::Identity();
    if (s > 1e-12) {
      Rmin = Eigen::AngleAxisd(std::atan2(s, c), axis / s).toRotationMatrix();
    }
    const Mat3 R_TC = Rmin * T_C.R;
    pose_CT.R_CT = R_TC.transpose();
  } else {
    m.flags |= kFlagAttitudeFromVision;
  }
  return true;
}

void HMarkerEstimator::resolve_yaw(VisionMeasurement& m, std::int64_t t_ns, bool continuity) {
  Pose& T_B = m.target_from_body;
  const double yaw = euler_from_rotation(T_B.R).yaw_rad;
  const bool hint_fresh = have_hint_ && std::abs(t_ns - hint_t_ns_) <= kHintMaxAgeNs;
  // Continuity from the last H fix: only while the rotation the bounds allow since then stays
  // inside the half turn's margin, and only when this frame's yaw agrees with it (the frame's
  // own evidence wins over a prior that a shuffle, a seek or a broken bound made wrong).
  const double age_s = MotionBounds::seconds_between(prev_t_ns_, t_ns);
  const double max_rot = settings_.motion.max_rotation_rad(age_s) + kPriorSlackRad;
  bool recent = continuity && have_prev_ && age_s >= 0 && age_s <= settings_.yaw_continuity_s &&
                max_rot < kYawMarginRad;
  if (recent) {
    // Within the bounds and the two fixes' own yaw noise (a small marker's, a carried yaw's),
    // never past the half turn's margin.
    const double d = std::abs(wrap_pi(yaw - prev_yaw_rad_));
    const double noise = kConsistencySigmas * std::sqrt(std::max(prev_yaw_var_, 0.0) +
                                                        std::max(m.covariance(5, 5), 0.0));
    recent = std::min(d, kPi - d) <= std::min(max_rot + noise, kYawMarginRad);
  }
  std::optional<double> predicted;
  YawSource src = YawSource::kUnresolved;
  if (hint_fresh && settings_.deck_yaw_rad) {
    predicted = hint_.yaw_rad - *settings_.deck_yaw_rad;
    src = YawSource::kImu;
    yaw_anchored_ = true;
  } else if (recent) {
    predicted = prev_yaw_rad_;
    src = YawSource::kContinuity;
  } else if (hint_fresh && imu_at_prev_valid_) {
    // The IMU's heading change bridges the gap since the last fix.
    predicted = prev_yaw_rad_ + wrap_pi(hint_.yaw_rad - imu_yaw_at_prev_);
    src = YawSource::kImu;
  } else {
    yaw_anchored_ = false;
  }
  bool flip = false;
  if (predicted) {
    flip = std::abs(wrap_pi(yaw - *predicted)) > kPi / 2;
  } else {
    flip = std::abs(wrap_pi(yaw)) > kPi / 2;
  }
  if (flip) {
    const Mat3 Rz = rotz(kPi);
    T_B.R = Rz * T_B.R;
    T_B.p = Rz * T_B.p;
    // Rotating T about z by a half turn negates x and y and keeps the angles (ZYX roll and pitch
    // are unchanged, yaw moves by π): the variances stay, the x/y–angle covariances change sign
    // (a filter that uses the correlation of position and tilt reads them).
    for (int i = 0; i < 2; ++i) {
      for (int j = 2; j < 6; ++j) {
        m.covariance(i, j) = -m.covariance(i, j);
        m.covariance(j, i) = -m.covariance(j, i);
      }
    }
  }
  m.flags |= src == YawSource::kContinuity ? kFlagYawFromContinuity
             : src == YawSource::kImu      ? kFlagYawFromImu
                                           : 0u;
  if (!yaw_anchored_) {
    m.flags |= kFlagYawAmbiguous;
  }
  m.extra[kExYawSource] = static_cast<double>(src);
  prev_flipped_ = flip;
  prev_yaw_rad_ = euler_from_rotation(T_B.R).yaw_rad;
  if (hint_fresh) {
    imu_yaw_at_prev_ = hint_.yaw_rad;
    imu_at_prev_valid_ = true;
  }
}

VisionMeasurement HMarkerEstimator::process(const ImageView& image, std::uint64_t frame,
                                            std::int64_t t_capture_ns) {
  VisionMeasurement m;
  m.source = VisionSource::kHMarker;
  m.frame = frame;
  m.t_capture_ns = t_capture_ns;
  m.extra.fill(kNaN);
  ++stats_.frames;
  const bool bad =
      !image.valid() || is_depth(image.format) || image.width != camera_.width() ||
      image.height != camera_.height() ||
      image.stride_bytes < bytes_per_pixel(image.format) * static_cast<std::size_t>(image.width);
  if (bad) {
    ++stats_.bad_frames;
    if (log_) {
      log_->log(LogLevel::kWarning, "h-marker: frame {} rejected ({}x{}, camera is {}x{})", frame,
                image.width, image.height, camera_.width());
    }
    return m;
  }
  const ImageView grey = luma_view(image, luma_);
  // The history's validity (hmarker_integrity.h): the latest fix of either kind, its age and the
  // motion bounds.
  HistoryValidity hv;
  if (have_latest_) {
    hv = history_validity(camera_, model_, settings_.motion, latest_pose_CT_,
                          MotionBounds::seconds_between(latest_t_ns_, t_capture_ns),
                          settings_.yaw_continuity_s);
  }
  // A piece of history is used only while it is valid; when none is, the frame is a first frame.
  const bool usable = hv.have && (hv.track || hv.yaw);
  frame_noise_ = PoseNoise{};
  HistoryUse use = !have_latest_ ? HistoryUse::kNone
                   : usable      ? HistoryUse::kUsed
                                 : HistoryUse::kExpired;
  PlanarPose pose_CT;
  bool found = measure(grey, m, pose_CT, &hv);
  if (found && use == HistoryUse::kExpired && detector_->last().path == DetectPath::kTracking) {
    use = HistoryUse::kUsed;  // a small H found in its predicted patch: judged like any tracking
  }
  if (found && use == HistoryUse::kUsed &&
      !consistent_with_prior(latest_pose_CT_, pose_CT, hv, latest_noise_, frame_noise_)) {
    use = HistoryUse::kInconsistent;
    if (detector_->last().path == DetectPath::kTracking) {
      // Found with the prior's help but out of its reach: the prior was wrong (shuffled frames,
      // a seek, a bound broken). The frame wins: processed again as a first frame.
      const std::array<std::int64_t, 8> first_ns = m.stage_ns;
      m = VisionMeasurement{};
      m.source = VisionSource::kHMarker;
      m.frame = frame;
      m.t_capture_ns = t_capture_ns;
      m.extra.fill(kNaN);
      frame_noise_ = PoseNoise{};
      found = measure(grey, m, pose_CT, nullptr);
      for (std::size_t i = 0; i < m.stage_ns.size(); ++i) {
        m.stage_ns[i] += first_ns[i];
      }
    }
  }
  bool checked = true;
  if (found && settings_.cross_check && settings_.mode == HMarkerMode::kLines) {
    checked = cross_check(m, pose_CT);
    // The other branch may have been chosen: the prior must fit that one too.
    if (checked && use == HistoryUse::kUsed &&
        !consistent_with_prior(latest_pose_CT_, pose_CT, hv, latest_noise_, frame_noise_)) {
      use = HistoryUse::kInconsistent;
    }
  }
  const bool history_ok = use == HistoryUse::kUsed;
  if (use == HistoryUse::kExpired || use == HistoryUse::kInconsistent) {
    m.flags |= kFlagHistoryDropped;
    ++stats_.history_dropped;
  }
  m.extra[kExHistory] = static_cast<double>(use);
  m.extra[kExDisplacement] = have_latest_ ? hv.displacement_px : kNaN;
  if (!checked) {
    return m;  // lost: kFlagCrossCheckFailed
  }
  if (!found) {
    if (measure_ring(grey, m, hv)) {
      ++stats_.found;
      ++stats_.ring_only;
      m.status = VisionStatus::kOk;
    }
    return m;
  }
  // A fix whose own σ says it may be centimetres off is no landing fix: lost (the frame said so).
  const double s_lat = std::sqrt(m.covariance(0, 0) + m.covariance(1, 1));
  const double s_tilt = std::sqrt(std::max(m.covariance(3, 3), m.covariance(4, 4)));
  // (Frame-scale detections only: a small marker's tilt is barely observable by nature and its
  // covariance says so; the EKF weighs it — docs/hmarker.md, "Small markers".)
  // The limits hold to sigma_gate_lengths H lengths of range and grow beyond as a full view's σ
  // does: the tilt's as (range / size)^1.5 (each edge sample's angular noise grows with
  // range/size and there are size/range fewer of them), the lateral one by a further range /
  // size (a full view's lateral σ is mostly the range times the tilt's: the camera's position
  // swings with its attitude about the well-seen centre). The gate is on the geometry of what
  // was seen (4 of 8 lines), not on how far or how small the H is.
  const double range_ratio =
      std::max(1.0, pose_CT.t_CT.norm() / (settings_.sigma_gate_lengths * model_.length_m));
  const double gate_scale = std::pow(range_ratio, 1.5);
  if (settings_.mode == HMarkerMode::kLines && detector_->last().zoom == 1.0 &&
      (s_lat > gate_scale * range_ratio * settings_.max_sigma_lateral_m ||
       s_tilt > gate_scale * settings_.max_sigma_tilt_rad)) {
    m.extra[kExWeak] = 1;
    ++stats_.weak;
    return m;
  }
  ++stats_.found;
  m.status = VisionStatus::kOk;
  m.target_from_body = body_from_camera_pose(pose_CT);
  const double yaw_before = prev_yaw_rad_;
  resolve_yaw(m, t_capture_ns, history_ok);
  // Yaw rate between two close H fixes: the ring cue extrapolates the yaw with it.
  const std::int64_t dt_ns = t_capture_ns - prev_t_ns_;
  have_yaw_rate_ = have_prev_ && history_ok && dt_ns > 0 && dt_ns <= kYawRateMaxGapNs &&
                   (m.flags & kFlagYawFromContinuity) != 0;
  yaw_rate_rad_s_ = have_yaw_rate_
                        ? wrap_pi(prev_yaw_rad_ - yaw_before) / (static_cast<double>(dt_ns) * 1e-9)
                        : 0.0;
  have_prev_ = true;
  prev_pose_CT_ = pose_CT;
  prev_t_ns_ = t_capture_ns;
  prev_yaw_var_ = m.covariance(5, 5);
  have_latest_ = true;
  latest_pose_CT_ = pose_CT;
  latest_noise_ = frame_noise_;
  latest_t_ns_ = t_capture_ns;
  return m;
}

bool HMarkerEstimator::cross_check(VisionMeasurement& m, PlanarPose& pose_CT) {
  // The H pose (joint edge refinement) against the vertex-only PnP of the same frame, each with
  // its own σ; beyond the combined kσ on any output the other IPPE branch, refined on the same
  // edges, is tried; if it neither verifies nor agrees the frame is lost (never `ok`).
  const Detection& d = detector_->last();
  vertex_ref_.valid = false;
  if (d.zoom != 1.0) {
    return true;  // a patch detection: its vertices live in the patch camera (not checked)
  }
  // Only vertices whose two lines were seen: a reconstructed vertex comes from the pattern fit,
  // agrees with it by construction and says nothing of its own.
  const Intrinsics& k = camera_.intrinsics();
  // The vertices of the model the H pose was refined with: the fitted proportions when the
  // detector used them (issue 19: a user's file a few per cent off), else the file's.
  const HModel fitted = d.shape_fitted
                            ? with_proportions(model_, d.width_m, d.stroke_m, d.crossbar_m, 0, 0)
                            : HModel{};
  const HModel& vertex_model = d.shape_fitted ? fitted : model_;
  std::array<Vec2, 12> xn{}, xm{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < 12; ++i) {
    const auto& vl = model_.vertex_lines[i];
    if (!d.candidate.line_seen[static_cast<std::size_t>(vl[1])] ||
        !d.candidate.line_seen[static_cast<std::size_t>(4 + vl[0])]) {
      continue;
    }
    const Vec2& p = d.candidate.vertices[i];
    xn[n] = {(p.x() - k.cx) / k.fx, (p.y() - k.cy) / k.fy};
    xm[n++] = vertex_model.vertex[i];
  }
  if (n < kMinCheckVertices) {
    return true;  // too few vertices of its own to check against (extra `cross_check` empty)
  }
  const VertexPnp v =
      vertex_pnp(std::span(xm.data(), n), std::span(xn.data(), n), kVertexFloorPx / k.fx);
  if (!v.ok) {
    return true;
  }
  vertex_ref_.valid = true;
  vertex_ref_.target_from_body = body_from_camera_pose(v.best);
  vertex_ref_.covariance = settings_.vertex_sigma_scale * settings_.vertex_sigma_scale *
                           output_covariance(v.best, v.cov_best, mount_);
  const double ks = settings_.cross_check_sigmas;
  const Vec6 h = output_of(body_from_camera_pose(pose_CT));
  const Vec6 vb = output_of(body_from_camera_pose(v.best));
  const Vec6 vo = output_of(body_from_camera_pose(v.other));
  const double vs2 = settings_.vertex_sigma_scale * settings_.vertex_sigma_scale;
  const Mat6 cb = vs2 * output_covariance(v.best, v.cov_best, mount_);
  const Mat6 co = vs2 * output_covariance(v.other, v.cov_other, mount_);
  // The vertices choose the branch when their reprojection errors are decisive; else either.
  auto agrees = [&](const Vec6& x, const Mat6& cx, double* worst) {
    double wb = 0, wo = 1e300;
    const bool ab = outputs_agree(x, cx, vb, cb, ks, &wb);
    const bool ao = !v.decisive && outputs_agree(x, cx, vo, co, ks, &wo);
    *worst = std::min(wb, wo);
    return ab || ao;
  };
  double worst = 0;
  if (agrees(h, m.covariance, &worst)) {
    m.extra[kExCrossCheck] = worst;
    return true;
  }
  // The other branch, refined on this frame's edges and verified as the detector verifies.
  const VerifyParams& vp = settings_.detector.verify;
  const RefineResult alt = alt_refiner_.refine(detector_->edlines(), d.alternative);
  const double share = alt.attempted_h > 0 ? double(alt.inliers_h) / alt.attempted_h : 0;
  const int attempted = alt.attempted_h + alt.attempted_ring;
  const double total = attempted > 0 ? double(alt.inliers_h + alt.inliers_ring) / attempted : 0;
  Mat6 cov_alt = Mat6::Zero();
  const bool verified = alt.ok && share >= vp.min_inlier_share && total >= vp.min_total_share &&
                        alt.edges_supported() >= vp.min_edges && alt.sigma_px <= vp.max_sigma_px &&
                        h_pose_covariance(alt, sigma_model_, cov_alt);
  // The edges decide the branch when the other one is really another pose and finds clearly
  // fewer edge points (or fails verification).
  const RefineResult& rh = d.refine;
  const double branch_sep = Eigen::AngleAxisd(pose_CT.R_CT.transpose() * alt.pose.R_CT).angle();
  const double sh = rh.inliers_h + rh.inliers_ring, sa = alt.inliers_h + alt.inliers_ring;
  const bool edges_decide =
      branch_sep > deg_to_rad(1.0) && (!verified || sh >= kEdgesDecideRatio * sa);
  double worst_alt = 1e300;
  Mat6 c_alt = Mat6::Zero();
  bool alt_agrees = false;
  if (verified) {
    c_alt = h_output_covariance(alt.pose, cov_alt, mount_, sigma_model_);
    alt_agrees = agrees(output_of(body_from_camera_pose(alt.pose)), c_alt, &worst_alt);
  }
  auto take = [&](const RefineResult& r, const Mat6& c, const Mat6& c_params, double w) {
    pose_CT = r.pose;
    m.covariance = c;
    frame_noise_ = pose_noise(c_params, sigma_model_);
    m.flags |= kFlagCrossCheckResolved;
    m.extra[kExCrossCheck] = w;
    m.extra[kExInliersH] = r.inliers_h;
    m.extra[kExAttemptedH] = r.attempted_h;
    m.extra[kExInliersRing] = r.inliers_ring;
    m.extra[kExAttemptedRing] = r.attempted_ring;
    m.extra[kExSigma] = r.sigma_px;
    ++stats_.cross_check_resolved;
  };
  if (alt_agrees && !edges_decide) {
    take(alt, c_alt, cov_alt,
         worst_alt);  // the vertices choose the other branch; the edges allow it
    return true;
  }
  // The edges refined from the vertex pose itself: back to the H pose means the edges have one
  // pose there and the vertex fit is the outlier (a line fitted to an occluded edge moves three
  // vertices); a pose of their own that verifies and agrees with the vertices, without the
  // edges preferring the H pose, is taken instead.
  const RefineResult rv = alt_refiner_.refine(detector_->edlines(), v.best);
  const double back_rot = Eigen::AngleAxisd(pose_CT.R_CT.transpose() * rv.pose.R_CT).angle();
  const double back_shift = (rv.pose.t_CT - pose_CT.t_CT).norm();
  if (rv.ok && back_rot < deg_to_rad(0.2) && back_shift < 0.002 * pose_CT.t_CT.norm()) {
    m.flags |= kFlagCrossCheckResolved;
    m.extra[kExCrossCheck] = worst;
    ++stats_.cross_check_resolved;
    return true;
  }
  if (!alt_agrees && !edges_decide) {
    const double srv = rv.inliers_h + rv.inliers_ring;
    const double share_v = rv.attempted_h > 0 ? double(rv.inliers_h) / rv.attempted_h : 0;
    Mat6 cov_v;
    if (rv.ok && share_v >= vp.min_inlier_share && rv.edges_supported() >= vp.min_edges &&
        rv.sigma_px <= vp.max_sigma_px && srv * kEdgesDecideRatio > sh &&
        h_pose_covariance(rv, sigma_model_, cov_v)) {
      const Mat6 c = h_output_covariance(rv.pose, cov_v, mount_, sigma_model_);
      double wv = 0;
      if (agrees(output_of(body_from_camera_pose(rv.pose)), c, &wv)) {
        take(rv, c, cov_v, wv);
        return true;
      }
    }
  }
  m.extra[kExCrossCheck] = worst;
  m.flags |= kFlagCrossCheckFailed;
  m.status = VisionStatus::kLost;
  ++stats_.cross_check_failed;
  if (log_) {
    log_->log(LogLevel::kInfo, "h-marker: frame {} lost: H pose and vertex PnP disagree ({}σ)",
              m.frame, worst);
  }
  return false;
}

PlanarPose HMarkerEstimator::with_yaw(const PlanarPose& pose_CT, double yaw_rad) const {
  // Roll and pitch (ZYX) depend only on z_T seen from the body, which the ring measures; the
  // yaw is replaced. The ring's centre (t_CT) is kept.
  const Pose T_B = body_from_camera_pose(pose_CT);
  const EulerZyx e = euler_from_rotation(T_B.R);
  const Mat3 R_TB = rotation_from_euler({e.roll_rad, e.pitch_rad, yaw_rad});
  PlanarPose out = pose_CT;
  out.R_CT = (R_TB * mount_.body_from_camera.R).transpose();
  return out;
}

bool HMarkerEstimator::measure_ring(const ImageView& grey, VisionMeasurement& m,
                                    const HistoryValidity& latest) {
  // Tracking only: a recent verified H fix, never at acquisition.
  if (!ring_ || !have_prev_ || !have_latest_) {
    return false;
  }
  const std::int64_t t_ns = m.t_capture_ns;
  const double age_s = static_cast<double>(t_ns - prev_t_ns_) * 1e-9;
  if (age_s < 0 || age_s > settings_.ring_cue_max_age_s) {
    return false;
  }
  // The carried yaw is a prior like any other: valid while the rotation the bounds allow since
  // the last H fix stays inside the half turn's margin; the ring's search and its consistency
  // checks use the latest fix only as far as the bounds reach from it.
  // (With a fresh IMU heading the yaw is bridged by the gyro, not carried blind.)
  const bool imu_bridge =
      have_hint_ && std::abs(t_ns - hint_t_ns_) <= kHintMaxAgeNs && imu_at_prev_valid_;
  if ((!imu_bridge && settings_.motion.max_rotation_rad(age_s) + kPriorSlackRad >= kYawMarginRad) ||
      !latest.have) {
    return false;
  }
  ++stats_.ring_attempts;
  const std::int64_t t0 = monotonic_ns();
  const std::optional<Vec3> g = gravity_in_camera(t_ns);
  ring_->set_prior_limits(latest.max_translation_m, latest.max_rotation_rad);
  const RingCueResult& r = ring_->find(grey, latest_pose_CT_, g ? &*g : nullptr);
  m.stage_ns[6] = monotonic_ns() - t0;
  auto& x = m.extra;
  x[kExRingCoverage] = r.coverage;
  x[kExRingRms] = r.rms_px;
  x[kExRingReject] = static_cast<double>(r.reject);
  if (!r.ok) {
    return false;
  }
  // Yaw: the last H fix's, plus the IMU's yaw change since when the hint is fresh (as
  // resolve_yaw bridges gaps), else extrapolated at the rate between the last two H fixes when
  // they were close (a turning vehicle keeps turning; a circle cannot tell).
  double yaw = prev_yaw_rad_;
  const bool hint_fresh = have_hint_ && std::abs(t_ns - hint_t_ns_) <= kHintMaxAgeNs;
  const bool imu = hint_fresh && imu_at_prev_valid_;
  if (imu) {
    yaw = wrap_pi(yaw + wrap_pi(hint_.yaw_rad - imu_yaw_at_prev_));
  } else if (have_yaw_rate_) {
    yaw = wrap_pi(yaw + yaw_rate_rad_s_ * age_s);
  }
  const PlanarPose pose_CT = with_yaw(r.pose, yaw);
  m.target_from_body = body_from_camera_pose(pose_CT);
  m.flags |= kFlagRingOnly | kFlagPartialTarget | kFlagTracking | kFlagAttitudeFromVision |
             (imu ? kFlagYawFromImu : kFlagYawFromContinuity);
  if (!yaw_anchored_) {
    m.flags |= kFlagYawAmbiguous;
  }
  x[kExPath] = kPathRing;
  x[kExYawSource] = static_cast<double>(imu ? YawSource::kImu : YawSource::kContinuity);
  x[kExInliersRing] = r.inliers_outer + r.inliers_inner;
  x[kExAttemptedRing] = r.attempted_outer + r.attempted_inner;
  x[kExSigma] = r.sigma_px;
  x[kExRange] = pose_CT.t_CT.z();
  // Covariance: the fit's 5 parameters (tilt about x_T, y_T; centre) and the held yaw, pushed
  // through the output map numerically. The yaw's variance is the last fix's grown with age
  // (the vehicle may have turned; a circle cannot tell). A yaw error also swings x/y about
  // the ring's centre, which the Jacobian carries.
  const double sigma = std::max(r.sigma_px, 0.05);
  Eigen::LDLT<Mat5> ldlt(r.information);
  if (ldlt.info() == Eigen::Success && r.information.diagonal().minCoeff() > 0) {
    Mat6 cov_in = Mat6::Zero();
    cov_in.topLeftCorner<5, 5>() = sigma * sigma * ldlt.solve(Mat5::Identity());
    // The carried yaw's error grows with its age: the configured drift rate, and at least a
    // fifth of the rotation the motion bounds allow since the last H fix (so that the carried
    // yaw lies within 5σ whenever the bounds hold).
    const double drift = std::max(settings_.ring_cue_yaw_drift_rad_s * age_s,
                                  settings_.motion.max_rotation_rad(age_s) / 5);
    cov_in(5, 5) = prev_yaw_var_ + drift * drift;
    frame_noise_.rotation_rad = std::sqrt(cov_in(0, 0) + cov_in(1, 1) + cov_in(5, 5));
    frame_noise_.shift_m = std::sqrt(cov_in(2, 2) + cov_in(3, 3) + cov_in(4, 4));
    const Vec6 f0 = output_of(m.target_from_body);
    Mat6 J;
    for (int k = 0; k < 6; ++k) {
      constexpr double kStep = 1e-6;
      PlanarPose p = r.pose;
      double dyaw = 0;
      if (k < 5) {
        Vec6 d = Vec6::Zero();
        if (k < 2) {
          d.head<3>() = kStep * r.pose.R_CT.col(k);
        } else {
          d(k + 1) = kStep;
        }
        p = perturbed(r.pose, d);
      } else {
        dyaw = kStep;
      }
      Vec6 df = output_of(body_from_camera_pose(with_yaw(p, yaw + dyaw))) - f0;
      for (int a = 3; a < 6; ++a) {
        df(a) = wrap_pi(df(a));
      }
      J.col(k) = df / kStep;
    }
    m.covariance = J * cov_in * J.transpose();
  }
  // The ring fix is the next frame's prior, in the detector's labelling of the H (its
  // continuity compares rotations: a half turn must not creep in); the H state (prev_*: time,
  // yaw) stays the last H fix's, so the age limit and the yaw's continuity count from the H.
  have_latest_ = true;
  latest_pose_CT_ = pose_CT;
  latest_noise_ = frame_noise_;
  if (prev_flipped_) {
    latest_pose_CT_.R_CT = pose_CT.R_CT * rotz(kPi);
  }
  latest_t_ns_ = t_ns;
  return true;
}

}  // namespace deckhand::hmarker
