#pragma once
// The reference scenes' shaders (shaders.h) set up from a target and a request: what the full
// renderer (renderer.cpp) and the loop renderer (loop_renderer.cpp) build alike each frame —
// the camera's geometry, MoireShader's board, lights and windows, HShader's H and ring and grey
// levels. Each renderer then sets what only it has (the full renderer's occluders, clutter,
// backlight gradient and supersampled optics; the loop renderer's lens-only optics). Internal
// to deckhand_render.
#include <array>

#include "geometry/pose.h"
#include "render/renderer.h"
#include "render/sensor.h"
#include "render/shaders.h"
#include "render/texture.h"
#include "targets/target_file.h"

namespace deckhand::render {

// R_TC row-major and p_TC of a camera pose in the target frame.
FrameGeometry frame_geometry(const Pose& target_from_camera) noexcept;

// The cell of a moiré target: the board's half size, the refraction between the rulings (n²,
// n² − 1, the gap) and the windows (the first four) into s.
inline void set_moire_cell(const MoireTarget& m, MoireShader& s) noexcept {
  s.half = 0.5 * m.board_size_m;
  s.n2 = m.refractive_index * m.refractive_index;
  s.n2m1 = s.n2 - 1.0;
  s.gap = m.gap_m;
  s.window_count = 0;
  for (const MoireWindow& w : m.windows) {
    if (s.window_count == 4) {
      break;
    }
    s.windows[static_cast<std::size_t>(s.window_count++)] = {w.min_m.x(),
                                                             w.max_m.x(),
                                                             w.min_m.y(),
                                                             w.max_m.y(),
                                                             w.axis == MoireAxis::kX ? 0 : 1,
                                                             1.0 / w.wavelength_m,
                                                             w.start_m,
                                                             w.misalignment_m};
  }
}

// The lights' hotspot tilts (light_profile.h) for a request's light appearance, worked out again
// only when a hotspot offset changes. Thread-bound.
class LightTilts {
 public:
  void update(const MoireSceneOptions& o, const MoireTarget& m);
  double kappa(std::size_t i) const noexcept { return kappa_[i]; }
  double mean(std::size_t i) const noexcept { return mean_[i]; }

 private:
  std::array<LightAppearance, 5> key_{};
  std::array<double, 5> kappa_{}, mean_{};
  bool valid_ = false;
};

// MT-1's shader: its cell (set_moire_cell), lights (position, size, hotspot, brightness; the
// default colour), texture and backlight. Left at their defaults: occluders, the backlight's
// gradient, the optics and the lights' colour. `tilts`: updated for o (LightTilts::update).
MoireShader moire_shader_of(const MoireTarget& m, const MoireSceneOptions& o,
                            const LightTilts& tilts, const FrameGeometry& g,
                            const TextureTile& texture);

// H-1's shader: the H, the ring, what is drawn, the paint's and the deck's radiance (through the
// sensor's curve), wear and texture. Left at their defaults: occluders and clutter.
HShader h_shader_of(const HMarkerTarget& hm, const HSceneOptions& o, const SensorChain& sensor,
                    const FrameGeometry& g, const TextureTile& texture);

}  // namespace deckhand::render
