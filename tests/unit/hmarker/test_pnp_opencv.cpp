// Our planar PnP against OpenCV's solvePnP (SOLVEPNP_IPPE, then the iterative LM refinement) as
// an independent reference, on H-1 vertices seen from cam-pelican poses with pixel noise.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "targets/target_file.h"
#include "vision/hmarker/planar_pnp.h"

namespace deckhand::hmarker {
namespace {

Mat3 to_eigen(const cv::Mat& m) {
  Mat3 R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      R(r, c) = m.at<double>(r, c);
    }
  }
  return R;
}

TEST(PnpVsOpenCv, SameSolutionAsSolvePnpIppeOnNoisyVertices) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const double f = 1000.0;
  int compared = 0;
  for (int k = 0; k < 200; ++k) {
    const EulerZyx e{deg_to_rad(15) * u(rng), deg_to_rad(15) * u(rng), kPi * u(rng)};
    Pose T_C;
    T_C.R = rotation_from_euler(e);
    T_C.p = T_C.R * Vec3(0.15 * u(rng), 0.15 * u(rng), -(1.8 + 0.8 * u(rng)));
    const Pose C_T = T_C.inverse();
    std::normal_distribution<double> n(0, 0.25 / f);  // 0.25 px
    std::vector<Vec2> model, image;
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const Vec2& v : HMarkerTarget{}.vertices()) {
      const Vec3 X = C_T.apply(Vec3(v.x(), v.y(), 0));
      const Vec2 p(X.x() / X.z() + n(rng), X.y() / X.z() + n(rng));
      model.push_back(v);
      image.push_back(p);
      obj.emplace_back(v.x(), v.y(), 0.0);
      img.emplace_back(p.x(), p.y());
    }
    const PnpResult ours = solve_planar_pnp(model, image);
    ASSERT_TRUE(ours.ok);
    cv::Mat rvec, tvec;
    ASSERT_TRUE(cv::solvePnP(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, false,
                             cv::SOLVEPNP_IPPE));
    // OpenCV's IPPE returns the better of its two solutions; polish it with its own LM so both
    // sit at the minimum of the reprojection error.
    cv::solvePnPRefineLM(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec);
    cv::Mat Rcv;
    cv::Rodrigues(rvec, Rcv);
    const Mat3 R = to_eigen(Rcv);
    const Vec3 t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    // Both minimise the same error, so OpenCV's answer is one of our two refined minima: our
    // choice, or our alternative when OpenCV kept the worse branch.
    const double d_best = Eigen::AngleAxisd(R.transpose() * ours.pose.R_CT).angle();
    const double d_alt = Eigen::AngleAxisd(R.transpose() * ours.alternative.R_CT).angle();
    if (d_best <= d_alt) {
      EXPECT_LT(d_best, 3e-5) << k;  // OpenCV's LM stops at FLT_EPSILON
      EXPECT_LT((t - ours.pose.t_CT).norm(), 3e-5) << k;
      ++compared;
    } else {
      EXPECT_LT(d_alt, 3e-5) << k;
      EXPECT_LT((t - ours.alternative.t_CT).norm(), 3e-5) << k;
    }
    PlanarPose cvp;
    cvp.R_CT = R;
    cvp.t_CT = t;
    EXPECT_LE(ours.pose.rms, reprojection_rms(cvp, model, image) * (1 + 1e-6)) << k;
  }
  EXPECT_GT(compared, 80);
}

TEST(PnpVsOpenCv, BothIppeSolutionsMatchOpenCvsPair) {
  // solvePnPGeneric(IPPE) returns both solutions; ours (before refinement) must be the same two.
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 50; ++k) {
    const EulerZyx e{deg_to_rad(10) * u(rng), deg_to_rad(10) * u(rng), kPi * u(rng)};
    Pose T_C;
    T_C.R = rotation_from_euler(e);
    T_C.p = T_C.R * Vec3(0.1 * u(rng), 0.1 * u(rng), -2.0);
    const Pose C_T = T_C.inverse();
    std::normal_distribution<double> n(0, 0.3 / 1000);
    std::vector<Vec2> model, image;
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const Vec2& v : HMarkerTarget{}.vertices()) {
      const Vec3 X = C_T.apply(Vec3(v.x(), v.y(), 0));
      const Vec2 p(X.x() / X.z() + n(rng), X.y() / X.z() + n(rng));
      model.push_back(v);
      image.push_back(p);
      obj.emplace_back(v.x(), v.y(), 0.0);
      img.emplace_back(p.x(), p.y());
    }
    std::vector<cv::Mat> rvecs, tvecs;
    const int nsol = cv::solvePnPGeneric(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvecs,
                                         tvecs, false, cv::SOLVEPNP_IPPE);
    ASSERT_EQ(nsol, 2);
    const auto H = homography_dlt(model, image);
    ASSERT_TRUE(H);
    const auto ours = ippe_from_homography(*H, model, image);
    ASSERT_TRUE(ours);
    for (int s = 0; s < 2; ++s) {
      cv::Mat Rcv;
      cv::Rodrigues(rvecs[static_cast<std::size_t>(s)], Rcv);
      const Mat3 R = to_eigen(Rcv);
      const double d1 = Eigen::AngleAxisd(R.transpose() * ours->first.R_CT).angle();
      const double d2 = Eigen::AngleAxisd(R.transpose() * ours->second.R_CT).angle();
      // OpenCV estimates its homography differently (and IPPE is first-order), so the pairs
      // agree to the noise level, not to machine precision.
      EXPECT_LT(std::min(d1, d2), deg_to_rad(0.5)) << k << " solution " << s;
    }
  }
}

}  // namespace
}  // namespace deckhand::hmarker
