#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "estimation/chi_square.h"
#include "estimation/det_math.h"

namespace deckhand::est {
namespace {

TEST(ChiSquare, QuantilesMatchTables) {
  // Reference values from standard chi-square tables.
  EXPECT_NEAR(chi_square_quantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.95, 3), 7.814728, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.99, 2), 9.210340, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.999, 3), 16.266236, 1e-5);
  // Wilson–Hilferty, accurate to < 0.01 at 450 dof.
  EXPECT_NEAR(chi_square_quantile(0.025, 450), 393.13, 0.05);
  EXPECT_NEAR(chi_square_quantile(0.975, 450), 510.66, 0.05);
  EXPECT_NEAR(chi_square_cdf(chi_square_quantile(0.3, 7.5), 7.5), 0.3, 1e-10);
}

TEST(DetMath, ProductsMatchEigen) {
  Mat<5, 4> a = Mat<5, 4>::Random();
  Mat<4, 3> b = Mat<4, 3>::Random();
  EXPECT_LT((mul<5, 4, 3>(a, b) - a * b).cwiseAbs().maxCoeff(), 1e-14);
  Mat<3, 4> bt = b.transpose();
  EXPECT_LT((mul_bt<5, 4, 3>(a, bt) - a * b).cwiseAbs().maxCoeff(), 1e-14);
  a(1, 2) = 0.0;
  a(3, 0) = 0.0;
  EXPECT_LT((mul_sparse_a<5, 4, 3>(a, b) - a * b).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(DetMath, InvertSpdMatchesEigenAndRefusesIndefinite) {
  Mat<4, 4> m = Mat<4, 4>::Random();
  const Mat<4, 4> s = m * m.transpose() + Mat<4, 4>::Identity();
  Mat<4, 4> inv;
  ASSERT_TRUE(invert_spd<4>(s, inv));
  EXPECT_LT((inv * s - Mat<4, 4>::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  Mat<2, 2> bad;
  bad << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  Mat<2, 2> out;
  EXPECT_FALSE(invert_spd<2>(bad, out));
  bad(0, 0) = NAN;
  EXPECT_FALSE(invert_spd<2>(bad, out));
}

TEST(DetMath, QuaternionMatchesRotationAndRoundTrips) {
  const EulerZyx e{0.3, -0.2, 2.9};
  const Mat3 R = rotation_from_euler(e);
  const Quat q = Quat::from_rotation(R);
  EXPECT_LT((q.rotation() - R).cwiseAbs().maxCoeff(), 1e-14);
  const Vec3 v(0.4, -1.1, 0.7);
  const Quat qv = Quat::from_rotation_vector(v);
  EXPECT_LT((qv.rotation_vector() - v).cwiseAbs().maxCoeff(), 1e-14);
  const Eigen::AngleAxisd aa(v.norm(), v.normalized());
  EXPECT_LT((qv.rotation() - aa.toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-14);
  // Small-angle series agrees with the closed form at the switch-over.
  const Vec3 tiny(1e-4, -2e-5, 3e-5);
  const Eigen::AngleAxisd ta(tiny.norm(), tiny.normalized());
  EXPECT_LT(
      (Quat::from_rotation_vector(tiny).rotation() - ta.toRotationMatrix()).cwiseAbs().maxCoeff(),
      1e-15);
  // Composition matches matrix products.
  EXPECT_LT(((q * qv).rotation() - R * qv.rotation()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(DetMath, EulerJacobianMatchesFiniteDifferences) {
  const Mat3 R = rotation_from_euler({0.25, -0.35, 2.0});
  const Mat3 j = euler_jacobian_body(R);
  const double h = 1e-7;
  for (int c = 0; c < 3; ++c) {
    Vec3 d = Vec3::Zero();
    d(c) = h;
    const EulerZyx plus = euler_from_rotation(R * Quat::from_rotation_vector(d).rotation());
    const EulerZyx minus = euler_from_rotation(R * Quat::from_rotation_vector(-d).rotation());
    EXPECT_NEAR(j(0, c), (plus.roll_rad - minus.roll_rad) / (2 * h), 1e-6);
    EXPECT_NEAR(j(1, c), (plus.pitch_rad - minus.pitch_rad) / (2 * h), 1e-6);
    EXPECT_NEAR(j(2, c), (plus.yaw_rad - minus.yaw_rad) / (2 * h), 1e-6);
  }
}

}  // namespace
}  // namespace deckhand::est
