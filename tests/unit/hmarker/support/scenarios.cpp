#include "scenarios.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace deckhand::hmarker::test {

namespace {
bool inside_h(const HMarkerTarget& t, double x, double y) {
  const double L = t.length_m / 2, W = t.width_m / 2, I = W - t.stroke_m,
               C = t.crossbar_height_m / 2;
  const double ay = std::abs(y);
  return (std::abs(x) <= L && ay >= I && ay <= W) || (std::abs(x) <= C && ay <= I);
}
}  // namespace

const char* condition_name(Condition c) {
  switch (c) {
    case Condition::kClean: return "clean";
    case Condition::kOccluded: return "occluded";
    case Condition::kHard: return "hard";
    case Condition::kMarkerFree: return "marker-free";
    case Condition::kHeavyOcclusion: return "heavy-occlusion";
  }
  return "?";
}

bool parse_condition(const std::string& s, Condition& c) {
  for (Condition k : {Condition::kClean, Condition::kOccluded, Condition::kHard,
                      Condition::kMarkerFree, Condition::kHeavyOcclusion}) {
    if (s == condition_name(k)) {
      c = k;
      return true;
    }
  }
  return false;
}

Scenes::Scenes(const std::string& dir)
    : camera(load_camera_file(dir + "/config/cameras/cam-pelican.toml")),
      target_file(load_target_file(dir + "/config/targets/h1.toml")),
      target(std::get<HMarkerTarget>(target_file.target)) {
  renderer.push_back(std::make_unique<render::Renderer>(camera, target_file));
  for (double noise : {4.0, 5.0, 6.0}) {
    CameraFile c = camera;
    c.sensor.read_noise_dn = noise;
    c.sensor.psf_sigma_px = 1.1;
    renderer.push_back(std::make_unique<render::Renderer>(c, target_file));
  }
}

std::vector<std::uint8_t> Scenes::render(const Frame& f, render::RenderStats* stats) {
  return renderer[static_cast<std::size_t>(f.sensor)]->render(f.request, stats);
}

std::vector<std::vector<Vec2>> make_occluders(double fraction, std::uint64_t seed,
                                              const HMarkerTarget& t) {
  // One or two rectangles (a hose, a boot, a cable run, ...) over the H, sized so that the
  // covered share of the paint (on a 4 mm grid, ignoring parallax) is close to `fraction`.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int pieces = u(rng) < 0.5 ? 1 : 2;
  std::vector<std::vector<Vec2>> out;
  for (int p = 0; p < pieces; ++p) {
    const double share = fraction / pieces;
    const double ang = kPi * u(rng);
    Vec2 c;
    do {
      c = {(u(rng) - 0.5) * t.length_m, (u(rng) - 0.5) * t.width_m};
    } while (!inside_h(t, c.x(), c.y()));
    const double aspect = 0.3 + 0.7 * u(rng);
    const double ca = std::cos(ang), sa = std::sin(ang);
    auto covered = [&](double hx) {
      const double hy = hx * aspect;
      int in = 0, tot = 0;
      for (double x = -t.length_m / 2; x < t.length_m / 2; x += 0.004) {
        for (double y = -t.width_m / 2; y < t.width_m / 2; y += 0.004) {
          if (!inside_h(t, x, y)) {
            continue;
          }
          ++tot;
          const double lx = ca * (x - c.x()) + sa * (y - c.y());
          const double ly = -sa * (x - c.x()) + ca * (y - c.y());
          in += std::abs(lx) <= hx && std::abs(ly) <= hy;
        }
      }
      return tot ? double(in) / tot : 0.0;
    };
    double lo = 0.0, hi = t.length_m;
    for (int it = 0; it < 24; ++it) {
      const double mid = 0.5 * (lo + hi);
      (covered(mid) < share ? lo : hi) = mid;
    }
    const double hx = 0.5 * (lo + hi), hy = hx * aspect;
    std::vector<Vec2> poly;
    for (const Vec2& q : {Vec2(-hx, -hy), Vec2(hx, -hy), Vec2(hx, hy), Vec2(-hx, hy)}) {
      poly.push_back(c + Vec2(ca * q.x() - sa * q.y(), sa * q.x() + ca * q.y()));
    }
    out.push_back(poly);
  }
  return out;
}

std::vector<Frame> make_sequence(Condition cond, int n, std::uint64_t seed, const HMarkerTarget& t,
                                 const CameraModel& camera) {
  std::mt19937_64 rng(seed * 7919 + static_cast<std::uint64_t>(cond));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Frame> out;
  double ph[6];
  for (double& p : ph) {
    p = 2 * kPi * u(rng);
  }
  const double yaw0 = 2 * kPi * u(rng);
  for (int i = 0; i < n; ++i) {
    // Heavy occlusion flies the sweep of a 600-frame sequence (rates of a 30 s flight): the ring
    // cue holds the yaw of the last H fix for up to a second.
    const int span = cond == Condition::kHeavyOcclusion ? std::max(n, 600) : n;
    const double s = span > 1 ? double(i) / (span - 1) : 0.0;
    Frame f;
    render::RenderRequest& r = f.request;
    // Distance along the optical axis sweeps the envelope twice; the deck rolls and pitches up
    // to ±15° (the body stays level in the world, so the deck's tilt is the body's attitude in
    // T); yaw turns through a full circle.
    const double h = 1.8 - 0.8 * std::cos(2 * kPi * 2 * s + ph[0]);
    const double roll = deg_to_rad(15) * std::sin(2 * kPi * 3.1 * s + ph[1]);
    const double pitch = deg_to_rad(15) * std::sin(2 * kPi * 2.3 * s + ph[2]);
    const double yaw = yaw0 + 2 * kPi * s + 0.3 * std::sin(2 * kPi * 5 * s + ph[3]);
    r.target_from_body.R = rotation_from_euler({roll, pitch, yaw});
    // The camera looks along the body's z axis at the deck centre, with a lateral offset shrunk
    // until the whole H (plus a margin) is inside the field of view.
    const double ox = std::sin(2 * kPi * 1.7 * s + ph[4]), oy = std::sin(2 * kPi * 1.3 * s + ph[5]);
    for (double lat = 0.05 * h; lat >= 0; lat -= 0.005 * h) {
      r.target_from_body.p = r.target_from_body.R * Vec3(lat * ox, lat * oy, -h);
      const Pose C_T =
          camera_pose_in_target(r.target_from_body, CameraMount::spec_default()).inverse();
      bool in_view = true;
      const double L = t.length_m / 2 + 0.01, W = t.width_m / 2 + 0.01;
      for (const Vec2& c : {Vec2(-L, -W), Vec2(L, -W), Vec2(L, W), Vec2(-L, W)}) {
        const auto px = camera.project(C_T.apply(Vec3(c.x(), c.y(), 0)));
        in_view = in_view && px && camera.in_image(*px, 6.0);
      }
      if (in_view) {
        break;
      }
    }
    r.seed = seed * 1000003 + static_cast<std::uint64_t>(i);
    r.scene_seed = seed * 31 + static_cast<std::uint64_t>(i / 25);  // deck changes now and then
    r.supersample = 2;
    switch (cond) {
      case Condition::kClean: break;
      case Condition::kOccluded: {
        r.h.occluders = make_occluders(0.10 + 0.20 * u(rng), r.seed, t);
        r.h.occluder_height_m = 0.02 + 0.08 * u(rng);
        r.h.occluder_dn = u(rng) < 0.5 ? 10 + 30 * u(rng) : 120 + 110 * u(rng);
        r.h.clutter_count = 12;
        break;
      }
      case Condition::kHard:
        f.sensor = 1 + static_cast<int>(3 * u(rng)) % 3;
        r.h.paint_dn = 150;
        r.h.deck_dn = 60;
        r.h.wear = 0.5 + 0.3 * u(rng);
        r.h.glare_strength = 0.25 + 0.35 * u(rng);
        r.h.glare_center_px = {752 * u(rng), 480 * u(rng)};
        r.h.glare_radius_px = 40 + 60 * u(rng);
        r.h.rain_streaks = 20 + static_cast<int>(20 * u(rng));
        r.h.illumination_gradient = (u(rng) < 0.5 ? -1 : 1) * (0.5 + 0.3 * u(rng));
        r.h.clutter_count = 6;
        break;
      case Condition::kMarkerFree:
        r.h.draw_marker = false;
        r.h.draw_ring = (i % 3) == 0;
        r.h.clutter_count = 16;
        if (i % 4 == 1) {
          r.h.rain_streaks = 20;
          r.h.glare_strength = 0.3;
          r.h.glare_center_px = {752 * u(rng), 480 * u(rng)};
          r.h.glare_radius_px = 60;
        }
        break;
      case Condition::kHeavyOcclusion: {
        // Occluders drawn once per block (a tarp or a crew member stays put for a while), from
        // their own generator so that nothing else in the frame depends on them.
        const int block = i / kHeavyBlock;
        std::mt19937_64 brng(seed * 2654435761u + static_cast<std::uint64_t>(block));
        std::uniform_real_distribution<double> ub(0.0, 1.0);
        const double fraction = 0.40 + 0.40 * ub(brng);
        const double height = 0.01 + 0.05 * ub(brng);
        const double dn = ub(brng) < 0.5 ? 10 + 30 * ub(brng) : 120 + 110 * ub(brng);
        if (i % kHeavyBlock >= kHeavyClean) {
          r.h.occluders =
              make_occluders(fraction, seed * 1000003 + static_cast<std::uint64_t>(block), t);
          r.h.occluder_height_m = height;
          r.h.occluder_dn = dn;
        }
        r.h.clutter_count = 8;
        break;
      }
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace deckhand::hmarker::test
