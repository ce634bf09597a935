#pragma once
// The helipad ring as a stand-alone pose cue, for frames where the H itself is too occluded to
// be identified (docs/hmarker.md, "Ring cue"). Given a prior pose C ← T (the last fix):
//
//  1. edge points: along the normals of the ring's two edge circles as the prior projects them,
//     a 1-D search (± a share of the predicted radius, so a frame's worth of motion is covered)
//     for peaks of the directional derivative with the paint's polarity — up to two per normal,
//     sub-pixel by a parabola — then undistorted (the conic lives in undistorted normalised
//     coordinates, where a circle's image is exactly an ellipse);
//  2. per circle, a deterministic RANSAC over 5-point ellipses (fixed-seed integer generator,
//     samples spread around the circle), each hypothesis and the final refit by the direct
//     ellipse-specific least-squares fit (Fitzgibbon, Pilu & Fisher 1999, in the numerically
//     stable form of Halíř & Flusser 1998), inliers by Sampson distance in pixels;
//  3. the circle's pose from the conic (the cone of rays through the ellipse cut by the planes
//     whose section is a circle of the known radius): centre and plane normal, two solutions;
//     the one closer to the prior's normal is kept (continuity), gravity decides when the two
//     are equally close;
//  4. geometric refinement: Gauss–Newton (Huber, then Tukey) of the 5 observable pose
//     parameters (2 tilt, 3 translation) on the distances of the back-projected edge points to
//     both circles on the target plane, after a second, narrow search from the fitted pose;
//  5. checks: the share of the ring's perimeter supported (5° bins, either edge) and the angle
//     it spans, the residual RMS, and the consistency of range, centre and normal with the prior.
//
// A circle has no heading: rotation about its normal is not observable, so the result keeps the
// prior's x_T direction (projected onto the new plane) and the information matrix is over the 5
// other parameters. Callers must say so (kFlagRingOnly) and carry yaw from elsewhere.
//
// Thread model: thread-bound (owns its point buffers, sized at construction); find() allocates
// nothing.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "core/image.h"
#include "geometry/camera_model.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/planar_pnp.h"

namespace deckhand::hmarker {

using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec5 = Eigen::Matrix<double, 5, 1>;

// Conic a x² + b xy + c y² + d x + e y + f = 0 (coefficients in that order).
using ConicCoeffs = Eigen::Matrix<double, 6, 1>;

// Symmetric 3×3 matrix Q of a conic: (x, y, 1) Q (x, y, 1)ᵀ = 0.
Mat3 conic_matrix(const ConicCoeffs& c) noexcept;

// Direct least-squares ellipse fit (Halíř–Flusser form of Fitzgibbon's constrained fit) of the
// points with weight > 0 (all points, weight 1, when `weights` is empty). The points are
// centred and scaled first, so normalised image coordinates and pixels fit equally well.
// nullopt with fewer than 5 weighted points or a degenerate configuration. The result is scaled
// to unit norm; it is always an ellipse (4ac − b² > 0).
std::optional<ConicCoeffs> fit_ellipse_direct(std::span<const Vec2> points,
                                              std::span<const double> weights = {});

// First-order geometric (Sampson) distance of a point from a conic, in the points' units.
double sampson_distance(const Mat3& Q, const Vec2& p) noexcept;

// Robust ellipse fit: deterministic RANSAC (SplitMix64 from `seed`; each 5-point sample takes
// one point from each fifth of the list, so points given in angular order are drawn spread
// around the curve), then two direct refits on the consensus. `inlier` (size of `points`)
// receives 1 for the final inliers (Sampson distance < `threshold`, the points' units), else
// 0. nullopt when fewer than `min_inliers` agree.
std::optional<ConicCoeffs> fit_ellipse_ransac(std::span<const Vec2> points, double threshold,
                                              int iterations, std::uint64_t seed,
                                              std::size_t min_inliers, std::span<double> inlier);

// A circle of known radius in the camera frame.
struct CirclePose {
  Vec3 centre = Vec3::Zero();   // C, metres
  Vec3 normal = Vec3::UnitZ();  // unit plane normal pointing away from the camera (z_T in C)
};

// Both poses of a circle of `radius` whose image, in undistorted normalised coordinates, is the
// conic Q. nullopt when Q is not the image of an ellipse in front of the camera.
std::optional<std::array<CirclePose, 2>> circle_poses_from_conic(const Mat3& Q, double radius);

enum class RingChoice : std::uint8_t { kContinuity, kGravity };

// Which of the two poses: the normal closer to the prior's (continuity); when both are within
// `ambiguity_rad` of it and a gravity aid is given, the one closer to the expected z_T.
int choose_circle(const std::array<CirclePose, 2>& sols, const Vec3& prior_normal,
                  const Vec3* expected_z_T_in_C, double ambiguity_rad, RingChoice* choice);

struct RingCueParams {
  double sample_spacing_px = 3.0;  // along each edge circle (raised above max_normals)
  int max_normals = 360;           // per edge circle
  // First search: ± this share of the predicted radius in pixels, within [min, max].
  double search_fraction = 0.25;
  int min_search_px = 6, max_search_px = 40;
  int fine_search_px = 3;    // second search, from the fitted pose
  double min_gradient = 10;  // DN/px, directional derivative with the paint's polarity
  int ransac_iterations = 128;
  double ransac_threshold_px = 1.5;  // Sampson distance of a RANSAC inlier
  int min_points = 24;               // inliers of one circle's ellipse
  double inlier_px = 1.0;            // final inliers: |distance to the circle| below this
  double huber_px = 1.0, tukey_px = 2.5;
  int iterations = 8;                   // Gauss–Newton steps per refinement
  double min_coverage = 0.35;           // share of the perimeter's 5° bins supported (either edge)
  double min_span_rad = kPi;            // the supported bins must span at least this angle
  double max_rms_px = 0.5;              // of the final inliers' residuals
  double max_range_ratio = 1.3;         // range / prior range within [1/r, r]
  double max_shift_share = 0.3;         // centre displacement from the prior's, share of its range
  double max_normal_change_rad = 0.44;  // 25°: plane normal vs the prior's
  double ambiguity_rad = 0.035;         // 2°: solutions this close to the prior → gravity
};

enum class RingReject : std::uint8_t {
  kNone,
  kNoRing,    // the target has no ring
  kPoints,    // too few edge points
  kEllipse,   // no ellipse supported by enough points
  kConic,     // the ellipse is not the image of a circle in front of the camera
  kRefine,    // the geometric refinement degenerated
  kCoverage,  // too little of the perimeter supported
  kSpan,      // the support spans too small an angle
  kRms,       // residuals too large
  kPrior,     // range, centre or normal inconsistent with the prior
};
const char* to_string(RingReject r) noexcept;

struct RingCueResult {
  bool ok = false;
  RingReject reject = RingReject::kNone;
  PlanarPose pose;                 // C ← T: ring centre and normal; x_T carried from the prior
  CirclePose circle, alternative;  // from the conic (before refinement): chosen and other
  RingChoice choice = RingChoice::kContinuity;
  // JᵀWJ in pixels over (u1, u2, δt): u1, u2 rotate about the plane's x_T and y_T axes
  // (R ← exp([u1 x_T + u2 y_T]×) R), δt moves the centre in C.
  Mat5 information = Mat5::Zero();
  double sigma_px = 0;  // robust residual scale of the inliers
  double rms_px = 0;    // RMS of the inliers' residuals
  double coverage = 0;  // share of the perimeter's bins supported
  double span_rad = 0;  // angle spanned by the supported bins
  int points = 0;       // edge points of the fine search
  int inliers_outer = 0, inliers_inner = 0;
  int attempted_outer = 0, attempted_inner = 0;  // normals searched (in view)
};

class RingCue {
 public:
  RingCue(const CameraModel& camera, const HModel& model, const RingCueParams& params = {});

  // `grey`: the frame (GREY, the camera's size). `prior`: C ← T of the last fix.
  // `expected_z_T_in_C`: gravity aid (the deck's down axis in C), optional.
  const RingCueResult& find(const ImageView& grey, const PlanarPose& prior,
                            const Vec3* expected_z_T_in_C = nullptr);

  // Bounds on the motion since the prior (issue 18: the prior is valid only as far as these
  // reach): the fix's centre may have moved at most `max_shift_m` (plus the swing of a rotation
  // about the optical centre) and its normal turned at most `max_rotation_rad`, on top of the
  // fixed checks of RingCueParams. Kept until changed; infinite by default.
  void set_prior_limits(double max_shift_m, double max_rotation_rad) noexcept {
    limit_shift_m_ = max_shift_m;
    limit_rotation_rad_ = max_rotation_rad;
  }

  const RingCueResult& last() const noexcept { return result_; }
  const RingCueParams& params() const noexcept { return params_; }
  bool usable() const noexcept { return model_.has_ring(); }

  struct EdgePoint {
    Vec2 xn = Vec2::Zero();  // undistorted normalised coordinates
    float scale = 1;         // pixels per metre on the plane at this point (prior pose)
    float residual_px = 0;   // signed distance to the circle after the last refinement
    float weight = 0;
    std::uint8_t circle = 0;  // 0 outer, 1 inner
    bool inlier = false;
  };
  const BoundedVector<EdgePoint>& points() const noexcept { return points_; }

 private:
  void search(const ImageView& grey, const PlanarPose& pose, bool wide);
  bool search_one(const ImageView& grey, const PlanarPose& pose, double r, const Vec2& radial,
                  int circle, int half_window, int max_peaks);
  bool ransac(int circle, ConicCoeffs& best);
  double refine(PlanarPose& pose, int iterations, Mat5* info, double* sigma);
  void support(const PlanarPose& pose, RingCueResult& res) const;

  CameraModel camera_;
  HModel model_;
  RingCueParams params_;
  BoundedVector<EdgePoint> points_;
  // Per-circle views of points_ for the ellipse fits (normalised coordinates and weights).
  std::array<BoundedVector<Vec2>, 2> xy_;
  std::array<BoundedVector<double>, 2> w_;
  std::array<BoundedVector<std::uint32_t>, 2> idx_;  // index into points_
  std::array<int, 2> attempted_{};
  double limit_shift_m_ = 1e300, limit_rotation_rad_ = 1e300;
  RingCueResult result_;
};

}  // namespace deckhand::hmarker
