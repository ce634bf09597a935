#pragma once
// Integrity of the H-marker estimator (issue 18): every `ok` pose is a true pose, and its σ says
// how true.
//
//  • History is a prior with a stated validity (HistoryValidity). From the time since the last
//    good frame and the motion bounds (motion_bounds.h: max speed, max angular rate) follow the
//    largest translation and rotation since then; each piece of history is used only while that
//    keeps the prediction inside the margin its decision needs:
//      – the tracking region: grown by the largest image displacement; dropped when that is
//        more than a fifth of the frame (the full search then costs the same);
//      – the direct fit from the prior's homography: only while the displacement is inside the
//        fit's capture (its first assignment tolerance), else the H is identified in the region;
//      – an IPPE tie decided by continuity: only when the two branches are further apart than
//        twice the largest rotation (hmarker_detector, planar_pnp);
//      – the half turn resolved by continuity, the ring cue's carried yaw: only while the
//        largest rotation stays under kYawMargin (a half turn needs 90°; the rest is noise).
//    A pose found with the prior's help must be reachable from the prior within the bounds
//    (consistent_with_prior); one that is not shows that the prior is wrong (a bound broken, a
//    seek, shuffled frames) and the frame is processed again as a first frame.
//  • Cross-check (cross_check): the H pose (joint edge refinement) against the vertex-only PnP
//    of the same frame, each with its own σ, per output axis; beyond the combined kσ the other
//    IPPE branch is tried, else the frame is lost.
//  • σ (h_pose_covariance): the edge fit's information, with the residual scale measured on the
//    frame, inflated for the correlation of samples along one edge (they share blur, occluder
//    shadows and line-fit errors), floored, and scaled by a factor calibrated on renders
//    (docs/hmarker.md, "Integrity").
//
// Reentrant; no allocation.
#include <Eigen/Core>
#include <array>

#include "geometry/camera_model.h"
#include "geometry/pose.h"
#include "vision/hmarker/edge_refine.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/planar_pnp.h"
#include "vision/motion_bounds.h"

namespace deckhand::hmarker {

// Measurement noise of a prior, added to the motion bounds (an ok pose is within 2 cm and 1°,
// mostly within 1 mm and 0.05°).
inline constexpr double kPriorSlackM = 0.01;
inline constexpr double kPriorSlackRad = 0.0175;  // 1°
// The half turn by continuity: the largest rotation since the prior must stay under this
// (90° decides; 10° are left to the measurement and the bound's own slack).
inline constexpr double kYawMarginRad = 1.396;  // 80°
// The tracking region is used while the largest displacement is under this share of the frame.
inline constexpr double kMaxTrackShare = 0.2;

struct HistoryValidity {
  bool have = false;  // a prior exists and is not older than the configured age limit
  double dt_s = 0;
  double max_translation_m = 0;  // bound + slack
  double max_rotation_rad = 0;   // bound + slack
  double displacement_px = 0;    // largest image displacement of the marker since the prior
  bool track = false;            // search the predicted region
  bool fit = false;              // fit directly from the prior's homography
  bool yaw = false;              // the half turn by continuity
};

// Validity of a prior C ← T `dt_s` old. `max_age_s`: the configured age limit (yaw_continuity_s).
HistoryValidity history_validity(const CameraModel& camera, const HModel& model,
                                 const MotionBounds& bounds, const PlanarPose& prior, double dt_s,
                                 double max_age_s);

// The output vector of a body pose: p_TB and the ZYX angles of R_TB.
Vec6 output_of(const Pose& T_B);

// Covariance of the output vector from the covariance of the pose parameters (ω, δt in C; the
// perturbation of planar_pnp.h), by a numerical Jacobian through the camera mount.
Mat6 output_covariance(const PlanarPose& pose_CT, const Mat6& cov_params, const CameraMount& mount);

// σ model of an H pose from the joint edge refinement (parameters, not yet through the mount):
// (σ_eff / pixel)² (JᵀWJ)⁻¹ with σ_eff = max(residual scale, floor) · √(correlation inflation)
// · scale · (1 + missing_gain · missing share). False when the information is singular.
// Calibrated (axis_scale, missing_gain) on renderer sweeps, seeds 3001–3003 (clean, occluded,
// hard; in order and shuffled) to a median |error|/σ of 0.6 per axis; checked on held-out seeds
// and on the independent renderer (docs/hmarker-integrity.md).
struct HSigmaModel {
  double floor_px = 0.05;
  // Samples along one edge are not independent: the information of n samples on an edge
  // counts as that of n / (1 + (n − 1) ρ) (ρ: correlation of two samples of one edge).
  double edge_correlation = 0.0;
  double scale = 1.0;
  // Per output axis (x y z roll pitch yaw), calibrated on renders: what the edge fit's
  // information does not know (a common dilation of the paint's outline moves z more than
  // the residuals show; docs/hmarker-integrity.md).
  std::array<double, 6> axis_scale{1.64, 1.60, 2.42, 1.71, 1.70, 1.80};
  // σ × (1 + gain · the share of the H's edge samples in view that found no edge): an occluder
  // beside an edge biases the samples next to it, which the residuals of the rest do not show.
  double missing_gain = 2.0;
};
bool h_pose_covariance(const RefineResult& r, const HSigmaModel& model, Mat6& cov_params);
// output_covariance, then D Σ D with D = diag(model.axis_scale).
Mat6 h_output_covariance(const PlanarPose& pose_CT, const Mat6& cov_params,
                         const CameraMount& mount, const HSigmaModel& model);

// The measurement noise of a pose C ← T, as 1σ magnitudes (√trace) of its rotation vector and
// of t_CT: what a pose's own σ says it may be off by. A small marker's tilt is known to a few
// degrees, a frame-scale H's to a few hundredths.
struct PoseNoise {
  double rotation_rad = 0;
  double shift_m = 0;
};
// From the covariance of the pose parameters (ω, δt in C; planar_pnp.h's perturbation), scaled
// by the σ model's largest angle and position factors.
PoseNoise pose_noise(const Mat6& cov_params, const HSigmaModel& model);
// The consistency test's tolerance on top of the bounds: this many combined σ of the magnitude
// (≥ 4σ per axis for a noise in one or two axes, 5σ for an isotropic one).
inline constexpr double kConsistencySigmas = 3.0;

// Could the camera have gone from `prior` to `now` (both C ← T) within the bounds of `v`, given
// the measurement noise of either pose? Both differences (rotation, shift of t_CT) may exceed
// the bounds by kConsistencySigmas combined σ: a prior and a frame that each say they are
// noisy are not contradicted by a difference their noise explains.
bool consistent_with_prior(const PlanarPose& prior, const PlanarPose& now, const HistoryValidity& v,
                           const PoseNoise& prior_noise = {}, const PoseNoise& now_noise = {});

// Vertex-only PnP with its covariance: the 12 vertices of the identification (undistorted
// normalised), both branches; σ of a vertex from their reprojection residuals (floored).
struct VertexPnp {
  bool ok = false;
  PlanarPose best, other;  // smaller and larger reprojection error
  Mat6 cov_best = Mat6::Zero(), cov_other = Mat6::Zero();
  bool decisive = false;  // other.rms ≥ ratio × best.rms: the vertices choose the branch
};
VertexPnp vertex_pnp(std::span<const Vec2> model_vertices, std::span<const Vec2> xn,
                     double floor_normalised, double ratio = 3.0);

// Per output axis: |a − b| ≤ k √(σa² + σb²) on all six (angles wrapped). `worst` receives the
// largest ratio |a − b| / √(σa² + σb²).
bool outputs_agree(const Vec6& a, const Mat6& cov_a, const Vec6& b, const Mat6& cov_b, double k,
                   double* worst = nullptr);

}  // namespace deckhand::hmarker
