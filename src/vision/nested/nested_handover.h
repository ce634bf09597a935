#pragma once
// Which marker of a nested target to read (issue 20), family-independent: the outer marker
// while its features are in view, the inner one once they start to leave it, with hysteresis
// so the choice does not chatter in the band where both are seen.
//
// A marker is described by key points in T (the moiré lights, the H's 12 vertices). From a body
// pose (predicted: the last output; or measured: this frame's) they are projected through the
// camera model:
//   outer margin   the smallest distance of an outer key point inside the image border, in px
//                  (negative when outside; −1e6 behind the camera or past the lens' reach);
//   inner size     the larger side of the inner key points' bounding box in the image, px.
// Rule (outer_margin m, inner size s, the current choice):
//   outer → inner  when m < leave_margin_px and s >= inner_min_size_px;
//   inner → outer  when m >= return_margin_px (> leave_margin_px: the hysteresis band), or
//                  s < 0.85 × inner_min_size_px.
//
// Value type; reentrant (const after construction); no allocation.
#include <array>
#include <cstdint>
#include <span>

#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace deckhand::nested {

enum class Source : std::uint8_t { kOuter = 0, kInner = 1 };

struct HandoverSettings {
  double leave_margin_px = 8;    // outer → inner below this outer margin
  double return_margin_px = 40;  // inner → outer at or above it
  double inner_min_size_px = 40;
};

struct Visibility {
  double outer_margin_px = -1e6;
  double inner_size_px = 0;
  double inner_margin_px = -1e6;
};

class Handover {
 public:
  static constexpr std::size_t kMaxPoints = 16;
  static constexpr double kSizeHysteresis = 0.85;

  Handover(const CameraModel& camera, const CameraMount& mount, std::span<const Vec3> outer_T,
           std::span<const Vec3> inner_T, const HandoverSettings& settings);

  Visibility visibility(const Pose& target_from_body) const noexcept;
  Source preferred(const Visibility& v, Source current) const noexcept;
  const HandoverSettings& settings() const noexcept { return settings_; }

 private:
  // Distance inside the image border of a target point's pixel (negative outside), or −1e6.
  double margin_of(const Pose& T_C, const Vec3& p_T, Vec2* px) const noexcept;

  CameraModel camera_;
  CameraMount mount_;
  std::array<Vec3, kMaxPoints> outer_{};
  std::array<Vec3, kMaxPoints> inner_{};
  std::size_t n_outer_ = 0, n_inner_ = 0;
  double max_radius2_n_ = 0;  // squared normalised radius of the image corners (× 1.5²)
  HandoverSettings settings_;
};

}  // namespace deckhand::nested
