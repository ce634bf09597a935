#pragma once
// An independent generator of time-of-flight depth frames of the H-1 deck (issue 18), written
// from the camera file and SPEC §1/§2/§4 alone — not from src/render/depth_renderer nor from
// the project's camera model, so that a bias the renderer shares with the fitter cannot hide.
//
// What it models, and how it differs from the project's renderer:
// - the camera file read with toml++ directly; its own pinhole + radial–tangential distortion
//   (inverted by Newton's method), its own ZYX rotations, the SPEC §1 default mount and the
//   file's extrinsic;
// - per pixel 3 × 3 sub-rays onto the deck square (and the floor below it), each return an
//   amplitude (reflectivity × cos(incidence) / d²) and a phase at the modulation frequency;
//   a pixel measures the phase of the sum of its returns' phasors (the physical ToF mixing,
//   not a weighted mean of distances), so pixels straddling the deck's edge are flying pixels
//   and pixels straddling the paint's edge are pulled toward the brighter paint;
// - a little lens scatter: each pixel's phasor sum takes `scatter` of its 4-neighbours' sums
//   (mixed pixels one pixel beyond every edge);
// - the white paint of the H and the ring returning `paint_offset_m` long (amplitude-
//   dependent range error), the dark deck and the floor true;
// - noise along the ray, σ = σ0 + k·d² (the file's model), dropouts, the valid band,
//   quantisation to the file's counts; radial or z values as the file says.
// Random numbers: SplitMix64 + Box–Muller, seeded per frame.
#include <toml++/toml.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace deckhand::tof::indep {

using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;

struct IndepCamera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool radial = true;
  double scale_m = 0.0001, min_m = 0.0, max_m = 10.0;
  double sigma0_m = 0.0, sigma_quad = 0.0;
  M3 R_CD = M3::Identity();
  V3 p_CD = V3::Zero();
};

// ZYX (yaw, then pitch, then roll): R = Rz(yaw) Ry(pitch) Rx(roll), SPEC §1.
inline M3 indep_rot_zyx(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cyw = std::cos(yaw), syw = std::sin(yaw);
  M3 rx, ry, rz;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rz << cyw, -syw, 0, syw, cyw, 0, 0, 0, 1;
  return rz * ry * rx;
}

inline IndepCamera indep_load_camera(const std::string& path) {
  const toml::table t = toml::parse_file(path);
  const auto num = [&](const char* table, const char* key, double fallback, bool required) {
    const auto v = table ? t[table][key].value<double>() : t[key].value<double>();
    if (!v && required) {
      throw std::runtime_error(path + ": missing " + (table ? std::string(table) + "." : "") + key);
    }
    return v ? *v : fallback;
  };
  IndepCamera c;
  c.width = static_cast<int>(num(nullptr, "width_px", 0, true));
  c.height = static_cast<int>(num(nullptr, "height_px", 0, true));
  c.fx = num("intrinsics", "fx_px", 0, true);
  c.fy = num("intrinsics", "fy_px", 0, true);
  c.cx = num("intrinsics", "cx_px", 0, true);
  c.cy = num("intrinsics", "cy_px", 0, true);
  c.k1 = num("distortion", "k1", 0, false);
  c.k2 = num("distortion", "k2", 0, false);
  c.p1 = num("distortion", "p1", 0, false);
  c.p2 = num("distortion", "p2", 0, false);
  c.k3 = num("distortion", "k3", 0, false);
  c.radial = t["depth"]["kind"].value_or(std::string("z")) == "radial";
  c.scale_m = num("depth", "scale_m", 0, true);
  c.min_m = num("depth", "min_range_m", 0.0, false);
  c.max_m = num("depth", "max_range_m", 10.0, false);
  c.sigma0_m = num("depth", "noise_sigma0_m", 0.0, false);
  c.sigma_quad = num("depth", "noise_sigma_quad_per_m", 0.0, false);
  if (const auto* rpy = t["extrinsic"]["rotation_rpy_deg"].as_array(); rpy && rpy->size() == 3) {
    const double k = 3.14159265358979323846 / 180.0;
    c.R_CD = indep_rot_zyx(k * (*rpy)[0].value_or(0.0), k * (*rpy)[1].value_or(0.0),
                           k * (*rpy)[2].value_or(0.0));
  }
  if (const auto* tr = t["extrinsic"]["translation_m"].as_array(); tr && tr->size() == 3) {
    c.p_CD = V3((*tr)[0].value_or(0.0), (*tr)[1].value_or(0.0), (*tr)[2].value_or(0.0));
  }
  return c;
}

// Normalised ray (x, y, 1) of pixel (u, v): Newton on the distortion model.
inline V3 indep_pixel_ray(const IndepCamera& c, double u, double v) {
  const double xd = (u - c.cx) / c.fx, yd = (v - c.cy) / c.fy;
  double x = xd, y = yd;
  for (int it = 0; it < 20; ++it) {
    const double r2 = x * x + y * y;
    const double rad = 1 + c.k1 * r2 + c.k2 * r2 * r2 + c.k3 * r2 * r2 * r2;
    const double fx = x * rad + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x) - xd;
    const double fy = y * rad + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y - yd;
    if (std::abs(fx) + std::abs(fy) < 1e-15) {
      break;
    }
    const double drad = 2 * c.k1 + 4 * c.k2 * r2 + 6 * c.k3 * r2 * r2;  // d rad / d r2
    const double j11 = rad + x * drad * 2 * x + 2 * c.p1 * y + c.p2 * 6 * x;
    const double j12 = x * drad * 2 * y + 2 * c.p1 * x + c.p2 * 2 * y;
    const double j21 = y * drad * 2 * x + c.p1 * 2 * x + 2 * c.p2 * y;
    const double j22 = rad + y * drad * 2 * y + c.p1 * 6 * y + 2 * c.p2 * x;
    const double det = j11 * j22 - j12 * j21;
    x -= (j22 * fx - j12 * fy) / det;
    y -= (-j21 * fx + j11 * fy) / det;
  }
  return V3(x, y, 1.0);
}

// The H-1 paint (SPEC §4): uprights x ∈ [−0.15, 0.15], |y| ∈ [0.05, 0.09]; crossbar |x| ≤ 0.02,
// |y| ≤ 0.05; ring outer radius 0.30, width 0.04.
inline bool indep_on_h1_paint(double x, double y) {
  const double ax = std::abs(x), ay = std::abs(y);
  if (ax <= 0.15 && ay >= 0.05 && ay <= 0.09) {
    return true;
  }
  if (ax <= 0.02 && ay <= 0.05) {
    return true;
  }
  const double r = std::hypot(x, y);
  return r >= 0.26 && r <= 0.30;
}

struct IndepScene {
  double deck_half_m = 1.0;  // the deck square |x|, |y| ≤ this (z = 0)
  double floor_drop_m = 1.0;
  bool paint = true;
  double paint_offset_m = 0.01;  // the paint's range error (positive: long)
  double deck_albedo = 0.15, paint_albedo = 0.85, floor_albedo = 0.4;
  double modulation_hz = 30e6;
  double scatter = 0.04;  // of each 4-neighbour's phasor sum added to a pixel's
  bool noise = true;
  double dropout = 0.01;
};

// The body pose in T (SPEC §1): p_TB and ZYX angles.
struct IndepBodyPose {
  V3 p = V3::Zero();
  double roll = 0, pitch = 0, yaw = 0;
};

class IndepDepthGenerator {
 public:
  explicit IndepDepthGenerator(IndepCamera cam) : cam_(std::move(cam)) {
    constexpr int kS = 3;
    rays_.resize(static_cast<std::size_t>(cam_.width * cam_.height * kS * kS));
    centre_ray_.resize(static_cast<std::size_t>(cam_.width * cam_.height));
    for (int v = 0; v < cam_.height; ++v) {
      for (int u = 0; u < cam_.width; ++u) {
        const int pix = v * cam_.width + u;
        centre_ray_[static_cast<std::size_t>(pix)] = indep_pixel_ray(cam_, u, v);
        for (int j = 0; j < kS; ++j) {
          for (int i = 0; i < kS; ++i) {
            rays_[static_cast<std::size_t>((pix * kS + j) * kS + i)] =
                indep_pixel_ray(cam_, u - 0.5 + (i + 0.5) / kS, v - 0.5 + (j + 0.5) / kS);
          }
        }
      }
    }
  }

  const IndepCamera& camera() const { return cam_; }

  // Counts, row-major; `seed` drives the noise and the dropouts.
  std::vector<std::uint16_t> render(const IndepBodyPose& body, const IndepScene& scene,
                                    std::uint64_t seed) const {
    constexpr int kS = 3;
    const int w = cam_.width, h = cam_.height;
    // D in T: T ← B ← C (SPEC §1 mount) ← D (extrinsic).
    const M3 R_TB = indep_rot_zyx(body.roll, body.pitch, body.yaw);
    M3 R_BC;
    R_BC << 0, -1, 0, 1, 0, 0, 0, 0, 1;
    const M3 R_TD = R_TB * R_BC * cam_.R_CD;
    const V3 o = body.p + R_TB * (R_BC * cam_.p_CD);
    const double k_phase = 4.0 * 3.14159265358979323846 * scene.modulation_hz / 299792458.0;
    std::vector<std::complex<double>> sum(static_cast<std::size_t>(w * h));
    for (int pix = 0; pix < w * h; ++pix) {
      // Returns of one surface and paint state differ by far less than a wavelength: their
      // phasor sum is the amplitude-weighted mean distance's (to 1e-9 m); only pixels mixing
      // surfaces sum phasors.
      std::complex<double> s(0.0, 0.0);
      double sum_a = 0.0, sum_at = 0.0;
      int kind = -1, returns = 0;
      bool mixed = false;
      std::array<double, kS * kS> ret_a{}, ret_t{};
      for (int k = 0; k < kS * kS; ++k) {
        const V3& r = rays_[static_cast<std::size_t>(pix * kS * kS + k)];
        const V3 d = R_TD * r.normalized();
        if (d.z() <= 1e-9) {
          continue;
        }
        double t = -o.z() / d.z();
        double albedo = scene.floor_albedo, offset = 0.0;
        const V3 hit = o + t * d;
        if (t > 0 && std::abs(hit.x()) <= scene.deck_half_m &&
            std::abs(hit.y()) <= scene.deck_half_m) {
          albedo = scene.deck_albedo;
          if (scene.paint && indep_on_h1_paint(hit.x(), hit.y())) {
            albedo = scene.paint_albedo;
            offset = scene.paint_offset_m;
          }
        } else {
          t = (scene.floor_drop_m - o.z()) / d.z();
          if (t <= 0) {
            continue;
          }
        }
        const double a = albedo * d.z() / (t * t);  // Lambertian, normal +z or −z alike
        const int this_kind = albedo == scene.floor_albedo ? 0 : (offset != 0.0 ? 2 : 1);
        mixed = mixed || (kind >= 0 && this_kind != kind);
        kind = this_kind;
        sum_a += a;
        sum_at += a * (t + offset);
        ret_a[static_cast<std::size_t>(returns)] = a;
        ret_t[static_cast<std::size_t>(returns)] = t + offset;
        ++returns;
      }
      if (!mixed && sum_a > 0.0) {
        s = std::polar(sum_a, k_phase * (sum_at / sum_a));
      } else {
        for (int k = 0; k < returns; ++k) {
          s += std::polar(ret_a[static_cast<std::size_t>(k)],
                          k_phase * ret_t[static_cast<std::size_t>(k)]);
        }
      }
      sum[static_cast<std::size_t>(pix)] = s;
    }
    std::uint64_t rng = seed * 0x9e3779b97f4a7c15ull + 0x1234567ull;
    std::vector<std::uint16_t> out(static_cast<std::size_t>(w * h), 0);
    const double wrap = 2.0 * 3.14159265358979323846 / k_phase;  // unambiguous range
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const int pix = v * w + u;
        std::complex<double> s = sum[static_cast<std::size_t>(pix)];
        const int nb[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
        for (const auto& n : nb) {
          const int uu = u + n[0], vv = v + n[1];
          if (uu >= 0 && uu < w && vv >= 0 && vv < h) {
            s += scene.scatter * sum[static_cast<std::size_t>(vv * w + uu)];
          }
        }
        const double g = gauss(rng);
        const bool dropped = uniform(rng) < scene.dropout;
        if (std::abs(s) <= 0.0 || dropped) {
          continue;
        }
        double radial = std::arg(s) / k_phase;
        if (radial < 0) {
          radial += wrap;
        }
        if (scene.noise) {
          radial += (cam_.sigma0_m + cam_.sigma_quad * radial * radial) * g;
        }
        double value = radial;
        if (!cam_.radial) {
          value = radial / centre_ray_[static_cast<std::size_t>(pix)].norm();
        }
        if (value < cam_.min_m || value > cam_.max_m) {
          continue;
        }
        const double q = std::floor(value / cam_.scale_m + 0.5);
        out[static_cast<std::size_t>(pix)] =
            q >= 1 && q <= 65535 ? static_cast<std::uint16_t>(q) : std::uint16_t{0};
      }
    }
    return out;
  }

  // Noise-free radial distance of the bare deck plane along pixel (u, v)'s centre ray (0: miss).
  double deck_radial_m(const IndepBodyPose& body, int u, int v) const {
    const M3 R_TB = indep_rot_zyx(body.roll, body.pitch, body.yaw);
    M3 R_BC;
    R_BC << 0, -1, 0, 1, 0, 0, 0, 0, 1;
    const M3 R_TD = R_TB * R_BC * cam_.R_CD;
    const V3 o = body.p + R_TB * (R_BC * cam_.p_CD);
    const V3 d = R_TD * centre_ray_[static_cast<std::size_t>(v * cam_.width + u)].normalized();
    return d.z() > 0 ? -o.z() / d.z() : 0.0;
  }

 private:
  static std::uint64_t next(std::uint64_t& s) {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  static double uniform(std::uint64_t& s) { return (next(s) >> 11) * (1.0 / 9007199254740992.0); }
  static double gauss(std::uint64_t& s) {
    const double u1 = 1.0 - uniform(s), u2 = uniform(s);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

  IndepCamera cam_;
  std::vector<V3> rays_;
  std::vector<V3> centre_ray_;
};

}  // namespace deckhand::tof::indep
