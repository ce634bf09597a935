#pragma once
// Pose of a planar target from 2D–3D correspondences, in Eigen, written for this project:
//
//  • homography by the normalised DLT (fixed-size 9×9 normal equations, no allocation);
//  • IPPE (Collins & Bartoli, "Infinitesimal Plane-based Pose Estimation", IJCV 2014): from the
//    homography's Jacobian at the model centroid, the two rotations that a plane seen in
//    perspective cannot tell apart to first order, each with its least-squares translation;
//  • Levenberg–Marquardt refinement of both on the reprojection error;
//  • choice: the smaller reprojection error, unless the two are within `ambiguity_ratio` of each
//    other, in which case continuity (closest to the previous rotation) and then gravity
//    (tilt closest to the expected one) decide, and the result says which did.
//
// Model points are (X, Y) on the target plane z = 0 of T; observations are undistorted
// normalised image coordinates (x/z, y/z). The pose maps T to C: X_C = R_CT X_T + t_CT.
//
// Reentrant; no allocation (spans in, fixed-size values out).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>

#include "geometry/pose.h"

namespace deckhand::hmarker {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct PlanarPose {
  Mat3 R_CT = Mat3::Identity();
  Vec3 t_CT = Vec3::Zero();
  double rms = 0;  // reprojection error, normalised image units
  Pose target_from_camera() const { return Pose{R_CT, t_CT}.inverse(); }
};

// Perturbation convention everywhere in hmarker: R ← exp([ω]×) R, t ← t + δt, so the
// parameter vector is (ω, δt), both in the camera frame.
PlanarPose perturbed(const PlanarPose& p, const Vec6& delta);

std::optional<Mat3> homography_dlt(std::span<const Vec2> model, std::span<const Vec2> image);

struct IppeSolutions {
  PlanarPose first, second;
};
// Both IPPE poses for a homography (model plane → normalised image). `model` and `image` give
// the centroid for the Jacobian and the points for the translations.
std::optional<IppeSolutions> ippe_from_homography(const Mat3& H, std::span<const Vec2> model,
                                                  std::span<const Vec2> image);

struct LmOptions {
  int max_iterations = 20;
  double huber_k = 0;  // 0: plain least squares; else Huber threshold (normalised units)
};
// Refines in place; returns false when the normal equations degenerate. `information` (if
// given) receives JᵀJ at the solution, for a covariance.
bool refine_pose_lm(PlanarPose& pose, std::span<const Vec2> model, std::span<const Vec2> image,
                    const LmOptions& options = {}, Mat6* information = nullptr);
double reprojection_rms(const PlanarPose& pose, std::span<const Vec2> model,
                        std::span<const Vec2> image);

struct PnpPriors {
  const Mat3* previous_R_CT = nullptr;  // continuity
  // Bound on the rotation since previous_R_CT: continuity decides only when the two branches
  // are further apart than twice this (0: no bound); else gravity, else unresolved.
  double previous_max_rotation_rad = 0;
  const Vec3* expected_z_T_in_C = nullptr;  // gravity: expected direction of z_T (into the deck)
  double ambiguity_ratio = 1.3;             // rms_second / rms_first below this: ambiguous
};

enum class PnpChoice : std::uint8_t { kReprojection, kContinuity, kGravity, kUnresolved };

struct PnpResult {
  PlanarPose pose;
  PlanarPose alternative;
  PnpChoice choice = PnpChoice::kReprojection;
  Mat6 information = Mat6::Zero();
  bool ok = false;
};

PnpResult solve_planar_pnp(std::span<const Vec2> model, std::span<const Vec2> image,
                           const PnpPriors& priors = {}, const LmOptions& lm = {});

}  // namespace deckhand::hmarker
