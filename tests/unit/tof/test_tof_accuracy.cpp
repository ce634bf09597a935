// Accuracy of the deck plane over the range camera's working range (issue 11): 0.1 to 2 m above
// the deck, the body rolled and pitched up to ±15° at any yaw, flying pixels at the deck's edge,
// 1 % dropouts, and the region of interest projected from a marker pose that is itself off by
// ~1 cm and ~1° (what the H estimator gives); with 2 mm fixed-pattern offsets and the white
// paint of the H and ring returning 1 cm off the deck. Lin et al. report 3.33° pitch and 6.78° roll
// RMSE for their range camera; the goal here is under 1° each (docs/accuracy.md has the table).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "render/depth_renderer.h"
#include "render/random.h"
#include "tests/unit/tof/tof_scenes.h"
#include "vision/tof/deck_plane.h"

namespace deckhand::tof {
namespace {

struct Errors {
  double roll2 = 0, pitch2 = 0, height2 = 0, max_tilt_deg = 0;
  int n = 0, failed = 0;
  void add(double roll_deg, double pitch_deg, double height_m) {
    roll2 += roll_deg * roll_deg;
    pitch2 += pitch_deg * pitch_deg;
    height2 += height_m * height_m;
    max_tilt_deg = std::max({max_tilt_deg, std::abs(roll_deg), std::abs(pitch_deg)});
    ++n;
  }
  double roll() const { return std::sqrt(roll2 / n); }
  double pitch() const { return std::sqrt(pitch2 / n); }
  double height() const { return std::sqrt(height2 / n); }
};

TEST(TofAccuracy, WorkingRange) {
  const DepthCamera cam = test::pmd();
  const HMarkerTarget h1 = test::h1();
  const CameraMount mount = CameraMount::spec_default();
  const render::DepthRenderer renderer(cam);
  DeckPlaneFitter fit(cam, mount);
  render::Xoshiro256 rng(2026);
  render::GaussianSampler gauss(77);
  std::vector<std::uint16_t> frame(165 * 120);
  Errors all;
  int refused = 0;  // from 0.2 m
  std::printf(
      "height_m  poses  roll_rmse_deg  pitch_rmse_deg  height_rmse_mm  max_err_deg"
      "  | paint kept: roll_rmse_deg  pitch_rmse_deg  height_rmse_mm\n");
  for (const double height : {0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0}) {
    Errors bin, kept;
    for (int i = 0; i < 12; ++i) {
      const double roll = rng.uniform(-15, 15), pitch = rng.uniform(-15, 15);
      const Pose body =
          test::body_over_deck(rng.uniform(-0.1, 0.1) * height, rng.uniform(-0.1, 0.1) * height,
                               height, roll, pitch, rng.uniform(-180, 180));
      render::DepthRenderRequest req;
      req.target_from_body = body;
      req.seed = rng.next();
      req.scene.invalid_fraction = 0.01;
      req.scene.fixed_pattern_sigma_m = 0.002;
      req.scene.marker = h1;
      req.scene.paint_range_bias_m = 0.01;
      req.scene.scene_seed = rng.next();
      (void)renderer.render_into(req, frame);
      // The marker pose the region comes from: off by ~1 cm and ~1°.
      Pose marker = body;
      marker.p += 0.01 * Vec3(gauss.next(), gauss.next(), gauss.next());
      marker.R = marker.R * rotation_from_euler({deg_to_rad(gauss.next()), deg_to_rad(gauss.next()),
                                                 deg_to_rad(gauss.next())});
      const auto roi = roi_from_marker(cam, mount, marker, h1, 1.0, -2.0);
      ASSERT_TRUE(roi);
      // The paint left out (asserted), and kept in as Lin et al. do (reported).
      const PaintMask paint = paint_mask(cam, mount, marker, h1, 0.02);
      const DeckPlane p = fit.fit(frame, *roi, &paint);
      const DeckPlane q = fit.fit(frame, *roi);
      if (q.ok()) {
        kept.add(rad_to_deg(q.roll_rad) - roll, rad_to_deg(q.pitch_rad) - pitch,
                 q.height_m - height);
      }
      if (!p.ok()) {
        ++bin.failed;
        continue;
      }
      bin.add(rad_to_deg(p.roll_rad) - roll, rad_to_deg(p.pitch_rad) - pitch, p.height_m - height);
      if (height > 0.15) {
        all.add(rad_to_deg(p.roll_rad) - roll, rad_to_deg(p.pitch_rad) - pitch,
                p.height_m - height);
      }
    }
    std::printf("%8.2f  %5d  %13.3f  %14.3f  %14.2f  %11.3f  |  %24.3f  %14.3f  %14.2f\n", height,
                bin.n, bin.roll(), bin.pitch(), 1e3 * bin.height(), bin.max_tilt_deg, kept.roll(),
                kept.pitch(), 1e3 * kept.height());
    if (height < 0.15) {
      // At 0.1 m the view is 7 × 5 cm and the masked paint (2 cm margins) covers most of it:
      // what is left is refused more often than not (short of the goal; docs/tof.md). A fit that
      // passes must still be within the goal, the rest must be refused, not wrong.
      std::printf("          %d of 12 refused (too little bare deck in view)\n", bin.failed);
      if (bin.n > 0) {
        EXPECT_LT(bin.max_tilt_deg, 3.0);
      }
      continue;
    }
    // A refusal is safe (the filter coasts on the IMU and the marker); a wrong plane is not. The
    // refusal checks sit at thresholds, and the poses come from libm's sin/cos, which differ in
    // the last bits between architectures. From 1.5 m the 0.25° limit on the tilt's σ (issue 18:
    // no plane a degree off) refuses the noisier fits.
    refused += bin.failed;
    EXPECT_LE(bin.failed, height < 1.4 ? 2 : 5) << "height " << height;
    EXPECT_LT(bin.roll(), 1.0) << "height " << height;
    EXPECT_LT(bin.pitch(), 1.0) << "height " << height;
    EXPECT_LT(bin.height(), 0.01) << "height " << height;
  }
  EXPECT_LE(refused, 10) << "more than 12 % of the poses from 0.2 to 2 m refused";
  std::printf("0.2-2 m   %5d  %13.3f  %14.3f  %14.2f  %11.3f\n", all.n, all.roll(), all.pitch(),
              1e3 * all.height(), all.max_tilt_deg);
}

}  // namespace
}  // namespace deckhand::tof
