#pragma once
// Camera pose from the five lights: the paper's similar-triangle altitude (eq. 1) and
// light-line yaw (eq. 17), and the full planar pose (homography, then Gauss–Newton on the
// reprojection error, with the mirror solution of the planar ambiguity tried too).
//
// Image points are undistorted normalised coordinates (x/z, y/z) in C. Poses here are camera
// poses: R_CT, t_CT (p_C = R_CT p_T + t_CT). All arithmetic is + − × ÷ √ in a fixed order
// (no Eigen reductions longer than 3, no libm), so results are bit-identical on every target.
//
// Free functions; reentrant; no allocation.
#include <array>
#include <cstdint>

#include "geometry/pose.h"

namespace deckhand::moire {

struct CameraPoseCT {
  Mat3 R_CT = Mat3::Identity();
  Vec3 t_CT = Vec3::Zero();
  Vec3 camera_in_target() const;  // p_TC
  Mat3 R_TC() const;
};

// Up to five correspondences, target plane points (z = 0) ↔ normalised image points.
struct PlanarPoints {
  std::array<Vec2, 5> target_m{};
  std::array<Vec2, 5> image_n{};
  int count = 0;
  void add(const Vec2& t, const Vec2& n) {
    target_m[static_cast<std::size_t>(count)] = t;
    image_n[static_cast<std::size_t>(count)] = n;
    ++count;
  }
};

// Homography H with image ∝ H·[X Y 1]ᵀ (least squares with h33 = 1; 4 or 5 points).
bool fit_homography(const PlanarPoints& pts, Mat3* H);

enum class PnpInit : std::uint8_t { kHomography, kLevel };

struct PnpResult {
  CameraPoseCT pose;
  PnpInit init = PnpInit::kHomography;  // which start the refinement came from
  double rms_residual_n = 0;            // RMS reprojection residual, normalised units
  int iterations = 0;
  bool used_mirror = false;  // the mirrored start of the planar ambiguity won
  bool ok = false;
  // Four lights with three on a line fit two poses (the board turned about that line); when the
  // other one fits about as well it is here and `ambiguous` is set.
  bool ambiguous = false;
  CameraPoseCT alternative;
};

// Gauss–Newton on the reprojection error from `start` (max_iter steps).
PnpResult refine_pnp(const PlanarPoints& pts, const CameraPoseCT& start, int max_iter = 10);
// Homography start, refined; the mirrored ambiguity is also refined and the better one kept.
// When the homography is undetermined (four points, three of them collinear: A, B, C and one
// corner) the start is the level-camera pose of the paper's eqs. 1 and 17 instead.
PnpResult solve_planar_pnp(const PlanarPoints& pts);

// The paper's view of the lights: image plane parallel to the target, so the image is a
// similarity of the layout; its scale is the altitude (eq. 1), its rotation the yaw (eq. 17).
// Least squares over all points.
bool level_pose_from_points(const PlanarPoints& pts, CameraPoseCT* pose);

// Refines rotation about the camera's optical axis and the camera position with the optical
// axis direction in T held fixed (the moiré measured it): 4 unknowns, light residuals only.
PnpResult refine_with_fixed_axis(const PlanarPoints& pts, const CameraPoseCT& start,
                                 int max_iter = 10);

// Paper eq. 1: altitude from similar triangles, averaged over the given edges. `edges` hold
// index pairs into pts and the physical lengths; normalised image coordinates make f = 1.
double altitude_similar_triangles(const PlanarPoints& pts, const std::array<int, 8>& edge_index,
                                  int edge_count);

// Rotation that turns unit vector a into unit vector b by the shortest arc.
Mat3 rotation_between(const Vec3& a, const Vec3& b);
// Nearest rotation to a nearly orthogonal matrix (Newton polar iteration).
Mat3 orthonormalize(const Mat3& M);
// R·exp([w]×) — small rotations only need first-order accuracy, but this is exact (Rodrigues).
Mat3 rotation_exp(const Vec3& w);

// Solves A x = b for small dense systems by Gaussian elimination with partial pivoting.
// Returns false when singular. N <= 9.
template <int N>
bool solve_linear(std::array<std::array<double, N>, N> A, std::array<double, N> b,
                  std::array<double, N>* x);

}  // namespace deckhand::moire
