// Light identification and planar pose on projected points (no images): ground truth across the
// envelope, the 4-light cases, and clutter.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "geometry/camera_file.h"
#include "targets/target_file.h"
#include "vision/moire/det_linalg.h"
#include "vision/moire/light_identify.h"
#include "vision/moire/planar_pose.h"

namespace deckhand::moire {
namespace {

struct Fixture {
  CameraModel cam = load_camera_file(DECKHAND_SOURCE_DIR "/config/cameras/cam-moire.toml").model;
  MoireTarget mt = std::get<MoireTarget>(
      load_target_file(DECKHAND_SOURCE_DIR "/config/targets/mt1.toml").target);
};

// A random body pose in the SPEC envelope with all lights in view, as a camera pose.
bool random_pose(std::mt19937_64& rng, const Fixture& f, double max_tilt_deg, CameraPoseCT* out,
                 std::array<Vec2, 5>* pixels) {
  std::uniform_real_distribution<double> uh(0.30, 0.90), ut(-max_tilt_deg, max_tilt_deg),
      uy(-180, 180), ul(-0.15, 0.15);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double h = uh(rng);
    EulerZyx e{deg_to_rad(ut(rng)), deg_to_rad(ut(rng)), deg_to_rad(uy(rng))};
    Pose T_B{rotation_from_euler(e), Vec3(ul(rng) * h, ul(rng) * h, -h)};
    const Pose T_C = compose(T_B, CameraMount::spec_default().body_from_camera);
    const Pose C_T = invert(T_C);
    bool all = true;
    for (int i = 0; i < 5; ++i) {
      const Vec2 L = f.mt.lights[static_cast<std::size_t>(i)].position_m;
      const auto px = f.cam.project(mulv(C_T.R, Vec3(L.x(), L.y(), 0)) + C_T.p);
      if (!px || !f.cam.in_image(*px, 8.0)) {
        all = false;
        break;
      }
      (*pixels)[static_cast<std::size_t>(i)] = *px;
    }
    if (all) {
      out->R_CT = C_T.R;
      out->t_CT = C_T.p;
      return true;
    }
  }
  return false;
}

TEST(PlanarPose, RecoversExactPoseAcrossTheEnvelope) {
  Fixture f;
  std::mt19937_64 rng(7);
  for (int i = 0; i < 500; ++i) {
    CameraPoseCT truth;
    std::array<Vec2, 5> px;
    ASSERT_TRUE(random_pose(rng, f, 30, &truth, &px));
    PlanarPoints pts;
    for (int k = 0; k < 5; ++k) {
      pts.add(f.mt.lights[static_cast<std::size_t>(k)].position_m,
              *f.cam.undistort_pixel(px[static_cast<std::size_t>(k)]));
    }
    const PnpResult r = solve_planar_pnp(pts);
    ASSERT_TRUE(r.ok);
    EXPECT_LT((r.pose.camera_in_target() - truth.camera_in_target()).norm(), 1e-9);
    EXPECT_LT((r.pose.R_CT - truth.R_CT).norm(), 1e-9);
  }
}

TEST(PlanarPose, FourPointsWithTheABCLineStartFromTheLevelPose) {
  Fixture f;
  int ambiguous = 0;
  std::mt19937_64 rng(17);
  for (int i = 0; i < 300; ++i) {
    CameraPoseCT truth;
    std::array<Vec2, 5> px;
    ASSERT_TRUE(random_pose(rng, f, 30, &truth, &px));
    PlanarPoints pts;
    const int skip = 3 + i % 2;  // D or E missing: A, B, C collinear, no homography
    for (int k = 0; k < 5; ++k) {
      if (k != skip) {
        pts.add(f.mt.lights[static_cast<std::size_t>(k)].position_m,
                *f.cam.undistort_pixel(px[static_cast<std::size_t>(k)]));
      }
    }
    const PnpResult r = solve_planar_pnp(pts);
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.init, PnpInit::kLevel);
    const bool best_right = (r.pose.camera_in_target() - truth.camera_in_target()).norm() < 1e-9;
    const bool alt_right =
        r.ambiguous && (r.alternative.camera_in_target() - truth.camera_in_target()).norm() < 1e-9;
    // Either the fit is unique and right, or both fits are offered (the estimator decides with
    // the fringes or continuity).
    EXPECT_TRUE(best_right || alt_right)
        << i << " amb " << r.ambiguous << " rms " << r.rms_residual_n << " err "
        << (r.pose.camera_in_target() - truth.camera_in_target()).norm() << " alt "
        << (r.alternative.camera_in_target() - truth.camera_in_target()).norm();
    ambiguous += r.ambiguous ? 1 : 0;
  }
  std::printf("four lights with a line: %d of 300 views ambiguous\n", ambiguous);
}

TEST(PlanarPose, LevelPoseIsExactForALevelCamera) {
  Fixture f;
  CameraPoseCT truth;
  const double yaw = 0.7, h = 0.55;
  truth.R_CT << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
  const Vec3 c(0.03, -0.02, -h);
  truth.t_CT = -mulv(truth.R_CT, c);
  PlanarPoints pts;
  for (int k = 0; k < 5; ++k) {
    const Vec2 L = f.mt.lights[static_cast<std::size_t>(k)].position_m;
    const Vec3 p = mulv(truth.R_CT, Vec3(L.x(), L.y(), 0)) + truth.t_CT;
    pts.add(L, Vec2(p.x() / p.z(), p.y() / p.z()));
  }
  CameraPoseCT got;
  ASSERT_TRUE(level_pose_from_points(pts, &got));
  EXPECT_LT((got.camera_in_target() - c).norm(), 1e-12);
  EXPECT_LT((got.R_CT - truth.R_CT).norm(), 1e-12);
}

TEST(PlanarPose, PaperAltitudeIsCloseOnlyWhenNearlyLevel) {
  Fixture f;
  std::mt19937_64 rng(8);
  for (double tilt : {5.0, 30.0}) {
    double worst = 0;
    for (int i = 0; i < 300; ++i) {
      CameraPoseCT truth;
      std::array<Vec2, 5> px;
      ASSERT_TRUE(random_pose(rng, f, tilt, &truth, &px));
      PlanarPoints pts;
      for (int k = 0; k < 5; ++k) {
        pts.add(f.mt.lights[static_cast<std::size_t>(k)].position_m,
                *f.cam.undistort_pixel(px[static_cast<std::size_t>(k)]));
      }
      const std::array<int, 8> edges{1, 2, 2, 3, 4, 3, 4, 1};
      const double h = altitude_similar_triangles(pts, edges, 4);
      const double truth_h = -truth.camera_in_target().z();
      worst = std::max(worst, std::abs(h / truth_h - 1.0));
    }
    // Eq. 1 assumes parallel planes: a few percent when level, much worse at 30°.
    if (tilt == 5.0) {
      EXPECT_LT(worst, 0.04);
    } else {
      EXPECT_GT(worst, 0.04);
    }
  }
}

TEST(Identify, LabelsShuffledLightsWithClutter) {
  Fixture f;
  std::mt19937_64 rng(9);
  for (int i = 0; i < 500; ++i) {
    CameraPoseCT truth;
    std::array<Vec2, 5> px;
    ASSERT_TRUE(random_pose(rng, f, 30, &truth, &px));
    std::vector<LightBlob> blobs;
    for (int k = 0; k < 5; ++k) {
      LightBlob b;
      b.centroid_px =
          px[static_cast<std::size_t>(k)] + Vec2(0.7 * ((k * 7) % 3 - 1), 0.5 * ((k * 5) % 3 - 1));
      b.weight = 100 + k;
      blobs.push_back(b);
    }
    if (i % 3 == 0) {  // a red reflection somewhere else
      LightBlob b;
      b.centroid_px = Vec2(40 + (i % 560), 30 + (i * 13) % 420);
      b.weight = 50;
      blobs.push_back(b);
    }
    std::shuffle(blobs.begin(), blobs.end(), rng);
    IdentifiedLights out;
    ASSERT_TRUE(identify_lights(blobs, f.cam, light_layout(f.mt), nullptr, {}, &out)) << i;
    for (int k = 0; k < 5; ++k) {
      EXPECT_LT((out.pixel[static_cast<std::size_t>(k)] - px[static_cast<std::size_t>(k)]).norm(),
                1.5)
          << "case " << i << " light "
          << "ABCDE"[k] << " rms " << out.fit_rms_n * 600 << " px " << px[0].transpose() << " | "
          << px[1].transpose() << " | " << px[2].transpose() << " | " << px[3].transpose() << " | "
          << px[4].transpose() << " clutter " << blobs.size();
    }
  }
}

TEST(Identify, FourLightsFromTheLineOrFromHistory) {
  Fixture f;
  std::mt19937_64 rng(10);
  int from_line = 0;
  for (int i = 0; i < 300; ++i) {
    CameraPoseCT truth;
    std::array<Vec2, 5> px;
    ASSERT_TRUE(random_pose(rng, f, 30, &truth, &px));
    const int missing = i % 5;
    std::vector<LightBlob> blobs;
    for (int k = 0; k < 5; ++k) {
      if (k != missing) {
        LightBlob b;
        b.centroid_px = px[static_cast<std::size_t>(k)];
        b.weight = 100;
        blobs.push_back(b);
      }
    }
    IdentifiedLights out;
    // Without history only a complete A-B-C line can label four lights.
    const bool line_complete = missing == 3 || missing == 4;
    const bool ok = identify_lights(blobs, f.cam, light_layout(f.mt), nullptr, {}, &out);
    EXPECT_EQ(ok, line_complete) << "missing "
                                 << "ABCDE"[missing];
    if (ok) {
      ++from_line;
      EXPECT_FALSE(out.present[static_cast<std::size_t>(missing)]);
      for (int k = 0; k < 5; ++k) {
        if (k != missing) {
          EXPECT_LT(
              (out.pixel[static_cast<std::size_t>(k)] - px[static_cast<std::size_t>(k)]).norm(),
              1e-9);
        }
      }
    }
    // With last frame's labels (moved a few pixels) any light may go missing.
    IdentifiedLights prev;
    for (int k = 0; k < 5; ++k) {
      prev.pixel[static_cast<std::size_t>(k)] = px[static_cast<std::size_t>(k)] + Vec2(6, -4);
      prev.present[static_cast<std::size_t>(k)] = true;
    }
    prev.count = 5;
    // The gate is the motion bound (history_prior.h): 7 px of motion needs no more than 12, and
    // a gate that also reaches a neighbour's last position (A is 5 cm from B) makes the labels
    // uncertain, so they are refused rather than guessed.
    IdentifySettings gated;
    gated.gate_px = 12.0;
    ASSERT_TRUE(identify_lights(blobs, f.cam, light_layout(f.mt), &prev, gated, &out));
    EXPECT_TRUE(out.from_history || line_complete);
    for (int k = 0; k < 5; ++k) {
      if (k != missing) {
        EXPECT_LT((out.pixel[static_cast<std::size_t>(k)] - px[static_cast<std::size_t>(k)]).norm(),
                  1e-9);
      }
    }
  }
  EXPECT_GT(from_line, 0);
}

TEST(Identify, RejectsTheMirrorImage) {
  Fixture f;
  std::mt19937_64 rng(12);
  CameraPoseCT truth;
  std::array<Vec2, 5> px;
  ASSERT_TRUE(random_pose(rng, f, 5, &truth, &px));
  std::vector<LightBlob> blobs;
  for (const Vec2& p : px) {
    LightBlob b;
    b.centroid_px = Vec2(639 - p.x(), p.y());  // left-right mirror
    b.weight = 1;
    blobs.push_back(b);
  }
  IdentifiedLights out;
  EXPECT_FALSE(identify_lights(blobs, f.cam, light_layout(f.mt), nullptr, {}, &out));
}

TEST(PlanarPose, FixedAxisRefinementKeepsTheAxis) {
  Fixture f;
  std::mt19937_64 rng(13);
  CameraPoseCT truth;
  std::array<Vec2, 5> px;
  ASSERT_TRUE(random_pose(rng, f, 20, &truth, &px));
  PlanarPoints pts;
  for (int k = 0; k < 5; ++k) {
    pts.add(f.mt.lights[static_cast<std::size_t>(k)].position_m,
            *f.cam.undistort_pixel(px[static_cast<std::size_t>(k)]));
  }
  // Start with the right optical axis, the wrong yaw and position.
  CameraPoseCT start = truth;
  const Mat3 R_TC = mul3(truth.R_TC(), rotation_exp(Vec3(0, 0, 0.05)));
  start.R_CT = transpose3(R_TC);
  start.t_CT = -mulv(start.R_CT, truth.camera_in_target() + Vec3(0.01, -0.02, 0.015));
  const PnpResult r = refine_with_fixed_axis(pts, start);
  ASSERT_TRUE(r.ok);
  EXPECT_LT((r.pose.camera_in_target() - truth.camera_in_target()).norm(), 1e-9);
  EXPECT_LT((r.pose.R_CT - truth.R_CT).norm(), 1e-9);
}

}  // namespace
}  // namespace deckhand::moire
