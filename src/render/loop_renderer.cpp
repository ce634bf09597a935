// The loop renderer (loop_renderer.h): the tile engine — tile corners on the plane, the frame's
// grid of smooth layers, interior and edge tiles, each pixel on its own where a tile's corners
// miss the plane — and the frame's set-up (request checks, shaders, noise table). The scenes it
// draws are in loop_scenes.h, their closed-form optics in loop_optics.h, a tile's encoding by
// the sensor chain in loop_sensor.h, the shaders' set-up from the target and the request
// (shared with the full renderer) in shader_setup.h.
#include "render/loop_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "render/loop_optics.h"
#include "render/loop_scenes.h"
#include "render/loop_sensor.h"
#include "render/nested_shaders.h"
#include "render/pose_math.h"
#include "render/random.h"
#include "render/ray_table.h"
#include "render/sensor.h"
#include "render/shader_setup.h"
#include "render/shaders.h"
#include "render/texture.h"

namespace deckhand::render {
namespace {

using loop::Cov2;
using loop::HScene;
using loop::kMaxLayers;
using loop::kReachSigma;
using loop::kT;
using loop::MoireScene;
using loop::NormalCdf;
using loop::SinTable;
using loop::TileBlur;
using loop::TileEncoder;

constexpr int kNoiseBits = 16;  // 256 KiB: the table stays in the L2 cache
constexpr std::uint32_t kNoiseMask = (1u << kNoiseBits) - 1u;

// N(0, 1) samples shared by every loop renderer (built once, read-only).
const std::vector<float>& noise_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(std::size_t{1} << kNoiseBits);
    GaussianSampler g(0x6c6f6f70ULL);
    g.fill(t.data(), t.size());
    return t;
  }();
  return table;
}

void refuse(bool bad, const char* what) {
  if (bad) {
    throw std::invalid_argument(what);
  }
}

}  // namespace

struct LoopRenderer::Impl {
  CameraFile camera;
  TargetFile target;
  int W, H, C;
  PixelFormat format;
  int NX, NY;                                    // tiles per row, per column
  std::vector<Ray> node_rays;                    // (NX + 1) × (NY + 1) tile corners
  std::shared_ptr<const std::vector<Ray>> rays;  // pixel centres
  SensorChain sensor;
  TextureTile texture;
  NormalCdf cdf;
  SinTable sin_table;
  const std::vector<float>& noise = noise_table();
  double sigma_eff2;  // pixel aperture and PSF, px²
  TileEncoder encoder;
  struct Node {
    PlaneHit h;
    double mx, my;  // the plane point's sweep over the exposure (motion)
    bool valid;
  };
  std::vector<Node> nodes;
  std::vector<float> lin;  // one tile's linear radiance, C planes of kT × kT
  LightTilts light_tilts;
  std::uint32_t interior_tiles = 0;

  Impl(const CameraFile& cam, const TargetFile& tgt)
      : camera(cam),
        target(tgt),
        W(cam.model.width()),
        H(cam.model.height()),
        C(cam.model.pixel_format() == PixelFormat::kGrey ? 1 : 3),
        format(cam.model.pixel_format()),
        NX((W + kT - 1) / kT),
        NY((H + kT - 1) / kT),
        sensor(cam.sensor, cam.model.width(), cam.model.height()),
        encoder(sensor, cam) {
    refuse(!LoopRenderer::supports(tgt), "loop renderer: not an MT-1, H-1 or H-1N target");
    refuse(format != PixelFormat::kGrey && format != PixelFormat::kYuyv &&
               format != PixelFormat::kRgb24,
           "loop renderer: the camera's pixel format must be GREY, YUYV or RGB24");
    refuse(W % kT != 0 && format == PixelFormat::kYuyv && W % 2 != 0,
           "loop renderer: YUYV needs an even image width");
    rays = shared_ray_table(cam.model, 1);
    node_rays.resize(static_cast<std::size_t>(NX + 1) * static_cast<std::size_t>(NY + 1));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int j = 0; j <= NY; ++j) {
      for (int i = 0; i <= NX; ++i) {
        const auto xn = cam.model.undistort_pixel(Vec2(i * kT, j * kT));
        node_rays[static_cast<std::size_t>(j) * (NX + 1) + static_cast<std::size_t>(i)] =
            xn ? Ray{static_cast<float>(xn->x()), static_cast<float>(xn->y())} : Ray{nan, nan};
      }
    }
    nodes.resize(node_rays.size());
    LX = NX * kLayerPerTile + 1;
    LY = NY * kLayerPerTile + 1;
    layer_grid.resize(static_cast<std::size_t>(LX) * LY * kMaxLayers * kLayerValues);
    lin.resize(static_cast<std::size_t>(C) * kT * kT);
    const double psf = cam.sensor.psf_sigma_px;
    sigma_eff2 = psf * psf + 1.0 / 12.0;
  }

  void check(const RenderRequest& req) const {
    refuse(!(req.exposure_gain > 0) || !std::isfinite(req.exposure_gain),
           "render request: exposure_gain must be positive");
    const HSceneOptions& h = req.h;
    refuse(!h.occluders.empty() || h.clutter_count != 0 || h.wear != 0.0 || h.rain_streaks != 0 ||
               h.glare_strength != 0.0 || h.illumination_gradient != 0.0 || !h.draw_marker,
           "loop renderer: occluders, clutter, wear, rain, glare, gradients and a marker-free "
           "deck need the full renderer");
    refuse(!req.moire.occluders.empty() || req.moire.backlight_gradient != 0.0,
           "loop renderer: moire occluders and backlight gradients need the full renderer");
    for (const LightAppearance& l : req.moire.lights) {
      refuse(!(l.brightness >= 0) || !std::isfinite(l.brightness),
             "render request: light brightness must be >= 0");
    }
  }

  // The full renderer's MT-1 shader (shader_setup.h) without occluders and gradient, its optics
  // the lens alone (no image-space PSF follows).
  MoireShader moire_shader(const RenderRequest& req, const FrameGeometry& g) {
    const MoireTarget& m = std::get<MoireTarget>(target.target);
    light_tilts.update(req.moire, m);
    MoireShader s = moire_shader_of(m, req.moire, light_tilts, g, texture);
    s.optics = RulingOptics(camera.sensor.psf_sigma_px, 1);
    s.optics.lens_only = true;
    s.pixel_optics = s.optics;
    return s;
  }

  // Every tile corner's hit with the plane, and its sweep over the exposure.
  void hit_nodes(const FrameGeometry& g, const FrameGeometry* g0, const FrameGeometry* g1) {
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      Node& n = nodes[k];
      const Ray& r = node_rays[k];
      n.valid = !std::isnan(r.x) && hit_plane(g, r.x, r.y, 0.0, n.h);
      n.mx = n.my = 0.0;
      if (n.valid && g0 != nullptr) {
        PlaneHit a{}, b{};
        if (hit_plane(*g0, r.x, r.y, 0.0, a) && hit_plane(*g1, r.x, r.y, 0.0, b)) {
          n.mx = b.x - a.x;
          n.my = b.y - a.y;
        }
      }
    }
  }

  // Plane coordinates and ray directions across one tile, bilinear between its corners' hits
  // (the map from pixels to the plane is smooth: over 16 px the interpolation is within
  // ~0.01 px of the exact hit for the reference cameras, tests/unit/render/test_loop_renderer).
  struct TileMap {
    const Node* q[4];
    bool valid() const noexcept { return q[0]->valid && q[1]->valid && q[2]->valid && q[3]->valid; }
    // Row j's left and right ends, then along the row.
    void row(int j, PlaneHit& left, PlaneHit& right) const noexcept {
      const double fb = static_cast<double>(j) / kT;
      auto lerp = [fb](double a, double b) { return a + fb * (b - a); };
      left.x = lerp(q[0]->h.x, q[2]->h.x);
      left.y = lerp(q[0]->h.y, q[2]->h.y);
      left.dx = lerp(q[0]->h.dx, q[2]->h.dx);
      left.dy = lerp(q[0]->h.dy, q[2]->h.dy);
      left.dz = lerp(q[0]->h.dz, q[2]->h.dz);
      right.x = lerp(q[1]->h.x, q[3]->h.x);
      right.y = lerp(q[1]->h.y, q[3]->h.y);
      right.dx = lerp(q[1]->h.dx, q[3]->h.dx);
      right.dy = lerp(q[1]->h.dy, q[3]->h.dy);
      right.dz = lerp(q[1]->h.dz, q[3]->h.dz);
    }
    static void at(const PlaneHit& l, const PlaneHit& r, int i, bool rays, PlaneHit& h) noexcept {
      const double fa = static_cast<double>(i) / kT;
      h.x = l.x + fa * (r.x - l.x);
      h.y = l.y + fa * (r.y - l.y);
      if (rays) {
        h.dx = l.dx + fa * (r.dx - l.dx);
        h.dy = l.dy + fa * (r.dy - l.dy);
        h.dz = l.dz + fa * (r.dz - l.dz);
      }
    }
  };

  // The smooth layers (the textured surfaces) are evaluated once per frame on a grid of
  // kLayerStep pixels and interpolated bilinearly: texture detail finer than that (8 px: 2 cm on
  // H-1's deck from 2.5 m, 5 mm from 0.6 m) is smoothed away. The texture's finest octave has
  // 1 cm cells and a fifth of its amplitude (±3.5 DN on H-1's deck, under the read noise). Each
  // grid point keeps the layer's radiance and, through the sensor's curve at this frame's gain,
  // its DN and noise σ: a tile inside one surface is interpolated and encoded in DN directly.
  static constexpr int kLayerStep = 8;
  static constexpr int kLayerPerTile = kT / kLayerStep;
  static constexpr int kLayerValues = 3;  // radiance, DN, σ
  int LX = 0, LY = 0;                     // layer grid points per row, per column
  std::vector<float> layer_grid;          // LX × LY × kMaxLayers × kLayerValues

  template <class Scene>
  void build_layers(const Scene& sc, double gain) {
    PlaneHit l{}, r{}, h{};
    for (int gj = 0; gj < LY; ++gj) {
      for (int gi = 0; gi < LX; ++gi) {
        float* out =
            &layer_grid[(static_cast<std::size_t>(gj) * LX + gi) * kMaxLayers * kLayerValues];
        float v[kMaxLayers] = {0, 0};
        // From a tile that has the point on its border or inside and reaches the plane.
        for (int cand = 0; cand < 4; ++cand) {
          const int tx = std::min(gi / kLayerPerTile, NX - 1) - (cand & 1);
          const int ty = std::min(gj / kLayerPerTile, NY - 1) - (cand >> 1);
          if (tx < 0 || ty < 0) {
            continue;
          }
          const TileMap m = tile_map(tx, ty);
          const int i = gi * kLayerStep - tx * kT, j = gj * kLayerStep - ty * kT;
          if (!m.valid() || i < 0 || i > kT || j < 0 || j > kT) {
            continue;
          }
          m.row(j, l, r);
          TileMap::at(l, r, i, false, h);
          sc.layers_at(h.x, h.y, 3u, v);
          break;
        }
        for (int k = 0; k < kMaxLayers; ++k) {
          std::uint32_t clip = 0;
          out[k * kLayerValues] = v[k];
          encoder.to_dn(&v[k], 1, gain, &out[k * kLayerValues + 1], &out[k * kLayerValues + 2],
                        clip);
        }
      }
    }
  }

  TileMap tile_map(int tx, int ty) const noexcept {
    const std::size_t n00 = static_cast<std::size_t>(ty) * (NX + 1) + static_cast<std::size_t>(tx);
    return TileMap{{&nodes[n00], &nodes[n00 + 1], &nodes[n00 + NX + 1], &nodes[n00 + NX + 2]}};
  }

  // One tile's rows of a layer value, interpolated from the frame's layer grid.
  struct LayerRows {
    static constexpr int kN = kLayerPerTile + 1;
    float g[kMaxLayers][kLayerValues][kN * kN];
    void load(const std::vector<float>& grid, int lx, int tx, int ty) noexcept {
      for (int gj = 0; gj < kN; ++gj) {
        for (int gi = 0; gi < kN; ++gi) {
          const float* v = &grid[(static_cast<std::size_t>(ty * kLayerPerTile + gj) * lx +
                                  static_cast<std::size_t>(tx * kLayerPerTile + gi)) *
                                 kMaxLayers * kLayerValues];
          for (int k = 0; k < kMaxLayers; ++k) {
            for (int q = 0; q < kLayerValues; ++q) {
              g[k][q][gj * kN + gi] = v[k * kLayerValues + q];
            }
          }
        }
      }
    }
    // Row j of value `q` (0 radiance, 1 DN, 2 σ) of `layer`, pixels [i0, i0 + n), into out.
    void expand(int j, int layer, int q, int i0, int n, float* __restrict out) const noexcept {
      const int gj = std::min(j / kLayerStep, kN - 2);
      const float t = static_cast<float>(j - gj * kLayerStep) * (1.0f / kLayerStep);
      const float* v = g[layer][q];
      float rw[kN];
      for (int k = 0; k < kN; ++k) {
        const float a = v[gj * kN + k], b = v[(gj + 1) * kN + k];
        rw[k] = a + t * (b - a);
      }
      if (i0 == 0 && n == kT) {
        for (int gi = 0; gi < kN - 1; ++gi) {
          const float a = rw[gi], d = rw[gi + 1] - rw[gi];
          for (int k = 0; k < kLayerStep; ++k) {
            out[gi * kLayerStep + k] = a + static_cast<float>(k) * (1.0f / kLayerStep) * d;
          }
        }
        return;
      }
      for (int i = 0; i < n; ++i) {
        const int x = i0 + i;
        const int gi = std::min(x / kLayerStep, kN - 2);
        const float f = static_cast<float>(x - gi * kLayerStep) * (1.0f / kLayerStep);
        out[i] = rw[gi] + f * (rw[gi + 1] - rw[gi]);
      }
    }
  };

  struct TileSetup {
    TileBlur blur;
    double mx = 0, my = 0;  // the exposure's sweep, plane
  };

  TileSetup setup_tile(const TileMap& m) const noexcept {
    TileSetup t;
    TileBlur& b = t.blur;
    b.eu[0] = (m.q[1]->h.x - m.q[0]->h.x) / kT;
    b.eu[1] = (m.q[1]->h.y - m.q[0]->h.y) / kT;
    b.ev[0] = (m.q[2]->h.x - m.q[0]->h.x) / kT;
    b.ev[1] = (m.q[2]->h.y - m.q[0]->h.y) / kT;
    t.mx = 0.25 * (m.q[0]->mx + m.q[1]->mx + m.q[2]->mx + m.q[3]->mx);
    t.my = 0.25 * (m.q[0]->my + m.q[1]->my + m.q[2]->my + m.q[3]->my);
    b.cov.xx = sigma_eff2 * (b.eu[0] * b.eu[0] + b.ev[0] * b.ev[0]) + t.mx * t.mx / 12.0;
    b.cov.xy = sigma_eff2 * (b.eu[0] * b.eu[1] + b.ev[0] * b.ev[1]) + t.mx * t.my / 12.0;
    b.cov.yy = sigma_eff2 * (b.eu[1] * b.eu[1] + b.ev[1] * b.ev[1]) + t.my * t.my / 12.0;
    b.isx = 1.0 / std::sqrt(b.cov.xx);
    b.isy = 1.0 / std::sqrt(b.cov.yy);
    return t;
  }

  // The centre and reach (plane) of pixels [i0, i1] × [j0, j1] of a tile: the farthest corner,
  // the blur's reach and half the exposure's sweep.
  static void block_reach(const TileMap& m, const TileSetup& t, int i0, int i1, int j0, int j1,
                          PlaneHit& c, double& rho) noexcept {
    PlaneHit l{}, r{}, p[4];
    m.row(j0, l, r);
    TileMap::at(l, r, i0, false, p[0]);
    TileMap::at(l, r, i1, false, p[1]);
    m.row(j1, l, r);
    TileMap::at(l, r, i0, false, p[2]);
    TileMap::at(l, r, i1, false, p[3]);
    c = PlaneHit{};
    c.x = 0.25 * (p[0].x + p[1].x + p[2].x + p[3].x);
    c.y = 0.25 * (p[0].y + p[1].y + p[2].y + p[3].y);
    double d2 = 0.0;
    for (const PlaneHit& q : p) {
      d2 = std::max(d2, (q.x - c.x) * (q.x - c.x) + (q.y - c.y) * (q.y - c.y));
    }
    const Cov2& v = t.blur.cov;
    rho = std::sqrt(d2) + kReachSigma * std::sqrt(v.xx + v.yy) +
          0.5 * std::sqrt(t.mx * t.mx + t.my * t.my);
  }

  template <class Scene>
  void render_tiles(const Scene& sc, const FrameGeometry& g, double gain, bool noisy,
                    Xoshiro256& rng, std::span<std::uint8_t> out, std::uint32_t& clipped) {
    interior_tiles = 0;
    build_layers(sc, gain);
    LayerRows grid;
    constexpr int kHalf = kT / 2;
    for (int ty = 0; ty < NY; ++ty) {
      for (int tx = 0; tx < NX; ++tx) {
        const int x0 = tx * kT, y0 = ty * kT;
        const int tw = std::min(kT, W - x0), th = std::min(kT, H - y0);
        const TileMap m = tile_map(tx, ty);
        const std::uint32_t noise_at =
            noisy ? static_cast<std::uint32_t>(rng.next() >> 44) % (kNoiseMask - 4 * kT * kT) : 0u;
        const float* nz = noise.data() + noise_at;
        if (!m.valid()) {
          // Near the horizon or the distortion's edge: every pixel on its own.
          shade_exact(sc, g, x0, y0, tw, th);
          encoder.encode_tile(lin.data(), x0, y0, tw, th, gain, noisy, nz, false, out, clipped);
          continue;
        }
        TileSetup t = setup_tile(m);
        PlaneHit c{};
        double rho = 0.0;
        block_reach(m, t, 0, kT, 0, kT, c, rho);
        int region = -1;
        const bool inside = sc.interior(c, rho, region);
        const bool grey = sc.grey_tile(c, rho);
        // The ruling sees the exposure's sweep as a further spread along its axis.
        const double eu0 = t.blur.eu[0], eu1 = t.blur.eu[1];
        t.blur.eu[0] = std::copysign(std::sqrt(eu0 * eu0 + t.mx * t.mx), eu0);
        t.blur.eu[1] = std::copysign(std::sqrt(eu1 * eu1 + t.my * t.my), eu1);
        grid.load(layer_grid, LX, tx, ty);
        if (inside && sc.layer_region(region) && (grey || C == 1)) {
          // One surface: interpolated and encoded in DN.
          ++interior_tiles;
          const int layer = sc.region_layer(region);
          float dn[kT], sg[kT];
          if (layer < 0) {
            const Rgb k = sc.interior_pixel(region, c, t.blur, typename Scene::Prep{});
            const float v = C == 1 ? (k.r + k.g + k.b) * (1.0f / 3.0f) : k.r;
            encoder.to_dn(&v, 1, gain, dn, sg, clipped);
            std::fill(dn + 1, dn + tw, dn[0]);
            std::fill(sg + 1, sg + tw, sg[0]);
          }
          for (int j = 0; j < th; ++j) {
            if (layer >= 0) {
              grid.expand(j, layer, 1, 0, tw, dn);
              grid.expand(j, layer, 2, 0, tw, sg);
            }
            encoder.grey_row(dn, sg, tw, noisy, nz + static_cast<std::size_t>(j) * 3 * kT,
                             encoder.out_row(out, x0, y0 + j));
          }
          continue;
        }
        typename Scene::Prep prep;
        sc.prepare(c, rho, t.blur, prep);
        if (inside) {
          ++interior_tiles;
          shade_block(sc, m, t, grid, prep, region, 0, 0, tw, th, grey);
        } else {
          // An edge tile: each quarter tested again, its interior shaded as one surface.
          for (int bj = 0; bj < th; bj += kHalf) {
            for (int bi = 0; bi < tw; bi += kHalf) {
              const int bw = std::min(kHalf, tw - bi), bh = std::min(kHalf, th - bj);
              PlaneHit bc{};
              double brho = 0.0;
              block_reach(m, t, bi, bi + kHalf, bj, bj + kHalf, bc, brho);
              int breg = -1;
              const bool binside = sc.interior(bc, brho, breg);
              shade_block(sc, m, t, grid, prep, binside ? breg : -1, bi, bj, bw, bh, grey);
            }
          }
        }
        encoder.encode_tile(lin.data(), x0, y0, tw, th, gain, noisy, nz, grey, out, clipped);
      }
    }
  }

  // Pixels [i0, i0 + bw) × [j0, j0 + bh) of a tile into lin: one region (≥ 0) or an edge block.
  template <class Scene>
  void shade_block(const Scene& sc, const TileMap& m, const TileSetup& t, const LayerRows& grid,
                   const typename Scene::Prep& prep, int region, int i0, int j0, int bw, int bh,
                   bool grey) noexcept {
    const std::size_t plane = static_cast<std::size_t>(kT) * kT;
    PlaneHit l{}, r{}, h{};
    if (region >= 0 && sc.layer_region(region)) {
      const int layer = sc.region_layer(region);
      const Rgb k = layer < 0 ? sc.interior_pixel(region, h, t.blur, prep) : Rgb{};
      float v[kT];
      for (int j = j0; j < j0 + bh; ++j) {
        if (layer >= 0) {
          grid.expand(j, layer, 0, i0, bw, v);
        }
        for (int i = 0; i < bw; ++i) {
          const float x = layer >= 0 ? v[i] : k.r;
          store(Rgb{x, x, x}, j * kT + i0 + i, plane, grey);
        }
      }
      return;
    }
    float rows[kMaxLayers][kT] = {};
    float layer[kMaxLayers] = {0, 0};
    for (int j = j0; j < j0 + bh; ++j) {
      m.row(j, l, r);
      if (region >= 0 && sc.interior_row(region, l, r, i0, bw, t.blur, prep, rows[0])) {
        for (int i = 0; i < bw; ++i) {
          store(Rgb{rows[0][i], rows[0][i], rows[0][i]}, j * kT + i0 + i, plane, grey);
        }
        continue;
      }
      if (region < 0) {
        for (int k = 0; k < kMaxLayers; ++k) {
          grid.expand(j, k, 0, i0, bw, rows[k]);
        }
      }
      for (int i = 0; i < bw; ++i) {
        TileMap::at(l, r, i0 + i, true, h);
        const int px = j * kT + i0 + i;
        if (region >= 0) {
          store(sc.interior_pixel(region, h, t.blur, prep), px, plane, grey);
        } else {
          for (int k = 0; k < kMaxLayers; ++k) {
            layer[k] = rows[k][i];
          }
          store(sc.edge_pixel(h, t.blur, layer, prep), px, plane, grey);
        }
      }
    }
  }

  // A tile whose corners do not all reach the plane: each pixel's own ray and footprint.
  template <class Scene>
  void shade_exact(const Scene& sc, const FrameGeometry& g, int x0, int y0, int tw, int th) {
    const std::size_t plane = static_cast<std::size_t>(kT) * kT;
    const Ray* table = rays->data();
    PlaneHit h{};
    for (int j = 0; j < th; ++j) {
      const int py = y0 + j;
      const Ray* row = table + static_cast<std::size_t>(py) * W;
      for (int i = 0; i < tw; ++i) {
        const int px = x0 + i;
        const Ray& ray = row[px];
        const int k = j * kT + i;
        if (std::isnan(ray.x) || !hit_plane(g, ray.x, ray.y, 0.0, h)) {
          store(Rgb{}, k, plane, false);
          continue;
        }
        TileBlur b;
        const Ray& ru = px + 1 < W ? row[px + 1] : row[px - 1];
        const Ray& rv = py + 1 < H ? row[px + W] : row[px - W];
        plane_footprint(g, h, ray, ru, rv, b.eu, b.ev);
        b.cov.xx = sigma_eff2 * (b.eu[0] * b.eu[0] + b.ev[0] * b.ev[0]) + 1e-18;
        b.cov.xy = sigma_eff2 * (b.eu[0] * b.eu[1] + b.ev[0] * b.ev[1]);
        b.cov.yy = sigma_eff2 * (b.eu[1] * b.eu[1] + b.ev[1] * b.ev[1]) + 1e-18;
        b.isx = 1.0 / std::sqrt(b.cov.xx);
        b.isy = 1.0 / std::sqrt(b.cov.yy);
        float layer[kMaxLayers] = {0, 0};
        sc.layers_at(h.x, h.y, 3u, layer);
        typename Scene::Prep prep;
        sc.prepare(h, 1e9, b, prep);  // no tile to cull against: every part of the scene
        store(sc.edge_pixel(h, b, layer, prep), k, plane, false);
      }
    }
  }

  void store(const Rgb& v, int k, std::size_t plane, bool grey) noexcept {
    if (C == 1) {
      lin[static_cast<std::size_t>(k)] = (v.r + v.g + v.b) * (1.0f / 3.0f);
    } else if (grey) {
      lin[static_cast<std::size_t>(k)] = v.r;
    } else {
      lin[static_cast<std::size_t>(k)] = v.r;
      lin[static_cast<std::size_t>(k) + plane] = v.g;
      lin[static_cast<std::size_t>(k) + 2 * plane] = v.b;
    }
  }

  RenderStats render_into(const RenderRequest& req, std::span<std::uint8_t> out) {
    check(req);
    refuse(out.size() != deckhand::frame_bytes(format, W, H),
           "loop renderer: the output buffer does not have the frame's size");
    if (texture.seed() != req.scene_seed) {
      texture.regenerate(req.scene_seed);
    }
    const FrameGeometry g =
        frame_geometry(compose(req.target_from_body, req.mount.body_from_camera));
    if (req.target_from_body_end) {
      const Pose start = interpolate(req.target_from_body, *req.target_from_body_end, -1.0);
      const FrameGeometry g0 = frame_geometry(compose(start, req.mount.body_from_camera));
      const FrameGeometry g1 =
          frame_geometry(compose(*req.target_from_body_end, req.mount.body_from_camera));
      hit_nodes(g, &g0, &g1);
    } else {
      hit_nodes(g, nullptr, nullptr);
    }
    Xoshiro256 rng(mix64(req.seed ^ 0x6c6f6f7066ULL));
    RenderStats st;
    st.time_samples = 1;
    std::uint32_t clipped = 0;
    if (target.is_moire()) {
      const MoireShader s = moire_shader(req, g);
      render_tiles(MoireScene{&s, &cdf, &sin_table}, g, req.exposure_gain, req.noise, rng, out,
                   clipped);
    } else {
      // The full renderer's H-1 shader (shader_setup.h): no clutter, occluders or wear here.
      const HShader s =
          h_shader_of(std::get<HMarkerTarget>(target.target), req.h, sensor, g, texture);
      NestedHShader n{};
      if (target.is_nested()) {
        n = nested_h_shader(s, *target.inner);
      }
      render_tiles(HScene{&s, &cdf, &sin_table, target.is_nested() ? &n : nullptr}, g,
                   req.exposure_gain, req.noise, rng, out, clipped);
    }
    st.saturated_values = clipped;
    return st;
  }
};

bool LoopRenderer::supports(const TargetFile& target) noexcept {
  // H-1N's inner H is drawn here too; MT-1N's inner cell by the full renderer only.
  return target.is_h_marker() || (target.is_moire() && !target.is_nested());
}

LoopRenderer::LoopRenderer(const CameraFile& camera, const TargetFile& target)
    : impl_(std::make_unique<Impl>(camera, target)) {}

LoopRenderer::~LoopRenderer() = default;

RenderStats LoopRenderer::render_into(const RenderRequest& req, std::span<std::uint8_t> out) {
  return impl_->render_into(req, out);
}

std::size_t LoopRenderer::frame_bytes() const noexcept {
  return deckhand::frame_bytes(impl_->format, impl_->W, impl_->H);
}

std::uint32_t LoopRenderer::interior_tiles() const noexcept {
  return impl_->interior_tiles;
}

std::uint32_t LoopRenderer::tiles() const noexcept {
  return static_cast<std::uint32_t>(impl_->NX * impl_->NY);
}

}  // namespace deckhand::render
