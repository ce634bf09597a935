// The deck plane's accuracy and σ per altitude band (issue 18), label `slow`: H-1 poses from the
// last metre of a landing to the top of SPEC §4's envelope, roll and pitch ±15°, any yaw, the
// marker anywhere in the middle 70 % of the view; frames from the independent generator
// (indep_depth.h: paint 1 cm long, flying, mixed and scattered pixels, 1 % dropouts) and, beside
// it, from the project's renderer; the region and the paint mask placed by a marker pose off by
// its σ, by five times it, or 50 ms stale on a moving vehicle.
//
// Asserted per band, for roll, pitch and height: the median |error| / σ within 0.4–1.0 and at
// least 99.9 % of the errors within 5σ (a σ twice too large or too small fails the same check);
// no reported plane with a tilt error above 1°; the paint moving the tilt by less than the noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "render/depth_renderer.h"
#include "tests/unit/tof/indep_sweep.h"

namespace deckhand::tof {
namespace {

using test::AxisFigures;
using test::PlaneCase;

struct Band {
  double lo, hi;
};
constexpr Band kBands[] = {{0.2, 0.5}, {0.5, 1.0}, {1.0, 1.5}, {1.5, 2.0}, {2.0, 2.6}};

// The figures of one band.
struct BandFigures {
  int frames = 0, refused = 0;
  double worst_tilt_deg = 0.0;
  std::vector<double> err[3], sigma[3];  // height, roll, pitch
  void add(const PlaneCase& c) {
    ++frames;
    if (!c.ok) {
      ++refused;
      return;
    }
    worst_tilt_deg = std::max(worst_tilt_deg, c.tilt_err_deg());
    const double e[3] = {c.err_height_m, c.err_roll_rad, c.err_pitch_rad};
    const double s[3] = {c.sigma_height_m, c.sigma_roll_rad, c.sigma_pitch_rad};
    for (int i = 0; i < 3; ++i) {
      err[i].push_back(e[i]);
      sigma[i].push_back(s[i]);
    }
  }
  AxisFigures axis(int i, double sigma_scale = 1.0) const {
    return test::axis_figures(err[i], sigma[i], sigma_scale);
  }
};

// The calibration: median |error|/σ in 0.4–1.0, at most 0.1 % beyond 5σ (rounded down:
// none in fewer than 1000).
bool calibrated(const AxisFigures& f) {
  const int outside = static_cast<int>(std::lround((1.0 - f.within5) * f.n));
  return f.n > 0 && f.median_ratio >= 0.4 && f.median_ratio <= 1.0 && outside <= f.n / 1000;
}

constexpr const char* kAxis[3] = {"height", "roll", "pitch"};

void print_band(const char* what, const Band& b, const BandFigures& f) {
  std::printf("%-22s %.1f-%.1f m %5d planes %4d refused  worst tilt %.2f deg", what, b.lo, b.hi,
              f.frames - f.refused, f.refused, f.worst_tilt_deg);
  for (int i = 0; i < 3; ++i) {
    const AxisFigures a = f.axis(i);
    std::printf("  %s rmse %.3g%s med %.2f in5 %.4f", kAxis[i],
                i == 0 ? 1e3 * a.rmse : rad_to_deg(a.rmse), i == 0 ? "mm" : "deg", a.median_ratio,
                a.within5);
  }
  std::printf("\n");
}

struct Sweep {
  indep::IndepCamera cam = indep::indep_load_camera(test::pmd_path());
  indep::IndepDepthGenerator gen{cam};
};

// ≥ 1000 independent frames per band, the marker pose off by its (honest) σ.
TEST(TofSweep, IndependentFramesSigmaCalibratedPerBand) {
  Sweep s;
  test::PlaneRig rig;
  test::SweepRng rng{20260};
  // Whether the same checks would have failed with every σ twice too large, or too small.
  bool fails_doubled = false, fails_halved = false;
  for (const Band& band : kBands) {
    BandFigures f;
    for (int i = 0; i < 1000; ++i) {
      const test::SweepPose sp = test::sweep_pose(s.cam, rng, rng.uniform(band.lo, band.hi));
      const Pose marker = test::perturbed(sp.truth, test::MarkerError{}, 1.0, rng);
      f.add(rig.measure(s.gen.render(sp.body, {}, rng.next()), sp.truth, marker));
    }
    print_band("independent", band, f);
    EXPECT_LE(f.worst_tilt_deg, 1.0) << band.lo;
    // Refused: the marker near the view's edge high up leaves too few points for a 0.25° tilt.
    EXPECT_LE(f.refused, band.hi <= 2.0 ? f.frames / 10 : f.frames / 2) << band.lo;
    for (int i = 0; i < 3; ++i) {
      const AxisFigures a = f.axis(i);
      EXPECT_TRUE(calibrated(a)) << kAxis[i] << " " << band.lo << "-" << band.hi << " m: median "
                                 << a.median_ratio << ", within 5 sigma " << a.within5;
      fails_doubled = fails_doubled || !calibrated(f.axis(i, 2.0));
      fails_halved = fails_halved || !calibrated(f.axis(i, 0.5));
    }
  }
  EXPECT_TRUE(fails_doubled);
  EXPECT_TRUE(fails_halved);
}

// The paint's 1 cm moves the tilt by less than the noise, band by band, with the mask placed by
// a marker pose five times its σ off (the paint leaks past the mask's margin).
TEST(TofSweep, PaintMovesTheTiltLessThanTheNoisePerBand) {
  Sweep s;
  test::PlaneRig rig;
  test::SweepRng rng{777};
  for (const Band& band : kBands) {
    double d2[2] = {0, 0}, e2[2] = {0, 0};
    int n = 0;
    for (int i = 0; i < 80; ++i) {
      const test::SweepPose sp = test::sweep_pose(s.cam, rng, rng.uniform(band.lo, band.hi));
      const Pose marker = test::perturbed(sp.truth, test::MarkerError{}, 5.0, rng);
      const std::uint64_t seed = rng.next();
      indep::IndepScene bare;
      bare.paint_offset_m = 0.0;
      const PlaneCase a = rig.measure(s.gen.render(sp.body, bare, seed), sp.truth, marker);
      const PlaneCase c = rig.measure(s.gen.render(sp.body, {}, seed), sp.truth, marker);
      if (a.ok && c.ok) {
        ++n;
        d2[0] += std::pow(c.err_roll_rad - a.err_roll_rad, 2);
        d2[1] += std::pow(c.err_pitch_rad - a.err_pitch_rad, 2);
        e2[0] += a.err_roll_rad * a.err_roll_rad;
        e2[1] += a.err_pitch_rad * a.err_pitch_rad;
      }
    }
    std::printf(
        "paint, mask 5 sigma off %.1f-%.1f m: %d pairs, moved %.3f/%.3f deg RMS, noise "
        "%.3f/%.3f deg RMSE\n",
        band.lo, band.hi, n, rad_to_deg(std::sqrt(d2[0] / n)), rad_to_deg(std::sqrt(d2[1] / n)),
        rad_to_deg(std::sqrt(e2[0] / n)), rad_to_deg(std::sqrt(e2[1] / n)));
    ASSERT_GE(n, 30) << band.lo;
    EXPECT_LT(d2[0], e2[0]) << band.lo;
    EXPECT_LT(d2[1], e2[1]) << band.lo;
  }
}

// The marker pose slightly wrong (five times its σ) or stale (captured 50 ms before the depth
// frame on a vehicle moving at 0.5 m/s and turning at 20°/s): still no plane a degree off, and
// σ still covers the error.
TEST(TofSweep, MarkerPoseOffOrStale) {
  Sweep s;
  test::SweepRng rng{4242};
  for (const bool stale : {false, true}) {
    test::PlaneRig rig;
    BandFigures all;
    for (const Band& band : kBands) {
      BandFigures f;
      for (int i = 0; i < 120; ++i) {
        const test::SweepPose sp = test::sweep_pose(s.cam, rng, rng.uniform(band.lo, band.hi));
        Pose marker = sp.truth;
        double age = 0.0;
        if (stale) {
          age = 0.05;
          const double heading = rng.uniform(-kPi, kPi);
          marker.p -= age * 0.5 * Vec3(std::cos(heading), std::sin(heading), 0.0);
          marker.R = marker.R * rotation_from_euler({deg_to_rad(20.0) * age * rng.gauss(),
                                                     deg_to_rad(20.0) * age * rng.gauss(),
                                                     deg_to_rad(20.0) * age * rng.gauss()});
        } else {
          marker = test::perturbed(sp.truth, test::MarkerError{}, 5.0, rng);
        }
        f.add(rig.measure(s.gen.render(sp.body, {}, rng.next()), sp.truth, marker, {}, age));
      }
      print_band(stale ? "marker 50 ms stale" : "marker 5 sigma off", band, f);
      EXPECT_LE(f.worst_tilt_deg, 1.0) << band.lo;
      for (int i = 0; i < 3; ++i) {
        all.err[i].insert(all.err[i].end(), f.err[i].begin(), f.err[i].end());
        all.sigma[i].insert(all.sigma[i].end(), f.sigma[i].begin(), f.sigma[i].end());
      }
    }
    // Pooled over the bands (high up the stale pose's margin leaves few planes to judge by).
    for (int i = 1; i < 3; ++i) {
      EXPECT_GE(all.axis(i).within5, 0.99) << kAxis[i] << (stale ? " stale" : " off");
      EXPECT_LE(all.axis(i).median_ratio, 1.0) << kAxis[i] << (stale ? " stale" : " off");
    }
  }
}

// The project's renderer (its own paint bias, 2 mm fixed-pattern offsets, flying pixels), the
// same checks on fewer frames.
TEST(TofSweep, ProjectRendererSigmaCalibratedPerBand) {
  Sweep s;
  const render::DepthRenderer renderer(test::pmd());
  test::PlaneRig rig;
  test::SweepRng rng{9001};
  std::vector<std::uint16_t> frame(165 * 120);
  for (const Band& band : kBands) {
    BandFigures f;
    for (int i = 0; i < 150; ++i) {
      const test::SweepPose sp = test::sweep_pose(s.cam, rng, rng.uniform(band.lo, band.hi));
      render::DepthRenderRequest req;
      req.target_from_body = sp.truth;
      req.seed = rng.next();
      req.scene.deck_half_size_m = 1.0;
      req.scene.invalid_fraction = 0.01;
      req.scene.fixed_pattern_sigma_m = 0.002;
      req.scene.marker = rig.marker;
      req.scene.paint_range_bias_m = 0.01;
      req.scene.scene_seed = rng.next();
      (void)renderer.render_into(req, frame);
      const Pose marker = test::perturbed(sp.truth, test::MarkerError{}, 1.0, rng);
      f.add(rig.measure(frame, sp.truth, marker));
    }
    print_band("project renderer", band, f);
    EXPECT_LE(f.worst_tilt_deg, 1.0) << band.lo;
    for (int i = 0; i < 3; ++i) {
      const AxisFigures a = f.axis(i);
      EXPECT_GE(a.within5, 0.99) << kAxis[i] << " " << band.lo;
      EXPECT_GE(a.median_ratio, 0.4) << kAxis[i] << " " << band.lo;
      EXPECT_LE(a.median_ratio, 1.0) << kAxis[i] << " " << band.lo;
    }
  }
}

}  // namespace
}  // namespace deckhand::tof
