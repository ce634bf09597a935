#pragma once
// Locating a grating window in the image and sampling it (paper §III.A, Fig. 8).
//
// A plan puts `lines` sample lines along the window's measuring axis, inset from its edges,
// with knots every kSegmentSamples samples. Each knot carries its distorted pixel position
// (Q16.16), its camera-frame ray, and the reference phase Φ the current pose predicts there
// (exact refraction). Between knots the position and the phase are interpolated in integers,
// so the inner loop is integer-only: bilinear fetch (Q8 weights) of a linearised channel and
// one DftSums::add per sample, summed per knot interval ("segment") so occluded or saturated
// stretches can be dropped later. A double-precision twin samples the same plan with exact
// arithmetic for the agreement tests.
//
// Value types; sampling functions are reentrant and do not allocate.
#include <array>
#include <cstdint>

#include "core/image.h"
#include "geometry/camera_model.h"
#include "targets/target_file.h"
#include "vision/moire/phase_dft.h"
#include "vision/moire/planar_pose.h"
#include "vision/moire/refraction.h"

namespace deckhand::moire {

inline constexpr int kMaxLines = 8;
inline constexpr int kSegmentShift = 3;
inline constexpr int kSegmentSamples = 1 << kSegmentShift;  // samples per knot interval
inline constexpr int kMaxKnotsPerLine = 65;                 // 512 samples per line at most
inline constexpr int kMaxKnots = kMaxLines * kMaxKnotsPerLine;
inline constexpr int kMaxSegments = kMaxLines * (kMaxKnotsPerLine - 1);

// Which intensity the fringe signal is built from (measured in docs/moire.md).
enum class SampleChannel : std::uint8_t {
  kLuma,     // Y (YUYV, GREY) or BT.601 luma of RGB
  kBandSum,  // R + G + B, as the paper does (RGB24 only; Y elsewhere)
  kGreen,    // G alone (RGB24 only; Y elsewhere)
};

// 8-bit code → linear intensity in Q12 (0..4095). YUYV luma is BT.601 limited range (16–235,
// what V4L2 YUYV cameras deliver); GREY and RGB24 are full range. With linearisation off the
// code is only rescaled.
struct ChannelLut {
  std::array<std::uint16_t, 256> lin{};
  static ChannelLut make(double gamma, bool linearize, PixelFormat format);
};
// The same mapping in double, for the reference path.
double linear_from_code(int code, double gamma, bool linearize, PixelFormat format);

struct Knot {
  std::int32_t x_q16 = 0, y_q16 = 0;
  Turns theta = 0;
  bool inside = false;  // the 2×2 bilinear footprint is inside the image
};

struct KnotGeometry {
  Vec2 pixel = Vec2::Zero();
  Vec3 ray_C = Vec3::UnitZ();  // camera-frame ray through the knot (unnormalised)
  double theta_rad = 0;        // unwrapped reference phase at the knot
};

struct PlanSettings {
  int lines = 6;
  double sample_spacing_px = 1.2;
  double edge_margin_px = 3.0;
  // Low over the target a window is 400 px long; beyond this many segments per line the spacing
  // grows instead (precision there is the lights', not the fringe noise: docs/moire.md).
  int max_segments_per_line = 16;
};

struct WindowPlan {
  int lines = 0;
  int knots_per_line = 0;
  bool valid = false;
  std::array<Knot, kMaxKnots> knot{};
  std::array<KnotGeometry, kMaxKnots> geom{};
  // The window's start (s = s0, across-centre) under the planning pose: eq. 10 needs it.
  Vec3 start_ray_C = Vec3::UnitZ();
  Vec2 start_pixel = Vec2::Zero();
  double start_theta_rad = 0;

  int segments_per_line() const noexcept { return knots_per_line - 1; }
  int segment_count() const noexcept { return lines * segments_per_line(); }
  const Knot& at(int line, int k) const noexcept {
    return knot[static_cast<std::size_t>(line * knots_per_line + k)];
  }
  const KnotGeometry& geom_at(int line, int k) const noexcept {
    return geom[static_cast<std::size_t>(line * knots_per_line + k)];
  }
};

// Builds the plan for `window` seen by the camera at `pose` (target → camera).
void build_window_plan(const CameraModel& camera, const CameraPoseCT& pose,
                       const MoireWindow& window, const WindowOptics& optics,
                       const PlanSettings& settings, WindowPlan* plan);

struct SegmentSums {
  std::array<DftSums, kMaxSegments> sums{};
  std::array<std::uint16_t, kMaxSegments> saturated{};  // samples left out: a clipped pixel
  std::array<bool, kMaxSegments> sampled{};             // both knots inside the image
};

// Fixed-point sampling of every segment of `plan`.
void sample_window_fixed(const ImageView& image, const WindowPlan& plan, SampleChannel channel,
                         const ChannelLut& lut, SegmentSums* out) noexcept;

// Double twin: exact positions, exact bilinear weights, exact linearisation, exact twiddles.
struct SegmentSumsF {
  std::array<DftSumsF, kMaxSegments> sums{};
};
void sample_window_double(const ImageView& image, const WindowPlan& plan, SampleChannel channel,
                          double gamma, bool linearize, SegmentSumsF* out) noexcept;

}  // namespace deckhand::moire
