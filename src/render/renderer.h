#pragma once
// Physically modelled renderer of the reference targets (MT-1 moiré board, H-1 helipad marker)
// as a given camera sees them: the ground-truth frame source for every vision test, benchmark
// and the closed-loop simulator. docs/render.md describes the model; the physics tests in
// tests/unit/render/ measure its images against closed-form optics.
//
// Per output pixel: S×S sub-pixel rays through the exact inverse of the camera's distortion
// (CameraModel::undistort_pixel, tabulated once per camera), intersected with the target plane.
//   MT-1: top Ronchi ruling at z = 0, exact Snell refraction into the gap (n, d, δ from the target
//         file), bottom ruling at z = d, uniform white backlight; the rulings' product is
//         integrated analytically over each sub-pixel's footprint, so the fine carrier never
//         aliases. Red lights with per-light hotspot and brightness; opaque occluder quads.
//   H-1:  white H and ring (or dark-on-light, per the target file) on a textured deck, worn
//         paint, clutter, occluders above the deck with parallax, glare, rain, gradient.
// Then motion blur (time samples over the exposure), Gaussian PSF, exposure, shot and read
// noise, gamma, 8-bit quantisation, and the camera file's pixel format (GREY; RGB24; YUYV from
// the RGB with BT.601 limited-range integer coefficients, chroma from the pixel pair's mean).
//
// Same camera, target and request → the same bytes on every architecture (own PRNG, own
// Gaussian sampler, own elementary functions; see det_math.h).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "geometry/camera_file.h"
#include "geometry/pose.h"
#include "targets/target_file.h"

namespace deckhand::render {

// ---- scene options (value types; reentrant) --------------------------------------------------

struct LightAppearance {                 // per moiré light, for realistic renders (issue 4)
  Vec2 hotspot_offset_m = Vec2::Zero();  // brightness centroid offset from the disc centre
  double brightness = 1.0;               // relative radiance
};

struct MoireSceneOptions {
  std::array<LightAppearance, 5> lights{};     // A..E
  double backlight_gain = 1.0;                 // exposure changes / saturation
  double backlight_gradient = 0.0;             // relative non-uniformity across the board
  std::vector<std::array<Vec2, 4>> occluders;  // opaque quads on the board (T, metres)
};

struct HSceneOptions {
  double paint_dn = 230, deck_dn = 40;        // nominal grey levels (light-on-dark)
  double wear = 0.0;                          // 0..1 worn paint (texture on the white)
  std::vector<std::vector<Vec2>> occluders;   // polygons in T that hide the marker
  double occluder_height_m = 0.0;             // above the deck (negative z) for parallax
  int clutter_count = 0;                      // random bright/dark shapes on the deck
  bool draw_marker = true, draw_ring = true;  // marker-free / ring-only deck frames
  double glare_strength = 0.0;                // added radiance at the centre (1 = full scale)
  Vec2 glare_center_px = Vec2::Zero();
  double glare_radius_px = 0;
  int rain_streaks = 0;
  double illumination_gradient = 0.0;  // relative, across the image (left → right)
  // Additions to the fixed API:
  double occluder_dn = 90;  // nominal grey level of the occluders
};

struct RenderRequest {
  Pose target_from_body;  // body pose in T at mid-exposure (SPEC §1)
  // If set: motion blur. The body moves at constant velocity (position and rotation) through
  // target_from_body at mid-exposure to this pose at the end of the exposure, i.e. over
  // [mid - (end - mid), end]; the frame integrates that interval.
  std::optional<Pose> target_from_body_end;
  CameraMount mount = CameraMount::spec_default();
  int supersample = 2;         // per axis (1..8)
  std::uint64_t seed = 1;      // per-frame randomness: noise, rain
  bool noise = true;           // shot + read noise (SensorModel of the camera)
  double exposure_gain = 1.0;  // scales all radiance before the sensor
  MoireSceneOptions moire;
  HSceneOptions h;
  // Additions to the fixed API:
  std::uint64_t scene_seed = 1;  // static scene content: textures, clutter
  int max_time_samples = 32;     // motion blur: upper bound on time samples
};

struct RenderStats {
  double h_occluded_fraction = 0;  // of the H's area hidden by occluders (0..1)
  // Additions:
  int time_samples = 1;                // exposure sub-frames used (motion blur)
  std::uint32_t saturated_values = 0;  // pixel channels clipped at full scale
  // Ground truth at mid-exposure, distorted pixel coordinates (SPEC §2):
  std::array<Vec2, 5> light_px{};           // projected light centres A..E
  std::array<Vec2, 5> light_centroid_px{};  // projected brightness centroids (with hotspot)
  std::array<bool, 5> light_in_view{};
  std::array<Vec2, 12> h_corner_px{};  // HMarkerTarget::vertices(), projected
  int h_corners_in_view = 0;
};

// Per-light hotspot offsets and brightness drawn from `seed` (offset uniform in a disc of
// radius max_offset_m, brightness uniform in [1 - spread, 1 + spread]); what issue 4 calls
// realistic lights. Reentrant.
std::array<LightAppearance, 5> random_light_appearance(std::uint64_t seed, double max_offset_m,
                                                       double brightness_spread);

// Thread-bound: construct once (tabulates the camera's rays, ~0.1 s), render many frames from
// one thread. render_into() does not allocate as long as the supersample factor, the clutter
// count (≤ 256) and the occluder vertex count stay within what the renderer has seen before.
class Renderer {
 public:
  Renderer(const CameraFile& camera, const TargetFile& target);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders into `out` (size = frame_bytes()); no allocation per frame. Throws
  // std::invalid_argument if `out` has the wrong size or the request is out of range.
  RenderStats render_into(const RenderRequest& req, std::span<std::uint8_t> out);
  std::vector<std::uint8_t> render(const RenderRequest& req, RenderStats* stats = nullptr);

  std::size_t frame_bytes() const noexcept;
  const CameraModel& camera() const noexcept;
  const SensorModel& sensor() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace deckhand::render
