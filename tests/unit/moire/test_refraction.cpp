// The refraction model against an independent ray trace with angles (Snell's law written as
// n_air·sin θ_air = n·sin θ_acrylic), its gradient against finite differences, the inverse
// round trip, and eq. 10 in both directions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "targets/target_file.h"
#include "vision/moire/det_math.h"
#include "vision/moire/refraction.h"
#include "vision/moire/unwrap.h"

namespace deckhand::moire {
namespace {

// Ray trace: horizontal offset between the crossings of z = 0 and z = d.
Vec2 traced_offset(const Vec3& v, double n, double d) {
  const double horiz = std::hypot(v.x(), v.y());
  if (horiz == 0) {
    return Vec2::Zero();
  }
  const double theta_air = std::atan2(horiz, v.z());
  const double theta_in = std::asin(std::sin(theta_air) / n);
  const double r = d * std::tan(theta_in);
  return Vec2(v.x(), v.y()) * (r / horiz);
}

TEST(Refraction, ExactModelMatchesRayTrace) {
  GratingOptics o;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 10000; ++i) {
    const Vec3 v(u(rng), u(rng), 1.0);
    EXPECT_LT((o.offset(v * 0.37) - traced_offset(v, 1.49, 0.012)).norm(), 1e-15);
  }
}

TEST(Refraction, SmallAngleIsTheLimitAndChirpsAFewPercentOffAxis) {
  GratingOptics exact, small;
  small.model = RefractionModel::kSmallAngle;
  const Vec3 near(1e-4, -2e-4, 1.0);
  EXPECT_NEAR(exact.offset(near).x() / small.offset(near).x(), 1.0, 1e-7);
  // 0.1 m off-nadir at 0.3 m altitude: the fringe runs ~3 % slow (issue item 5).
  const Vec3 off(0.1 / 0.3, 0, 1.0);
  const double ratio = exact.offset(off).x() / small.offset(off).x();
  EXPECT_GT(ratio, 0.95);
  EXPECT_LT(ratio, 0.98);
}

TEST(Refraction, JacobianMatchesFiniteDifferences) {
  for (RefractionModel m : {RefractionModel::kExact, RefractionModel::kSmallAngle}) {
    GratingOptics o;
    o.model = m;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 200; ++i) {
      const Vec3 v(u(rng), u(rng), 0.5 + 0.5 * (u(rng) + 1));
      const Eigen::Matrix<double, 2, 3> J = o.offset_jacobian(v);
      for (int c = 0; c < 3; ++c) {
        Vec3 dv = Vec3::Zero();
        dv[c] = 1e-6;
        const Vec2 fd = (o.offset(v + dv) - o.offset(v - dv)) / 2e-6;
        EXPECT_NEAR(J(0, c), fd.x(), 1e-8);
        EXPECT_NEAR(J(1, c), fd.y(), 1e-8);
      }
    }
  }
}

TEST(Refraction, SlopeFromOffsetInverts) {
  GratingOptics o;
  for (double ax = -1.2; ax <= 1.2; ax += 0.1) {
    for (double ay = -1.2; ay <= 1.2; ay += 0.1) {
      Vec2 slope;
      ASSERT_TRUE(o.slope_from_offset(o.offset(Vec3(ax, ay, 1.0)), &slope));
      EXPECT_NEAR(slope.x(), ax, 1e-12);
      EXPECT_NEAR(slope.y(), ay, 1e-12);
    }
  }
  Vec2 s;
  EXPECT_FALSE(o.slope_from_offset(Vec2(0.012, 0.0), &s));  // beyond grazing incidence
}

TEST(Refraction, WindowPhaseFollowsSpecConvention) {
  const TargetFile f = load_target_file(DECKHAND_SOURCE_DIR "/config/targets/mt1.toml");
  const auto& mt = std::get<MoireTarget>(f.target);
  WindowOptics fx = window_optics(mt, *mt.window("FX"), RefractionModel::kExact);
  // Straight down: rulings aligned, brightest fringe, phase 0.
  EXPECT_DOUBLE_EQ(fx.phase(Vec3(0, 0, 1)), 0.0);
  // A ray leaning +x shifts its bottom crossing by +Δ: one λ of shift is one turn.
  const Vec3 v(0.3, 0.0, 1.0);
  const double delta = fx.optics.offset(v).x();
  EXPECT_NEAR(fx.phase(v), 2 * kDetPi * delta / 0.001, 1e-12);
  fx.misalignment_m = delta;  // a bottom ruling shifted by the same amount realigns that ray
  EXPECT_NEAR(fx.phase(v), 0.0, 1e-12);
  EXPECT_NEAR(fx.offset_from_phase(fx.phase(Vec3(0.1, 0.2, 1))),
              fx.optics.offset(Vec3(0.1, 0.2, 1)).x(), 1e-15);
}

TEST(Eq10, PositionAndPhaseAreInverse) {
  const TargetFile f = load_target_file(DECKHAND_SOURCE_DIR "/config/targets/mt1.toml");
  const auto& mt = std::get<MoireTarget>(f.target);
  for (RefractionModel m : {RefractionModel::kExact, RefractionModel::kSmallAngle}) {
    const WindowOptics fy = window_optics(mt, *mt.window("FY"), m);
    for (double h : {0.3, 0.6, 0.9}) {
      for (double pos = -0.2; pos <= 0.2; pos += 0.01) {
        const double phi = eq10_phase(fy, -0.065, pos, 0.2, h);
        EXPECT_NEAR(eq10_position(fy, -0.065, phi, 0.2, h), pos, 1e-12);
      }
    }
  }
  // Small angle is the paper's eq. 10 literally: x = s0 - hkλ(φ + ψ)/(2πd) in our signs.
  const WindowOptics fx = window_optics(mt, *mt.window("FX"), RefractionModel::kSmallAngle);
  const double phi = 7.3, h = 0.5;
  EXPECT_NEAR(eq10_position(fx, -0.1, phi, 0.0, h),
              -0.1 - h * 1.49 * 0.001 * phi / (2 * kDetPi * 0.012), 1e-15);
}

}  // namespace
}  // namespace deckhand::moire
