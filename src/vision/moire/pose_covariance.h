#pragma once
// The 1σ of a moiré pose and of the lights-only PnP pose from the frame's own measured noise
// (issue 18: "a reported σ is a promise").
//
// Both poses are linearised in the same six parameters of the camera: ξ = (w, c), w a small
// rotation in T (R_TC ← exp([w]×)·R_TC) and c the camera position in T.
//   lights   every light centroid gives two rows of the reprojection Jacobian; its noise σ_n
//            (normalised units) is measured from the fit's own residual, pooled with a prior so
//            that a lucky five-point fit cannot claim a tiny σ;
//   fringes  each window used for the tilt gives one row, dΦ/dξ of the phase at the principal
//            point (the phase depends on the ray direction only, so the row has no c part),
//            with the window's phase σ (white noise through the fit's Gram matrix, inflated for
//            the correlation of neighbouring samples, plus a floor for what the fit cannot
//            see: the triangle wave's harmonic leak, the lights' error through the tilt step).
// The information of both is summed and inverted (ξ covariance), then carried to the body pose
// (x, y, z, roll, pitch, yaw of R_TB) through the mount by a finite-difference Jacobian.
//
// Plain arrays and a fixed summation order: the figures are CSV columns and must be the same
// bits on every build. Free functions; reentrant; no allocation.
#include <array>

#include "vision/moire/moire_attitude.h"
#include "vision/moire/planar_pose.h"
#include "vision/moire/refraction.h"

namespace deckhand::moire {

using Mat6 = std::array<std::array<double, 6>, 6>;

// Σ JᵀJ of the light reprojection residuals (normalised units) at `pose` over ξ, and the
// residual sum of squares.
struct LightInformation {
  Mat6 jtj{};
  double rss = 0;
  int rows = 0;
};
LightInformation light_information(const PlanarPoints& pts, const CameraPoseCT& pose);

// σ_n² of a centroid (normalised units²): the residual's own estimate with `dof` degrees of
// freedom pooled with a prior σ0 worth `prior_dof` of them.
double pooled_variance(double rss, int dof, double sigma0, double prior_dof);

// Adds one fringe row: the window's measured offset ε = p(R) (moire_attitude.h), the mean of
// Φ(R·b) over the window's model rays b, with 1σ `sigma_rad` (its dp/dw row, from up to eight
// of the rays).
void add_fringe_information(const WindowOptics& optics, const ModelPoints& points,
                            const CameraPoseCT& pose, double sigma_rad, Mat6* info);

// Inverse of a symmetric positive definite 6×6 (false when singular).
bool invert6(const Mat6& a, Mat6* inv);

// Covariance of the body pose (x, y, z [m]; roll, pitch, yaw [rad] of R_TB) from the ξ
// covariance at `pose`, through camera_from_body (the inverse of the mount's body_from_camera).
Mat6 body_covariance(const Mat6& cov_xi, const CameraPoseCT& pose, const Pose& camera_from_body);

// The in-frame cross-check: two body poses, each with its own covariance, compared axis by axis
// (x, y, z, roll, pitch, yaw; angles wrapped) against k·√(σa² + σb²).
struct CrossCheck {
  bool agree = true;
  double worst_ratio = 0;  // max |difference| / √(σa² + σb²) over the axes
  int worst_axis = -1;
};
CrossCheck cross_check(const Pose& a, const Mat6& cov_a, const Pose& b, const Mat6& cov_b,
                       double k_sigma);

}  // namespace deckhand::moire
