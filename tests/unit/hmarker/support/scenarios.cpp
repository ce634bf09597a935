#include "scenarios.h"

#include <cmath>
#include <random>

namespace deckhand::hmarker::test {

const char* condition_name(Condition c) {
  switch (c) {
    case Condition::kClean: return "clean";
    case Condition::kOccluded: return "occluded";
    case Condition::kHard: return "hard";
    case Condition::kMarkerFree: return "marker-free";
  }
  return "?";
}

std::vector<std::vector<Vec2>> make_occluders(double fraction, std::uint64_t seed,
                                              const HMarkerTarget& t) {
  // One or two rectangles (a hose, a boot, a cable run...) placed over the H; their size is
  // chosen so that the covered share of the H's paint is close to `fraction`.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int pieces = u(rng) < 0.5 ? 1 : 2;
  std::vector<std::vector<Vec2>> out;
  for (int p = 0; p < pieces; ++p) {
    const double share = fraction / pieces;
    const double ang = kPi * u(rng);
    // Centre somewhere on the H's paint.
    Vec2 c;
    for (;;) {
      c = {(u(rng) - 0.5) * t.length_m, (u(rng) - 0.5) * t.width_m};
      if (inside_h(t, c.x(), c.y())) {
        break;
      }
    }
    // Grow a rectangle until it covers `share` of the paint (area estimate on a grid).
    const double aspect = 0.3 + 0.7 * u(rng);
    auto covered = [&](double half) {
      const double hx = half, hy = half * aspect;
      const double ca = std::cos(ang), sa = std::sin(ang);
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
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (covered(mid) < share ? lo : hi) = mid;
    }
    const double hx = 0.5 * (lo + hi), hy = hx * aspect;
    const double ca = std::cos(ang), sa = std::sin(ang);
    std::vector<Vec2> poly;
    for (const Vec2& q : {Vec2(-hx, -hy), Vec2(hx, -hy), Vec2(hx, hy), Vec2(-hx, hy)}) {
      poly.push_back(c + Vec2(ca * q.x() - sa * q.y(), sa * q.x() + ca * q.y()));
    }
    out.push_back(poly);
  }
  return out;
}

std::vector<Clutter> make_clutter(int count, std::uint64_t seed, double keep_out_radius_m,
                                  double deck_dn, double paint_dn) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Clutter> out;
  for (int i = 0; i < count; ++i) {
    Clutter c;
    const double r = keep_out_radius_m + 0.05 + 0.9 * u(rng);
    const double a = 2 * kPi * u(rng);
    c.centre_m = {r * std::cos(a), r * std::sin(a)};
    const double k = u(rng);
    c.kind = k < 0.5 ? Clutter::kRect : (k < 0.75 ? Clutter::kDisc : Clutter::kStripe);
    if (c.kind == Clutter::kStripe) {
      c.half_m = {0.2 + 0.4 * u(rng), 0.01 + 0.02 * u(rng)};
    } else {
      c.half_m = {0.02 + 0.12 * u(rng), 0.02 + 0.12 * u(rng)};
    }
    c.angle_rad = kPi * u(rng);
    c.dn = deck_dn + (paint_dn - deck_dn) * (0.3 + 0.9 * u(rng)) * (u(rng) < 0.2 ? -0.4 : 1.0);
    out.push_back(c);
  }
  return out;
}

std::vector<Frame> make_sequence(Condition cond, int n, std::uint64_t seed, const HMarkerTarget& t,
                                 const CameraModel& camera) {
  std::mt19937_64 rng(seed * 7919 + static_cast<std::uint64_t>(cond));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Frame> out;
  const double ph[6] = {2 * kPi * u(rng), 2 * kPi * u(rng), 2 * kPi * u(rng),
                        2 * kPi * u(rng), 2 * kPi * u(rng), 2 * kPi * u(rng)};
  const double yaw0 = 2 * kPi * u(rng);
  for (int i = 0; i < n; ++i) {
    const double s = n > 1 ? double(i) / (n - 1) : 0.0;
    Frame f;
    // Altitude sweeps the envelope twice (down and up), the deck rolls/pitches, yaw turns.
    const double h = 1.8 - 0.8 * std::cos(2 * kPi * 2 * s + ph[0]);
    const double roll = deg_to_rad(15) * std::sin(2 * kPi * 3.1 * s + ph[1]);
    const double pitch = deg_to_rad(15) * std::sin(2 * kPi * 2.3 * s + ph[2]);
    const double yaw = yaw0 + 2 * kPi * s + 0.3 * std::sin(2 * kPi * 5 * s + ph[3]);
    // Body roughly level in the world; the deck's tilt appears as the body's attitude in T.
    f.target_from_body.R = rotation_from_euler({roll, pitch, yaw});
    // The camera looks along the body's z axis at the deck centre, with a lateral offset that
    // is shrunk until the whole H (plus a margin) is inside cam-pelican's field of view.
    const double ox = std::sin(2 * kPi * 1.7 * s + ph[4]), oy = std::sin(2 * kPi * 1.3 * s + ph[5]);
    for (double lat = 0.05 * h; lat >= 0; lat -= 0.005 * h) {
      f.target_from_body.p = f.target_from_body.R * Vec3(lat * ox, lat * oy, -h);
      const Pose C_T =
          camera_pose_in_target(f.target_from_body, CameraMount::spec_default()).inverse();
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
    SynthOptions& o = f.options;
    o.seed = seed * 1000003 + static_cast<std::uint64_t>(i);
    o.psf_sigma_px = 0.7;
    o.read_noise_dn = 1.0;
    o.full_well_e = 20000;
    switch (cond) {
      case Condition::kClean: break;
      case Condition::kOccluded:
        o.occluders = make_occluders(0.10 + 0.20 * u(rng), o.seed, t);
        o.occluder_height_m = 0.02 + 0.08 * u(rng);
        o.occluder_dn = u(rng) < 0.5 ? 20 + 40 * u(rng) : 120 + 120 * u(rng);
        o.clutter = make_clutter(8, o.seed + 1, t.ring_outer_radius_m, o.deck_dn, o.paint_dn);
        o.deck_texture_dn = 6;
        break;
      case Condition::kHard:
        o.paint_dn = 150;
        o.deck_dn = 60;
        o.wear = 0.5;
        o.psf_sigma_px = 1.1;
        o.read_noise_dn = 4 + 2 * u(rng);
        o.full_well_e = 10000;
        o.glare_strength_dn = 80 + 80 * u(rng);
        o.glare_center_px = {752 * u(rng), 480 * u(rng)};
        o.glare_radius_px = 30 + 40 * u(rng);
        o.rain_streaks = 25;
        o.illumination_gradient = 0.6;
        o.illumination_angle_rad = 2 * kPi * u(rng);
        o.deck_texture_dn = 8;
        o.clutter = make_clutter(4, o.seed + 1, t.ring_outer_radius_m, o.deck_dn, o.paint_dn);
        break;
      case Condition::kMarkerFree:
        o.draw_marker = false;
        o.draw_ring = (i % 3) == 0;
        o.clutter = make_clutter(14, o.seed + 1, 0.0, o.deck_dn, o.paint_dn);
        o.deck_texture_dn = 6;
        o.read_noise_dn = 2.0;
        o.psf_sigma_px = 0.9;
        break;
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace deckhand::hmarker::test
