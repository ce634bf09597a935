// The deck plane on depth frames the project did not make (issue 18): indep_depth.h's frames of
// the H-1 deck — the paint 1 cm long, flying and mixed pixels, lens scatter, dropouts — with the
// region and paint mask placed by a marker pose that is off by its σ, or wrong altogether.
// The per-band sweeps are in test_tof_sweep (label slow); these are the quick checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/unit/tof/indep_sweep.h"
#include "vision/tof/deck_plane.h"
#include "vision/tof/deck_tracker.h"

namespace deckhand::tof {
namespace {

using test::PlaneCase;

// The generator and the project's renderer, written apart, agree on the bare deck's distance
// along a pixel's ray (camera model, mount, extrinsic, poses): what the sweeps compare against
// is the same truth.
TEST(IndependentDepth, AgreesWithTheProjectRendererOnTheBareDeck) {
  const indep::IndepCamera cam = indep::indep_load_camera(test::pmd_path());
  const indep::IndepDepthGenerator gen(cam);
  const render::DepthRenderer renderer(test::pmd());
  test::SweepRng rng{5};
  int compared = 0;
  for (int i = 0; i < 20; ++i) {
    const indep::IndepBodyPose b =
        test::aim_at_marker(cam, rng.uniform(0.3, 2.6), deg_to_rad(rng.uniform(-15, 15)),
                            deg_to_rad(rng.uniform(-15, 15)), deg_to_rad(rng.uniform(-180, 180)),
                            rng.uniform(40, 125), rng.uniform(30, 90));
    render::DepthRenderRequest req;
    req.target_from_body = test::to_pose(b);
    req.scene.deck_half_size_m = 1.0;
    for (const auto& [u, v] : {std::pair{82, 59}, std::pair{10, 10}, std::pair{150, 100}}) {
      const double r = renderer.deck_depth_m(req, u, v);
      if (r > 0) {
        EXPECT_NEAR(gen.deck_radial_m(b, u, v), r, 1e-9)
            << "pose " << i << " pixel " << u << "," << v;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 50);
}

// Paint 1 cm long moves the tilt by less than the noise: the same frames (same noise) with and
// without the paint's range error, the mask placed by a marker pose off by its σ (the paint is
// masked: nothing moves) and by five times its σ (the paint leaks past the mask's margin: the
// robust weights keep it out).
TEST(IndependentDepth, PaintMovesTheTiltLessThanTheNoise) {
  const indep::IndepCamera cam = indep::indep_load_camera(test::pmd_path());
  const indep::IndepDepthGenerator gen(cam);
  for (const double error_scale : {1.0, 5.0}) {
    test::PlaneRig rig;
    test::SweepRng rng{31};
    double d2[2] = {0, 0}, e2[2] = {0, 0};
    int n = 0;
    for (int i = 0; i < 24; ++i) {
      const test::SweepPose sp = test::sweep_pose(cam, rng, 0.3 + 1.9 * i / 23.0, 0.2);
      const Pose marker = test::perturbed(sp.truth, test::MarkerError{}, error_scale, rng);
      const std::uint64_t seed = rng.next();
      indep::IndepScene bare, painted;
      bare.paint_offset_m = 0.0;
      const PlaneCase a = rig.measure(gen.render(sp.body, bare, seed), sp.truth, marker);
      const PlaneCase c = rig.measure(gen.render(sp.body, painted, seed), sp.truth, marker);
      if (!a.ok || !c.ok) {
        continue;
      }
      ++n;
      const double dr = c.err_roll_rad - a.err_roll_rad, dp = c.err_pitch_rad - a.err_pitch_rad;
      d2[0] += dr * dr;
      d2[1] += dp * dp;
      e2[0] += a.err_roll_rad * a.err_roll_rad;
      e2[1] += a.err_pitch_rad * a.err_pitch_rad;
      EXPECT_LT(std::abs(dr), 3.0 * a.sigma_roll_rad) << "height " << -sp.truth.p.z();
      EXPECT_LT(std::abs(dp), 3.0 * a.sigma_pitch_rad) << "height " << -sp.truth.p.z();
    }
    ASSERT_GE(n, 20);
    std::printf(
        "marker pose off by %.0f sigma: the paint moved roll/pitch by %.3f/%.3f deg RMS; noise "
        "alone %.3f/%.3f deg RMSE\n",
        error_scale, rad_to_deg(std::sqrt(d2[0] / n)), rad_to_deg(std::sqrt(d2[1] / n)),
        rad_to_deg(std::sqrt(e2[0] / n)), rad_to_deg(std::sqrt(e2[1] / n)));
    EXPECT_LT(d2[0], e2[0]);
    EXPECT_LT(d2[1], e2[1]);
  }
}

// The mask in the wrong place altogether (the marker pose of another frame: a jump, a wrong
// H): the paint is in the fit and the mask hides bare deck. Low down the paint is as large as
// the view; the robust weights and the consistency checks must leave no plane far off.
TEST(IndependentDepth, AMaskInTheWrongPlaceGivesNoPlaneFarOff) {
  const indep::IndepCamera cam = indep::indep_load_camera(test::pmd_path());
  const indep::IndepDepthGenerator gen(cam);
  test::PlaneRig rig;
  test::SweepRng rng{47};
  int ok = 0, refused = 0;
  double worst = 0.0;
  Pose previous = test::sweep_pose(cam, rng, 0.5).truth;
  for (int i = 0; i < 24; ++i) {
    const test::SweepPose sp = test::sweep_pose(cam, rng, rng.uniform(0.25, 1.2));
    const PlaneCase c = rig.measure(gen.render(sp.body, {}, rng.next()), sp.truth, previous);
    previous = sp.truth;
    if (!c.ok) {
      ++refused;
      continue;
    }
    ++ok;
    worst = std::max(worst, c.tilt_err_deg());
  }
  std::printf("wrong mask: %d planes (worst tilt error %.2f deg), %d refused\n", ok, worst,
              refused);
  EXPECT_LT(worst, 1.5);
  EXPECT_GT(ok, 8);
}

}  // namespace
}  // namespace deckhand::tof
