#include "synth_scene.h"

#include <algorithm>
#include <cmath>

namespace deckhand::hmarker::test {

bool inside_h(const HMarkerTarget& t, double x, double y) {
  const double L = t.length_m / 2, W = t.width_m / 2, I = W - t.stroke_m,
               C = t.crossbar_height_m / 2;
  const double ay = std::abs(y);
  if (std::abs(x) <= L && ay >= I && ay <= W) {
    return true;
  }
  return std::abs(x) <= C && ay <= I;
}

bool inside_ring(const HMarkerTarget& t, double x, double y) {
  if (t.ring_outer_radius_m <= 0 || t.ring_width_m <= 0) {
    return false;
  }
  const double r2 = x * x + y * y;
  const double ro = t.ring_outer_radius_m, ri = ro - t.ring_width_m;
  return r2 <= ro * ro && r2 >= ri * ri;
}

Pose camera_from_body_pose(const Pose& target_from_body) {
  return camera_pose_in_target(target_from_body, CameraMount::spec_default());
}

namespace {

bool in_polygon(const std::vector<Vec2>& poly, double x, double y) {
  bool in = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

struct Wave {
  double kx, ky, phase, amp;
};

double waves(const std::vector<Wave>& w, double x, double y) {
  double s = 0;
  for (const Wave& v : w) {
    s += v.amp * std::sin(v.kx * x + v.ky * y + v.phase);
  }
  return s;
}

std::vector<Wave> make_waves(std::mt19937_64& rng, int n, double k_min, double k_max) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Wave> w;
  for (int i = 0; i < n; ++i) {
    const double k = k_min * std::pow(k_max / k_min, u(rng));
    const double a = 2 * kPi * u(rng);
    w.push_back({k * std::cos(a), k * std::sin(a), 2 * kPi * u(rng), 1.0 / std::sqrt(double(n))});
  }
  return w;
}

double gauss(std::mt19937_64& rng) {
  // Box–Muller on the engine's raw output (deterministic everywhere).
  const double u1 = (double(rng() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  const double u2 = (double(rng() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}

}  // namespace

struct SynthRenderer::Scene {
  const SynthOptions* o;
  Vec3 origin;  // camera centre in T
  Mat3 R;       // R_TC
  std::vector<Wave> wear, texture;
};

SynthRenderer::SynthRenderer(const CameraModel& camera, const HMarkerTarget& target)
    : camera_(camera), target_(target), w_(camera.width()), h_(camera.height()) {
  grid_.resize(static_cast<std::size_t>(w_ + 1) * (h_ + 1));
  for (int j = 0; j <= h_; ++j) {
    for (int i = 0; i <= w_; ++i) {
      const auto n = camera_.undistort_pixel({i - 0.5, j - 0.5});
      grid_[static_cast<std::size_t>(j) * (w_ + 1) + i] = n ? *n : Vec2(1e3, 1e3);
    }
  }
}

Vec2 SynthRenderer::corner_ray(double u, double v) const {
  const double gu = std::clamp(u + 0.5, 0.0, double(w_) - 1e-9);
  const double gv = std::clamp(v + 0.5, 0.0, double(h_) - 1e-9);
  const int i = static_cast<int>(gu), j = static_cast<int>(gv);
  const double fu = gu - i, fv = gv - j;
  const auto at = [&](int a, int b) -> const Vec2& {
    return grid_[static_cast<std::size_t>(b) * (w_ + 1) + a];
  };
  return (1 - fv) * ((1 - fu) * at(i, j) + fu * at(i + 1, j)) +
         fv * ((1 - fu) * at(i, j + 1) + fu * at(i + 1, j + 1));
}

double SynthRenderer::material(const Scene& s, const Vec3& o, const Vec3& d, int* id) const {
  const SynthOptions& opt = *s.o;
  if (!(d.z() > 1e-9)) {
    *id = -1;
    return 0;
  }
  if (!opt.occluders.empty()) {
    const double lam = (-opt.occluder_height_m - o.z()) / d.z();
    if (lam > 0) {
      const Vec3 p = o + lam * d;
      for (std::size_t k = 0; k < opt.occluders.size(); ++k) {
        if (in_polygon(opt.occluders[k], p.x(), p.y())) {
          *id = 1000 + static_cast<int>(k);
          return opt.occluder_dn;
        }
      }
    }
  }
  const double lam = -o.z() / d.z();
  const Vec3 p = o + lam * d;
  const double x = p.x(), y = p.y();
  double deck = opt.deck_dn;
  if (opt.deck_texture_dn > 0) {
    deck += opt.deck_texture_dn * waves(s.texture, x, y);
  }
  for (std::size_t k = 0; k < opt.clutter.size(); ++k) {
    const Clutter& c = opt.clutter[k];
    const double ca = std::cos(c.angle_rad), sa = std::sin(c.angle_rad);
    const double lx = ca * (x - c.centre_m.x()) + sa * (y - c.centre_m.y());
    const double ly = -sa * (x - c.centre_m.x()) + ca * (y - c.centre_m.y());
    bool in = false;
    if (c.kind == Clutter::kDisc) {
      in = lx * lx + ly * ly <= c.half_m.x() * c.half_m.x();
    } else {
      in = std::abs(lx) <= c.half_m.x() && std::abs(ly) <= c.half_m.y();
    }
    if (in) {
      *id = 100 + static_cast<int>(k);
      return c.dn;
    }
  }
  const bool paint =
      (opt.draw_marker && inside_h(target_, x, y)) || (opt.draw_ring && inside_ring(target_, x, y));
  if (paint) {
    *id = 1;
    double f = 1.0;
    if (opt.wear > 0) {
      const double w = std::clamp(0.5 + 0.6 * waves(s.wear, x, y), 0.0, 1.0);
      f = 1.0 - opt.wear * w * w;
    }
    return deck + (opt.paint_dn - deck) * f;
  }
  *id = 0;
  return deck;
}

std::vector<std::uint8_t> SynthRenderer::render(const Pose& T_C, const SynthOptions& o,
                                                SynthStats* stats) const {
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + 12345);
  Scene s;
  s.o = &o;
  s.origin = T_C.p;
  s.R = T_C.R;
  s.wear = make_waves(rng, 12, 2 * kPi / 0.25, 2 * kPi / 0.03);
  s.texture = make_waves(rng, 8, 2 * kPi / 1.5, 2 * kPi / 0.2);

  const int W = w_, H = h_;
  auto ray_at = [&](double u, double v) {
    const Vec2 n = corner_ray(u, v);
    return Vec3(s.R * Vec3(n.x(), n.y(), 1.0));
  };
  // Materials at pixel corners (for the supersampling decision) and centres.
  std::vector<int> corner_id(static_cast<std::size_t>(W + 1) * (H + 1));
  for (int j = 0; j <= H; ++j) {
    for (int i = 0; i <= W; ++i) {
      int id;
      material(s, s.origin, ray_at(i - 0.5, j - 0.5), &id);
      corner_id[static_cast<std::size_t>(j) * (W + 1) + i] = id;
    }
  }
  std::vector<double> img(static_cast<std::size_t>(W) * H);
  const int ss = std::max(1, o.supersample);
  for (int j = 0; j < H; ++j) {
    for (int i = 0; i < W; ++i) {
      int id;
      const double c = material(s, s.origin, ray_at(i, j), &id);
      const std::size_t k0 = static_cast<std::size_t>(j) * (W + 1) + i;
      const bool uniform = corner_id[k0] == id && corner_id[k0 + 1] == id &&
                           corner_id[k0 + W + 1] == id && corner_id[k0 + W + 2] == id;
      double v = c;
      if (!uniform && ss > 1) {
        double sum = 0;
        for (int b = 0; b < ss; ++b) {
          for (int a = 0; a < ss; ++a) {
            int id2;
            sum += material(s, s.origin, ray_at(i - 0.5 + (a + 0.5) / ss, j - 0.5 + (b + 0.5) / ss),
                            &id2);
          }
        }
        v = sum / (ss * ss);
      }
      img[static_cast<std::size_t>(j) * W + i] = v;
    }
  }
  if (o.illumination_gradient != 0) {
    const double ca = std::cos(o.illumination_angle_rad), sa = std::sin(o.illumination_angle_rad);
    for (int j = 0; j < H; ++j) {
      for (int i = 0; i < W; ++i) {
        const double t = ((i - W / 2.0) * ca + (j - H / 2.0) * sa) / W;
        img[static_cast<std::size_t>(j) * W + i] *=
            std::max(0.05, 1.0 + o.illumination_gradient * t);
      }
    }
  }
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  if (o.rain_streaks > 0) {
    const double base = kPi / 2 + (u01(rng) - 0.5) * 0.6;
    for (int r = 0; r < o.rain_streaks; ++r) {
      const Vec2 a{u01(rng) * W, u01(rng) * H};
      const double ang = base + (u01(rng) - 0.5) * 0.2;
      const double len = 15 + 50 * u01(rng);
      const Vec2 dir{std::cos(ang), std::sin(ang)};
      const double amp = 20 + 35 * u01(rng);
      const Vec2 b = a + len * dir;
      const int x0 = std::max(0, int(std::min(a.x(), b.x())) - 3);
      const int x1 = std::min(W - 1, int(std::max(a.x(), b.x())) + 3);
      const int y0 = std::max(0, int(std::min(a.y(), b.y())) - 3);
      const int y1 = std::min(H - 1, int(std::max(a.y(), b.y())) + 3);
      for (int j = y0; j <= y1; ++j) {
        for (int i = x0; i <= x1; ++i) {
          const Vec2 p{double(i), double(j)};
          const double t = std::clamp((p - a).dot(dir), 0.0, len);
          const double d = (p - (a + t * dir)).norm();
          img[static_cast<std::size_t>(j) * W + i] += amp * std::exp(-d * d / (2 * 0.6 * 0.6));
        }
      }
    }
  }
  if (o.psf_sigma_px > 0) {
    const int r = static_cast<int>(std::ceil(3 * o.psf_sigma_px));
    std::vector<double> k(static_cast<std::size_t>(2 * r + 1));
    double ks = 0;
    for (int i = -r; i <= r; ++i) {
      ks += k[static_cast<std::size_t>(i + r)] =
          std::exp(-i * i / (2 * o.psf_sigma_px * o.psf_sigma_px));
    }
    for (double& v : k) {
      v /= ks;
    }
    std::vector<double> tmp(img.size());
    for (int j = 0; j < H; ++j) {
      for (int i = 0; i < W; ++i) {
        double a = 0;
        for (int t = -r; t <= r; ++t) {
          a += k[static_cast<std::size_t>(t + r)] *
               img[static_cast<std::size_t>(j) * W + std::clamp(i + t, 0, W - 1)];
        }
        tmp[static_cast<std::size_t>(j) * W + i] = a;
      }
    }
    for (int j = 0; j < H; ++j) {
      for (int i = 0; i < W; ++i) {
        double a = 0;
        for (int t = -r; t <= r; ++t) {
          a += k[static_cast<std::size_t>(t + r)] *
               tmp[static_cast<std::size_t>(std::clamp(j + t, 0, H - 1)) * W + i];
        }
        img[static_cast<std::size_t>(j) * W + i] = a;
      }
    }
  }
  if (o.glare_strength_dn > 0) {
    for (int j = 0; j < H; ++j) {
      for (int i = 0; i < W; ++i) {
        const double dx = i - o.glare_center_px.x(), dy = j - o.glare_center_px.y();
        img[static_cast<std::size_t>(j) * W + i] +=
            o.glare_strength_dn *
            std::exp(-(dx * dx + dy * dy) / (2 * o.glare_radius_px * o.glare_radius_px));
      }
    }
  }
  std::vector<std::uint8_t> out(img.size());
  for (std::size_t k = 0; k < img.size(); ++k) {
    double v = img[k];
    if (o.full_well_e > 0) {
      v += gauss(rng) * std::sqrt(std::max(v, 0.0) * 255.0 / o.full_well_e);
    }
    if (o.read_noise_dn > 0) {
      v += gauss(rng) * o.read_noise_dn;
    }
    out[k] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0l, 255l));
  }
  if (stats) {
    // Share of the H's paint hidden by occluders or outside the image, on a 2 mm grid.
    int total = 0, hidden = 0, outside = 0;
    const double step = 0.002;
    const double L = target_.length_m / 2, Wd = target_.width_m / 2;
    for (double x = -L + step / 2; x < L; x += step) {
      for (double y = -Wd + step / 2; y < Wd; y += step) {
        if (!inside_h(target_, x, y)) {
          continue;
        }
        ++total;
        const Vec3 p_T{x, y, 0};
        const Vec3 p_C = T_C.R.transpose() * (p_T - T_C.p);
        const auto px = camera_.project(p_C);
        if (!px || !camera_.in_image(*px)) {
          ++outside;
          ++hidden;
          continue;
        }
        const Vec3 d = p_T - s.origin;
        const double lam = (-o.occluder_height_m - s.origin.z()) / d.z();
        const Vec3 q = s.origin + lam * d;
        for (const auto& poly : o.occluders) {
          if (in_polygon(poly, q.x(), q.y())) {
            ++hidden;
            break;
          }
        }
      }
    }
    stats->h_occluded_fraction = total ? double(hidden) / total : 0;
    stats->h_visible_fraction = total ? 1.0 - double(outside) / total : 0;
  }
  return out;
}

}  // namespace deckhand::hmarker::test
