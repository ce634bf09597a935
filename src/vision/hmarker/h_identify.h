#pragma once
// Identification of the H among line segments (Lin et al. §3.4 layer 4, §3.5, §3.6), in
// "ideal" pixel coordinates (distortion removed from the segment ends, intrinsics kept, so
// tolerances stay in pixels):
//
//  1. the H's outline lies on two pencils of lines: four along the major axis at
//     y ∈ {−W, −I, +I, +W} and four across it. Candidate major-axis directions are the peaks of
//     the length-weighted segment angle histogram;
//  2. collinear segments of a direction are merged into lines; four (or three, one missing) whose
//     spacing matches the model's pattern within a tolerance, whose polarity (dark → light
//     normal) matches each line's side of the paint, and whose scale is plausible for the
//     altitude, form a candidate;
//  3. along the axis, the crossbar edges (their polarity says which is which), the upright ends
//     and the extent of the upright edges give the centre and the scale: an affine hypothesis;
//  4. every segment is assigned to the model edge it lies on (direction, offset, overlap,
//     polarity) and a plane→image homography is fitted to the assignments (line–point DLT),
//     three rounds with shrinking tolerance; missing lines follow from the model (pattern
//     reconstruction);
//  5. the eight lines are re-fitted from their segments (or taken from the homography when no
//     segment is left: reconstruction) and the 12 vertices are their intersections (vertex
//     refinement), numbered by the vertex map of the model. The half-turn ambiguity remains and
//     is resolved later (yaw continuity / IMU).
//
// Thread model: thread-bound (owns fixed-size work buffers); identify() allocates nothing.
#include <array>
#include <cstdint>
#include <span>

#include "geometry/pose.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/h_model.h"

namespace deckhand::hmarker {

// Homography (plane → image) from line–point incidences and point correspondences, by the
// normalised DLT on its inverse. Exposed for tests.
struct LinePointConstraint {
  Vec3 plane_line;  // a·x + b·y + c = 0 on the plane
  Vec2 image_point;
};
struct PointConstraint {
  Vec2 plane_point, image_point;
  double weight = 1.0;
};
struct IdealSegment {
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();  // ends, ideal pixels
  Vec2 normal = Vec2::Zero();               // dark → light, unit
  double length = 0;
  std::int32_t source = -1;  // index of the detector segment
  Vec2 dir() const { return (b - a) / length; }
  Vec2 mid() const { return 0.5 * (a + b); }
};

struct IdentifyParams {
  double direction_tolerance_deg = 9;  // segments of the major-axis family
  double cross_tolerance_deg = 30;     // segments of the across family (perspective skew)
  double line_merge_px = 2.0;          // collinear segments: offset difference
  double pattern_tolerance = 0.06;     // line spacing vs model, share of the H width
  double min_scale_px_per_m = 100;     // plausible image scale of the target plane
  double max_scale_px_per_m = 2000;
  // Along-axis scale / across-axis scale: cos of the relative tilt (deck ±15° plus the body's
  // own tilt), and perspective. Oblique photographs need a wider range.
  double min_aspect = 0.8, max_aspect = 1.25;
  double min_support = 0.35;  // outline share covered by assigned segments
  double min_segment_px = 6;
  int max_hypotheses = 4;
};

struct HCandidate {
  Mat3 H = Mat3::Identity();        // plane (x, y, 1) → ideal pixels
  std::array<Vec2, 12> vertices{};  // ideal pixels, model vertex order
  std::array<bool, 8> line_seen{};  // y_lines 0..3 then x_lines 0..3 backed by segments
  int lines_seen = 0;
  double support = 0;      // share of the projected outline covered by segments
  double assigned_px = 0;  // length of assigned segments
  bool reconstructed = false;
  int perpendicular_junctions = 0;  // layer-4 chain figure of the assigned segments
};

class HIdentifier {
 public:
  static constexpr std::size_t kMaxSegments = 768;
  static constexpr std::size_t kMaxLines = 48;

  HIdentifier(const HModel& model, const IdentifyParams& params = {});

  // Candidates among `segs`, best support first; returns the count written to `out`.
  std::size_t identify(std::span<const IdealSegment> segs, BoundedVector<HCandidate>& out);

  // Assignment + homography refinement from an initial guess (also used for tracking).
  bool fit(std::span<const IdealSegment> segs, const Mat3& H0, HCandidate& out);

  const IdentifyParams& params() const noexcept { return params_; }
  void set_scale_range(double min_px_per_m, double max_px_per_m) noexcept {
    params_.min_scale_px_per_m = min_px_per_m;
    params_.max_scale_px_per_m = max_px_per_m;
  }

 private:
  struct Line {
    double rho = 0, weight = 0;
    double s_min = 0, s_max = 0;
    int polarity = 0;  // +1: normals along +n, −1: along −n, 0: mixed
    std::array<std::int16_t, 24> members{};
    int n_members = 0;
  };
  struct Assignment {
    std::int16_t seg = -1;
    std::int8_t line = -1;  // 0..3 y_lines, 4..7 x_lines
  };
  void try_direction(std::span<const IdealSegment> segs, double theta,
                     BoundedVector<HCandidate>& out);
  void try_pattern(std::span<const IdealSegment> segs, const Vec2& o, const Vec2& d, const Vec2& n,
                   const std::array<int, 4>& lines, double alpha, double beta,
                   BoundedVector<HCandidate>& out);
  bool assign(std::span<const IdealSegment> segs, const Mat3& H, double tol_px, int& n_assigned);
  void add_candidate(const HCandidate& c, BoundedVector<HCandidate>& out);

  HModel model_;
  IdentifyParams params_;
  std::array<Line, kMaxLines> lines_{};
  int n_lines_ = 0;
  std::array<std::int16_t, kMaxSegments> fam_{};
  std::array<Assignment, kMaxSegments> assigned_{};
  std::array<LinePointConstraint, 2 * kMaxSegments> line_constraints_{};
  std::array<PointConstraint, 80> point_constraints_{};
  int n_assigned_ = 0;
};

bool homography_from_constraints(std::span<const LinePointConstraint> lines,
                                 std::span<const PointConstraint> points, Mat3& H);

}  // namespace deckhand::hmarker
