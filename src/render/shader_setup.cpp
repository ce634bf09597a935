#include "render/shader_setup.h"

#include <algorithm>
#include <cmath>

#include "render/light_profile.h"

namespace deckhand::render {

FrameGeometry frame_geometry(const Pose& target_from_camera) noexcept {
  FrameGeometry g{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      g.R[3 * i + j] = target_from_camera.R(i, j);
    }
    g.o[i] = target_from_camera.p(i);
  }
  return g;
}

void LightTilts::update(const MoireSceneOptions& o, const MoireTarget& m) {
  bool same = valid_;
  for (std::size_t i = 0; i < 5 && same; ++i) {
    same = o.lights[i].hotspot_offset_m == key_[i].hotspot_offset_m;
  }
  if (same) {
    return;
  }
  for (std::size_t i = 0; i < 5; ++i) {
    const double r = m.lights[i].radius_m;
    const double off = o.lights[i].hotspot_offset_m.norm();
    // The tilted profile can move the centroid anywhere inside the disc; 0.9 r is the cap.
    kappa_[i] = kappa_for_centroid(std::min(off / r, 0.9));
    double c = 0, mean = 1;
    tilt_moments(kappa_[i], c, mean);
    mean_[i] = mean;
  }
  key_ = o.lights;
  valid_ = true;
}

MoireShader moire_shader_of(const MoireTarget& m, const MoireSceneOptions& o,
                            const LightTilts& tilts, const FrameGeometry& g,
                            const TextureTile& texture) {
  MoireShader s;
  s.g = g;
  set_moire_cell(m, s);
  for (std::size_t i = 0; i < 5; ++i) {
    const MoireLight& l = m.lights[i];
    const LightAppearance& a = o.lights[i];
    MoireShader::Light& L = s.lights[i];
    L.cx = l.position_m.x();
    L.cy = l.position_m.y();
    L.r = l.radius_m;
    L.r2 = l.radius_m * l.radius_m;
    L.inv_r = 1.0 / l.radius_m;
    const double off = a.hotspot_offset_m.norm();
    L.kappa = off > 0 ? tilts.kappa(i) : 0.0;
    L.ux = off > 0 ? a.hotspot_offset_m.x() / off : 0.0;
    L.uy = off > 0 ? a.hotspot_offset_m.y() / off : 0.0;
    L.scale = static_cast<float>(a.brightness / (off > 0 ? tilts.mean(i) : 1.0));
  }
  s.texture = &texture;
  s.backlight = kBacklight * o.backlight_gain;
  return s;
}

HShader h_shader_of(const HMarkerTarget& hm, const HSceneOptions& o, const SensorChain& sensor,
                    const FrameGeometry& g, const TextureTile& texture) {
  HShader s;
  s.g = g;
  s.L = 0.5 * hm.length_m;
  s.W = 0.5 * hm.width_m;
  s.I = s.W - hm.stroke_m;
  s.C = 0.5 * hm.crossbar_height_m;
  s.rin = hm.ring_outer_radius_m - hm.ring_width_m;
  s.rout = hm.ring_outer_radius_m;
  const double reach = std::max(std::hypot(s.L, s.W), s.rout) + 2 * s.band;
  s.reach2 = reach * reach;
  s.draw_marker = o.draw_marker;
  s.draw_ring = o.draw_ring && hm.ring_width_m > 0;
  const bool light_on_dark = hm.polarity == MarkerPolarity::kLightOnDark;
  const float paint = static_cast<float>(sensor.linear_from_dn(o.paint_dn));
  const float deck = static_cast<float>(sensor.linear_from_dn(o.deck_dn));
  s.marker = light_on_dark ? paint : deck;
  s.deck = light_on_dark ? deck : paint;
  s.wear = o.wear;
  s.texture = &texture;
  return s;
}

}  // namespace deckhand::render
