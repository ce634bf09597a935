#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "render/det_math.h"
#include "render/nested_shaders.h"
#include "render/polygon.h"
#include "render/pose_math.h"
#include "render/random.h"
#include "render/ray_table.h"
#include "render/sensor.h"
#include "render/shader_setup.h"
#include "render/shaders.h"
#include "render/texture.h"

namespace deckhand::render {
namespace {

constexpr int kMaxClutter = 256;

FrameGeometry geometry_of(const Pose& target_from_body, const CameraMount& mount) {
  return frame_geometry(compose(target_from_body, mount.body_from_camera));
}

// Distorted pixel of a target point for the camera pose, if in front of the camera.
std::optional<Vec2> project_point(const CameraModel& cam, const Pose& T_TC, const Vec3& p_T) {
  const Vec3 rel(p_T.x() - T_TC.p.x(), p_T.y() - T_TC.p.y(), p_T.z() - T_TC.p.z());
  return cam.project(rotate_transposed(T_TC.R, rel));
}

void check_request(const RenderRequest& req) {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("render request: " + what);
  };
  if (req.supersample < 1 || req.supersample > 8) {
    bad("supersample " + std::to_string(req.supersample) + " outside 1..8");
  }
  if (!(req.exposure_gain > 0) || !std::isfinite(req.exposure_gain)) {
    bad("exposure_gain must be positive");
  }
  if (req.max_time_samples < 1 || req.max_time_samples > 256) {
    bad("max_time_samples outside 1..256");
  }
  if (req.h.clutter_count < 0 || req.h.clutter_count > kMaxClutter) {
    bad("clutter_count outside 0.." + std::to_string(kMaxClutter));
  }
  if (req.h.rain_streaks < 0 || req.h.rain_streaks > 10000) {
    bad("rain_streaks outside 0..10000");
  }
  if (!(req.h.wear >= 0 && req.h.wear <= 1)) {
    bad("wear outside 0..1");
  }
  for (const auto& poly : req.h.occluders) {
    if (poly.size() < 3) {
      bad("an H occluder needs at least 3 vertices");
    }
  }
  if (!(req.h.occluder_height_m >= 0)) {
    bad("occluder_height_m must be >= 0 (above the deck)");
  }
  for (const auto& l : req.moire.lights) {
    if (!(l.brightness >= 0) || !std::isfinite(l.brightness)) {
      bad("light brightness must be >= 0");
    }
  }
}

}  // namespace

std::array<LightAppearance, 5> random_light_appearance(std::uint64_t seed, double max_offset_m,
                                                       double brightness_spread) {
  Xoshiro256 rng(mix64(seed ^ 0x6c69676874735fULL));
  std::array<LightAppearance, 5> out{};
  for (auto& l : out) {
    // Uniform in the disc by rejection (no trigonometry, no bias).
    double x = 0, y = 0;
    do {
      x = rng.uniform(-1.0, 1.0);
      y = rng.uniform(-1.0, 1.0);
    } while (x * x + y * y > 1.0);
    l.hotspot_offset_m = Vec2(x * max_offset_m, y * max_offset_m);
    l.brightness = 1.0 + rng.uniform(-brightness_spread, brightness_spread);
  }
  return out;
}

struct Renderer::Impl {
  CameraFile camera;
  TargetFile target;
  int W, H, C;
  PixelFormat format;
  int S = 0;
  std::shared_ptr<const std::vector<Ray>> rays;  // (W·S) × (H·S) sub-pixel rays, row-major
  std::vector<float> frame;  // C planes of W × H, linear radiance integrated over the exposure
  struct CentreHit {
    PlaneHit h;
    bool valid;
  };
  std::vector<CentreHit> centres;  // the previous row's pixel-centre hits (rasterize)
  SensorChain sensor;
  TextureTile texture;
  GaussianSampler gauss{1};
  Xoshiro256 rain_rng{1};
  PolygonCoverage coverage;

  // Caches keyed by the request, so a steady request costs nothing extra per frame.
  LightTilts light_tilts;
  std::vector<ClutterShape> clutter;
  int clutter_key_count = -1;
  std::uint64_t clutter_key_seed = 0;
  std::vector<AxisBox> occluder_bounds;
  std::vector<std::vector<Vec2>> shadows;  // H occluders projected onto the deck from the camera

  Impl(const CameraFile& cam, const TargetFile& tgt)
      : camera(cam),
        target(tgt),
        W(cam.model.width()),
        H(cam.model.height()),
        C(cam.model.pixel_format() == PixelFormat::kGrey ? 1 : 3),
        format(cam.model.pixel_format()),
        sensor(cam.sensor, cam.model.width(), cam.model.height()) {
    if (is_depth(format)) {
      throw std::invalid_argument("camera " + cam.model.name() +
                                  ": a depth format; depth frames come from DepthRenderer");
    }
    if (format == PixelFormat::kYuyv && W % 2 != 0) {
      throw std::invalid_argument("YUYV needs an even image width, camera " + cam.model.name() +
                                  " has " + std::to_string(W));
    }
    frame.resize(static_cast<std::size_t>(C) * static_cast<std::size_t>(W) *
                 static_cast<std::size_t>(H));
    centres.resize(static_cast<std::size_t>(W));
    clutter.reserve(kMaxClutter);
    occluder_bounds.reserve(16);
    shadows.reserve(16);
    build_rays(2);
  }

  void build_rays(int s) {
    S = s;
    rays = shared_ray_table(camera.model, s);
  }

  // Adds weight × (each pixel's radiance) to `frame`.
  //
  // Fast path: the ray through the pixel centre (the mean of its sub-pixel rays) is hit first;
  // the pixel's footprint on the plane comes from the hits of the previous pixel in the row and
  // of the pixel above. When no region boundary lies within the footprint the pixel is shaded
  // once from its centre (plain surfaces) or integrated over the footprint (the rulings).
  // Otherwise its S×S sub-pixel rays are classified; if they still agree the pixel is shaded
  // whole, else sub-pixel by sub-pixel.
  template <class Shader>
  void rasterize(const Shader& shade, const FrameGeometry& g, float weight) {
    constexpr int kMaxS = 8;
    const int SW = W * S, SH = H * S;
    const std::size_t plane = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    const Ray* table = rays->data();
    const float inv_n = 1.0f / static_cast<float>(S * S);
    Sample samples[kMaxS * kMaxS];
    for (int py = 0; py < H; ++py) {
      float* R = &frame[static_cast<std::size_t>(py) * static_cast<std::size_t>(W)];
      CentreHit left{};
      for (int px = 0; px < W; ++px) {
        CentreHit& up = centres[static_cast<std::size_t>(px)];
        // The pixel centre's ray.
        float cx = 0, cy = 0;
        bool rays_ok = true;
        for (int j = 0; j < S; ++j) {
          const Ray* row = table + static_cast<std::size_t>(py * S + j) * SW + px * S;
          for (int i = 0; i < S; ++i) {
            cx += row[i].x;
            cy += row[i].y;
          }
        }
        rays_ok = !std::isnan(cx);
        CentreHit here{};
        here.valid = rays_ok && hit_plane(g, cx * inv_n, cy * inv_n, 0.0, here.h);
        Rgb c{};
        bool done = false;
        if (here.valid && left.valid && up.valid) {
          const double eu[2] = {here.h.x - left.h.x, here.h.y - left.h.y};
          const double ev[2] = {here.h.x - up.h.x, here.h.y - up.h.y};
          // Sub-pixel centres lie within 0.36 px of the pixel centre: 0.6 of the larger step
          // bounds their distance on the plane, with room for the footprint's variation.
          const double rho = 0.6 * std::sqrt(std::max(eu[0] * eu[0] + eu[1] * eu[1],
                                                      ev[0] * ev[0] + ev[1] * ev[1]));
          int region = -1;
          if (shade.interior(here.h, rho, region)) {
            c = shade.shade_centre(region, here.h, eu, ev);
            done = true;
          }
        }
        up = here;
        left = here;
        if (!done) {
          c = shade_sub_pixels(shade, samples, px, py, SW, SH, table);
        }
        if (C == 1) {
          R[px] += weight * ((c.r + c.g + c.b) * (1.0f / 3.0f));
        } else {
          R[px] += weight * c.r;
          R[px + plane] += weight * c.g;
          R[px + 2 * plane] += weight * c.b;
        }
      }
    }
  }

  template <class Shader>
  Rgb shade_sub_pixels(const Shader& shade, Sample* samples, int px, int py, int SW, int SH,
                       const Ray* table) const {
    bool all_same = S > 1;
    for (int j = 0; j < S; ++j) {
      const Ray* row = table + static_cast<std::size_t>(py * S + j) * SW;
      for (int i = 0; i < S; ++i) {
        Sample& s = samples[j * S + i];
        const Ray& r = row[px * S + i];
        if (std::isnan(r.x) || !shade.classify(r, s)) {
          s.region = -1;
        }
        all_same = all_same && s.region == samples[0].region;
      }
    }
    if (all_same && Shader::uniform(samples[0].region)) {
      return shade.shade_pixel(samples, S);
    }
    Rgb c{};
    for (int j = 0; j < S; ++j) {
      const int sy = py * S + j;
      const Ray* row = table + static_cast<std::size_t>(sy) * SW;
      const Ray* next = sy + 1 < SH ? row + SW : row - SW;  // for the footprint
      for (int i = 0; i < S; ++i) {
        const Sample& s = samples[j * S + i];
        if (s.region < 0) {
          continue;
        }
        const int sx = px * S + i;
        const Ray& ru = sx + 1 < SW ? row[sx + 1] : row[sx - 1];
        const Rgb v = shade.shade_sub(s, row[sx], ru, next[sx]);
        c.r += v.r;
        c.g += v.g;
        c.b += v.b;
      }
    }
    const float n = static_cast<float>(S * S);
    return {c.r / n, c.g / n, c.b / n};
  }

  MoireShader moire_shader(const RenderRequest& req, const FrameGeometry& g) {
    const MoireTarget& m = std::get<MoireTarget>(target.target);
    light_tilts.update(req.moire, m);
    MoireShader s = moire_shader_of(m, req.moire, light_tilts, g, texture);
    s.occluders = req.moire.occluders;
    s.gradient_per_m = req.moire.backlight_gradient / s.half;
    s.optics = RulingOptics(camera.sensor.psf_sigma_px, S);
    s.pixel_optics = RulingOptics(camera.sensor.psf_sigma_px, 1);
    s.light_rgb = light_rgb_for(m.light_colour);
    return s;
  }

  void update_clutter(const RenderRequest& req, const HMarkerTarget& hm) {
    if (clutter_key_count == req.h.clutter_count && clutter_key_seed == req.scene_seed) {
      return;
    }
    clutter.clear();
    Xoshiro256 rng(mix64(req.scene_seed ^ 0x636c7574746572ULL));
    const double inner = std::max({hm.ring_outer_radius_m, 0.5 * hm.length_m, 0.5 * hm.width_m});
    for (int i = 0; i < req.h.clutter_count; ++i) {
      ClutterShape c{};
      const double size = rng.uniform(0.02, 0.15);
      const double radius = rng.uniform(inner + 0.05 + size, inner + 1.2);
      const double angle = rng.uniform(0.0, 2.0 * kPi);
      c.cx = radius * det::cos(angle);
      c.cy = radius * det::sin(angle);
      c.disc = rng.uniform() < 0.4;
      if (c.disc) {
        c.r2 = 0.25 * size * size;
        c.bound_r2 = c.r2;
      } else {
        const double rot = rng.uniform(0.0, kPi);
        c.ca = det::cos(rot);
        c.sa = det::sin(rot);
        c.hx = 0.5 * size;
        c.hy = 0.5 * size * rng.uniform(0.2, 1.0);
        c.bound_r2 = c.hx * c.hx + c.hy * c.hy;
      }
      const bool bright = rng.uniform() < 0.5;
      const double dn = bright ? rng.uniform(150.0, 250.0) : rng.uniform(3.0, 30.0);
      c.radiance = static_cast<float>(sensor.linear_from_dn(dn));
      clutter.push_back(c);
    }
    clutter_key_count = req.h.clutter_count;
    clutter_key_seed = req.scene_seed;
  }

  HShader h_shader(const RenderRequest& req, const FrameGeometry& g) {
    const HMarkerTarget& hm = std::get<HMarkerTarget>(target.target);
    update_clutter(req, hm);
    HShader s = h_shader_of(hm, req.h, sensor, g, texture);
    s.occluder = static_cast<float>(sensor.linear_from_dn(req.h.occluder_dn));
    s.occluders = req.h.occluders;
    occluder_bounds.clear();
    for (const auto& poly : req.h.occluders) {
      AxisBox b{poly[0].x(), poly[0].x(), poly[0].y(), poly[0].y()};
      for (const Vec2& v : poly) {
        b.x0 = std::min(b.x0, v.x());
        b.x1 = std::max(b.x1, v.x());
        b.y0 = std::min(b.y0, v.y());
        b.y1 = std::max(b.y1, v.y());
      }
      occluder_bounds.push_back(b);
    }
    s.occluder_bounds = occluder_bounds;
    s.occluder_z = -req.h.occluder_height_m;
    s.clutter = clutter;
    return s;
  }

  // Fraction of the H's area that the occluders hide from the camera at T_TC: each occluder,
  // at its height above the deck, casts a central projection from the camera centre onto the
  // deck; the union of those shadows is intersected with the H's three rectangles.
  double occluded_fraction(const RenderRequest& req, const Pose& T_TC) {
    const HMarkerTarget& hm = std::get<HMarkerTarget>(target.target);
    if (req.h.occluders.empty()) {
      return 0.0;
    }
    const double cz = T_TC.p.z();
    const double hz = -req.h.occluder_height_m;
    if (!(cz < hz)) {
      return 1.0;  // the camera is at or below the occluders' plane: nothing of the H is seen
    }
    const double scale = cz / (cz - hz);  // from the camera through a vertex to z = 0
    shadows.resize(req.h.occluders.size());
    for (std::size_t i = 0; i < req.h.occluders.size(); ++i) {
      const auto& poly = req.h.occluders[i];
      auto& sh = shadows[i];
      sh.resize(poly.size());
      for (std::size_t k = 0; k < poly.size(); ++k) {
        sh[k] = Vec2(T_TC.p.x() + scale * (poly[k].x() - T_TC.p.x()),
                     T_TC.p.y() + scale * (poly[k].y() - T_TC.p.y()));
      }
    }
    const double L = 0.5 * hm.length_m, Wd = 0.5 * hm.width_m, I = Wd - hm.stroke_m;
    const double C2 = 0.5 * hm.crossbar_height_m;
    const AxisBox boxes[3] = {{-L, L, -Wd, -I}, {-C2, C2, -I, I}, {-L, L, I, Wd}};
    const double area_h = 2.0 * (2.0 * L) * hm.stroke_m + (2.0 * C2) * (2.0 * I);
    return coverage.covered_area(shadows, boxes) / area_h;
  }

  int time_samples(const RenderRequest& req) const {
    if (!req.target_from_body_end) {
      return 1;
    }
    // Largest image motion of the target's key points between the exposure's ends; one time
    // sample per pixel of motion: the PSF (σ ≈ 1 px) smooths what is left of the steps.
    const Pose start_body = interpolate(req.target_from_body, *req.target_from_body_end, -1.0);
    const Pose a = compose(start_body, req.mount.body_from_camera);
    const Pose b = compose(*req.target_from_body_end, req.mount.body_from_camera);
    double worst = 0;
    const KeyPoints keys = key_points();
    for (std::size_t i = 0; i < keys.n; ++i) {
      const Vec3& p = keys.p[i];
      const auto pa = project_point(camera.model, a, p);
      const auto pb = project_point(camera.model, b, p);
      if (pa && pb) {
        worst = std::max(worst, (*pa - *pb).norm());
      }
    }
    const int n = static_cast<int>(std::ceil(worst));
    return std::clamp(n, 1, req.max_time_samples);
  }

  // Target points whose image motion sets the number of motion-blur time samples.
  struct KeyPoints {
    std::array<Vec3, 16> p;
    std::size_t n = 0;
    void add(double x, double y) { p[n++] = Vec3(x, y, 0.0); }
  };
  KeyPoints key_points() const {
    KeyPoints k;
    if (const auto* m = std::get_if<MoireTarget>(&target.target)) {
      const double h = 0.5 * m->board_size_m;
      for (const auto& l : m->lights) {
        k.add(l.position_m.x(), l.position_m.y());
      }
      k.add(h, h);
      k.add(-h, -h);
      k.add(h, -h);
      k.add(-h, h);
    } else {
      const auto& hm = std::get<HMarkerTarget>(target.target);
      const auto v = hm.vertices();
      for (std::size_t i = 0; i < v.size(); i += 2) {
        k.add(v[i].x(), v[i].y());
      }
      const double r = std::max(hm.ring_outer_radius_m, 0.5 * hm.length_m);
      k.add(r, 0.0);
      k.add(-r, 0.0);
      k.add(0.0, r);
      k.add(0.0, -r);
    }
    return k;
  }

  void add_image_effects(const RenderRequest& req) {
    const std::size_t plane = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    const HSceneOptions& o = req.h;
    if (o.illumination_gradient != 0.0) {
      for (int c = 0; c < C; ++c) {
        for (int y = 0; y < H; ++y) {
          float* row = &frame[c * plane + static_cast<std::size_t>(y) * W];
          for (int x = 0; x < W; ++x) {
            const double f = 1.0 + o.illumination_gradient * ((x + 0.5) / W - 0.5);
            row[x] *= static_cast<float>(std::max(f, 0.0));
          }
        }
      }
    }
    if (o.glare_strength > 0 && o.glare_radius_px > 0) {
      const double R = o.glare_radius_px;
      const int x0 = std::max(0, static_cast<int>(std::floor(o.glare_center_px.x() - R)));
      const int x1 = std::min(W - 1, static_cast<int>(std::ceil(o.glare_center_px.x() + R)));
      const int y0 = std::max(0, static_cast<int>(std::floor(o.glare_center_px.y() - R)));
      const int y1 = std::min(H - 1, static_cast<int>(std::ceil(o.glare_center_px.y() + R)));
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const double dx = x - o.glare_center_px.x(), dy = y - o.glare_center_px.y();
          const double q = 1.0 - (dx * dx + dy * dy) / (R * R);
          if (q <= 0) {
            continue;
          }
          const float add = static_cast<float>(o.glare_strength * q * q);
          for (int c = 0; c < C; ++c) {
            frame[c * plane + static_cast<std::size_t>(y) * W + x] += add;
          }
        }
      }
    }
    if (o.rain_streaks > 0) {
      // Drops falling past the lens: short soft bright streaks, a common wind direction per
      // scene and a per-frame layout.
      rain_rng.reseed(mix64(req.seed ^ 0x7261696e00ULL));
      Xoshiro256 wind(mix64(req.scene_seed ^ 0x77696e64ULL));
      const double base = wind.uniform(-0.6, 0.6) + 0.5 * kPi;
      for (int i = 0; i < o.rain_streaks; ++i) {
        const double cx = rain_rng.uniform(0.0, W), cy = rain_rng.uniform(0.0, H);
        const double len = rain_rng.uniform(15.0, 60.0);
        const double ang = base + rain_rng.uniform(-0.12, 0.12);
        const double strength = rain_rng.uniform(0.05, 0.25);
        const double ux = det::cos(ang), uy = det::sin(ang);
        const double hl = 0.5 * len, width = 1.2;
        const int bx0 = std::max(0, static_cast<int>(cx - hl - 2));
        const int bx1 = std::min(W - 1, static_cast<int>(cx + hl + 2));
        const int by0 = std::max(0, static_cast<int>(cy - hl - 2));
        const int by1 = std::min(H - 1, static_cast<int>(cy + hl + 2));
        for (int y = by0; y <= by1; ++y) {
          for (int x = bx0; x <= bx1; ++x) {
            const double qx = x - cx, qy = y - cy;
            const double along = std::clamp(qx * ux + qy * uy, -hl, hl);
            const double ex = qx - along * ux, ey = qy - along * uy;
            const double d = std::sqrt(ex * ex + ey * ey);
            if (d >= width) {
              continue;
            }
            const float add = static_cast<float>(strength * (1.0 - d / width));
            for (int c = 0; c < C; ++c) {
              frame[c * plane + static_cast<std::size_t>(y) * W + x] += add;
            }
          }
        }
      }
    }
  }

  void fill_truth(const RenderRequest& req, const Pose& T_TC, RenderStats& st) {
    if (const auto* m = std::get_if<MoireTarget>(&target.target)) {
      for (std::size_t i = 0; i < 5; ++i) {
        const Vec2 c = m->lights[i].position_m;
        const Vec2 centroid = c + req.moire.lights[i].hotspot_offset_m;
        const auto pc = project_point(camera.model, T_TC, Vec3(c.x(), c.y(), 0.0));
        const auto pb = project_point(camera.model, T_TC, Vec3(centroid.x(), centroid.y(), 0.0));
        st.light_px[i] = pc.value_or(Vec2::Constant(std::numeric_limits<double>::quiet_NaN()));
        st.light_centroid_px[i] =
            pb.value_or(Vec2::Constant(std::numeric_limits<double>::quiet_NaN()));
        st.light_in_view[i] = pc.has_value() && camera.model.in_image(*pc);
      }
    } else {
      const auto& hm = std::get<HMarkerTarget>(target.target);
      const auto v = hm.vertices();
      st.h_corners_in_view = 0;
      for (std::size_t i = 0; i < v.size(); ++i) {
        const auto p = project_point(camera.model, T_TC, Vec3(v[i].x(), v[i].y(), 0.0));
        st.h_corner_px[i] = p.value_or(Vec2::Constant(std::numeric_limits<double>::quiet_NaN()));
        if (p && camera.model.in_image(*p)) {
          ++st.h_corners_in_view;
        }
      }
      st.h_occluded_fraction = occluded_fraction(req, T_TC);
    }
  }

  RenderStats render_into(const RenderRequest& req, std::span<std::uint8_t> out) {
    check_request(req);
    const std::size_t need = deckhand::frame_bytes(format, W, H);
    if (out.size() != need) {
      throw std::invalid_argument("render: output buffer has " + std::to_string(out.size()) +
                                  " bytes, the frame needs " + std::to_string(need));
    }
    if (req.supersample != S) {
      build_rays(req.supersample);  // allocates: only when the factor changes
    }
    if (texture.seed() != req.scene_seed) {
      texture.regenerate(req.scene_seed);
    }
    RenderStats st;
    st.time_samples = time_samples(req);
    std::fill(frame.begin(), frame.end(), 0.0f);
    const float weight = 1.0f / static_cast<float>(st.time_samples);
    for (int k = 0; k < st.time_samples; ++k) {
      Pose body = req.target_from_body;
      if (req.target_from_body_end) {
        const double tau = -0.5 + (k + 0.5) / st.time_samples;  // fraction of the exposure
        body = interpolate(req.target_from_body, *req.target_from_body_end, 2.0 * tau);
      }
      const FrameGeometry g = geometry_of(body, req.mount);
      std::fill(centres.begin(), centres.end(), CentreHit{});
      if (target.is_moire()) {
        if (target.inner) {
          rasterize(nested_moire_shader(moire_shader(req, g), *target.inner), g, weight);
        } else {
          rasterize(moire_shader(req, g), g, weight);
        }
      } else if (target.inner) {
        rasterize(nested_h_shader(h_shader(req, g), *target.inner), g, weight);
      } else {
        rasterize(h_shader(req, g), g, weight);
      }
    }
    if (target.is_h_marker()) {
      add_image_effects(req);
    }
    const std::size_t plane = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    for (int c = 0; c < C; ++c) {
      sensor.blur(std::span<float>(frame).subspan(c * plane, plane));
    }
    gauss.reseed(mix64(req.seed));
    st.saturated_values = sensor.encode(frame, C, req.exposure_gain, format, req.noise, gauss, out);
    fill_truth(req, compose(req.target_from_body, req.mount.body_from_camera), st);
    return st;
  }
};

Renderer::Renderer(const CameraFile& camera, const TargetFile& target)
    : impl_(std::make_unique<Impl>(camera, target)) {}

Renderer::~Renderer() = default;

RenderStats Renderer::render_into(const RenderRequest& req, std::span<std::uint8_t> out) {
  return impl_->render_into(req, out);
}

std::vector<std::uint8_t> Renderer::render(const RenderRequest& req, RenderStats* stats) {
  std::vector<std::uint8_t> out(frame_bytes());
  const RenderStats st = render_into(req, out);
  if (stats != nullptr) {
    *stats = st;
  }
  return out;
}

std::size_t Renderer::frame_bytes() const noexcept {
  return deckhand::frame_bytes(impl_->format, impl_->W, impl_->H);
}

const CameraModel& Renderer::camera() const noexcept {
  return impl_->camera.model;
}

const SensorModel& Renderer::sensor() const noexcept {
  return impl_->camera.sensor;
}

}  // namespace deckhand::render
