#pragma once
// Time-of-flight depth frames of a landing deck with exact ground truth (issue 11): the test and
// benchmark source for the deck-plane fit, as Renderer is for the grey-level estimators.
//
// Scene: the deck is the square |x|, |y| ≤ deck_half_size_m of the target plane z = 0 (T moves
// with the deck, so a pitching deck is a pose of B in T); beyond it the floor, floor_drop_m
// below. Per depth pixel, S×S sub-pixel rays through the depth camera's exact inverse
// distortion hit the deck or the floor. A ToF pixel integrates the phase of every return in its
// footprint, so where a pixel straddles the deck's edge the value is the amplitude-weighted
// (1/d²) mean of the two depths: a "flying pixel" between them. Then noise along the ray with the
// camera's σ0 + k·d², optional fixed-pattern offsets and a range bias on the marker's paint,
// random dropouts, the valid band (outside it: 0 counts), and quantisation to the camera's
// scale.
//
// Same camera and request → the same counts on every architecture (render::Xoshiro256 and
// GaussianSampler; only +, −, ×, ÷ and sqrt).
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "geometry/depth_camera.h"
#include "geometry/pose.h"
#include "targets/target_file.h"

namespace deckhand::render {

struct DepthSceneOptions {
  double deck_half_size_m = 0.6;
  double floor_drop_m = 1.0;      // floor below the deck (toward +z_T)
  bool noise = true;              // the camera's σ(d) along the ray
  double invalid_fraction = 0.0;  // pixels that return nothing (0 counts), at random
  int supersample = 3;            // per axis (1..8): flying pixels at the deck edge
  // Systematic errors of real ToF sensors: a per-pixel constant offset (fixed-pattern noise,
  // drawn from scene_seed), and a range offset on the marker's paint (the amplitude-dependent
  // error: the white H and ring return a different phase than the dark deck).
  double fixed_pattern_sigma_m = 0.0;
  std::optional<HMarkerTarget> marker;  // painted on the deck, centred at T's origin
  double paint_range_bias_m = 0.0;
  std::uint64_t scene_seed = 1;
};

struct DepthRenderRequest {
  Pose target_from_body;                            // body pose in T (SPEC §1)
  CameraMount mount = CameraMount::spec_default();  // main camera in B
  std::uint64_t seed = 1;                           // noise and dropouts
  DepthSceneOptions scene;
};

struct DepthRenderStats {
  int invalid_pixels = 0;  // 0 counts (dropouts, outside the valid band, no return)
  int flying_pixels = 0;   // mixed deck/floor returns more than 5 cm from either
  int deck_pixels = 0;     // every sub-ray on the deck
};

// Thread-bound; render_into() does not allocate.
class DepthRenderer {
 public:
  explicit DepthRenderer(const DepthCamera& camera);

  // `out` holds width × height counts. Throws std::invalid_argument on a wrong size or an
  // out-of-range request.
  DepthRenderStats render_into(const DepthRenderRequest& req, std::span<std::uint16_t> out) const;
  std::vector<std::uint16_t> render(const DepthRenderRequest& req,
                                    DepthRenderStats* stats = nullptr) const;

  // The camera-frame depth (the camera's kind) of the deck plane along pixel (u, v)'s ray, or 0
  // if that ray misses it: ground truth for tests.
  double deck_depth_m(const DepthRenderRequest& req, double u, double v) const;

  const DepthCamera& camera() const noexcept { return camera_; }

 private:
  DepthCamera camera_;
};

}  // namespace deckhand::render
