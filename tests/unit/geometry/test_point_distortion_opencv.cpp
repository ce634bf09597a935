// OpenCV as the independent reference (host only): our double, float and fixed-point point
// maps against cv::projectPoints / cv::undistortPoints over the whole image of both reference
// cameras, and our calibration reader against files cv::FileStorage writes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "geometry/camera_file.h"
#include "geometry/opencv_calibration.h"
#include "geometry/point_distortion.h"

namespace deckhand {
namespace {

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2e", v);
  return b;
}

CameraModel load(const char* name) {
  return load_camera_file(std::string(DECKHAND_SOURCE_DIR "/config/cameras/") + name + ".toml")
      .model;
}

cv::Mat K_of(const CameraModel& m) {
  const auto& k = m.intrinsics();
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}
cv::Mat D_of(const CameraModel& m) {
  const auto& d = m.distortion();
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

TEST(PointDistortionVsOpenCv, OverTheWholeImage) {
  using Fixed = FixedPointDistortion;
  for (const char* name : {"cam-moire", "cam-pelican"}) {
    const CameraModel m = load(name);
    const PointDistortion<double> pd(m);
    const PointDistortion<float> pf(m);
    const auto pq = Fixed::create(m);
    ASSERT_TRUE(pq);
    std::vector<cv::Point2d> px;
    for (double v = -0.5; v <= m.height() - 0.5; v += 2.5) {
      for (double u = -0.5; u <= m.width() - 0.5; u += 2.5) {
        px.emplace_back(u, v);
      }
    }
    // OpenCV's undistortion, iterated to convergence where its fixed-point scheme converges.
    std::vector<cv::Point2d> und;
    cv::undistortPoints(
        px, und, K_of(m), D_of(m), cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-15));
    // OpenCV's own forward model checks where its undistortion landed.
    std::vector<cv::Point3d> rays;
    for (const auto& p : und) {
      rays.emplace_back(p.x, p.y, 1.0);
    }
    std::vector<cv::Point2d> back;
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K_of(m), D_of(m), back);

    double worst[3] = {0, 0, 0}, worst_fwd[3] = {0, 0, 0};
    int opencv_converged = 0;
    std::vector<cv::Point3d> ours_rays;
    for (std::size_t i = 0; i < px.size(); ++i) {
      const auto d = pd.undistort({px[i].x, px[i].y});
      const auto f = pf.undistort({static_cast<float>(px[i].x), static_cast<float>(px[i].y)});
      Point2<std::int32_t> q;
      ASSERT_TRUE(d && f && pq->undistort({Fixed::pixel_q(px[i].x), Fixed::pixel_q(px[i].y)}, q))
          << name << " " << px[i];
      const double ours[3][2] = {{d->x, d->y},
                                 {double(f->x), double(f->y)},
                                 {Fixed::norm_from_q(q.x), Fixed::norm_from_q(q.y)}};
      const bool cv_ok = cv::norm(back[i] - px[i]) < 1e-6;
      opencv_converged += cv_ok;
      for (int a = 0; a < 3; ++a) {
        if (cv_ok) {
          worst[a] = std::max(worst[a], std::hypot((ours[a][0] - und[i].x) * m.intrinsics().fx,
                                                   (ours[a][1] - und[i].y) * m.intrinsics().fy));
        }
      }
      ours_rays.emplace_back(d->x, d->y, 1.0);
      // Forward: OpenCV's projection of our undistorted ray against ours, for all three.
      Point2<std::int32_t> qp;
      ASSERT_TRUE(pq->distort({Fixed::norm_q(d->x), Fixed::norm_q(d->y)}, qp));
      const Point2<double> dd = pd.distort({d->x, d->y});
      const Point2<float> fd = pf.distort({static_cast<float>(d->x), static_cast<float>(d->y)});
      const double fwd[3][2] = {{dd.x, dd.y},
                                {double(fd.x), double(fd.y)},
                                {Fixed::pixel_from_q(qp.x), Fixed::pixel_from_q(qp.y)}};
      for (int a = 0; a < 3; ++a) {
        worst_fwd[a] = std::max(worst_fwd[a], std::hypot(fwd[a][0] - px[i].x, fwd[a][1] - px[i].y));
      }
    }
    std::vector<cv::Point2d> ours_back;
    cv::projectPoints(ours_rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K_of(m), D_of(m),
                      ours_back);
    double worst_cv_of_ours = 0;
    for (std::size_t i = 0; i < px.size(); ++i) {
      worst_cv_of_ours = std::max(worst_cv_of_ours, cv::norm(ours_back[i] - px[i]));
    }
    // Everywhere: OpenCV's projectPoints maps our undistorted points back onto the pixel.
    EXPECT_LT(worst_cv_of_ours, 1e-6) << name;
    // Where OpenCV's undistortPoints converges, all three arithmetics agree with it.
    EXPECT_GT(opencv_converged, static_cast<int>(px.size() * 9 / 10)) << name;
    const char* kind[3] = {"double", "float", "fixed"};
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(worst[a], 1e-3) << name << " " << kind[a] << " vs undistortPoints";
      EXPECT_LT(worst_fwd[a], 1e-3) << name << " " << kind[a] << " vs projectPoints";
      RecordProperty(std::string(name) + "_" + kind[a] + "_vs_undistortPoints_px", sci(worst[a]));
      RecordProperty(std::string(name) + "_" + kind[a] + "_vs_projectPoints_px", sci(worst_fwd[a]));
    }
    RecordProperty(std::string(name) + "_opencv_undistort_converged",
                   std::to_string(opencv_converged) + "/" + std::to_string(px.size()));
  }
}

TEST(OpenCvCalibrationVsFileStorage, ReadsWhatOpenCvWrites) {
  const std::filesystem::path dir =
      std::filesystem::path(DECKHAND_BINARY_DIR) / "test-output" / "opencv_calibration";
  std::filesystem::create_directories(dir);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    for (const char* ext : {".yml", ".xml", ".yaml"}) {
      const std::string path = (dir / ("cal" + std::to_string(trial) + ext)).string();
      const double fx = 500 + 400 * U(rng), fy = fx * (1 + 0.01 * U(rng));
      const cv::Mat K =
          (cv::Mat_<double>(3, 3) << fx, 0, 320 + 20 * U(rng), 0, fy, 240 + 20 * U(rng), 0, 0, 1);
      cv::Mat D = (cv::Mat_<double>(1, 5) << 0.5 * U(rng), 0.2 * U(rng), 0.01 * U(rng),
                   0.01 * U(rng), 0.05 * U(rng));
      if (trial % 2) {
        D = D.t();  // column vector, as calibrateCamera returns
      }
      {
        cv::FileStorage fs(path, cv::FileStorage::WRITE);
        fs << "calibration_time"
           << "now";
        fs << "image_width" << 640 + trial << "image_height" << 480;
        fs << "flags" << 0 << "camera_matrix" << K << "distortion_coefficients" << D;
        fs << "avg_reprojection_error" << 0.3;
        fs << "extrinsic_parameters" << cv::Mat(4, 6, CV_64F, cv::Scalar(0.5));
        fs << "image_points" << cv::Mat(3, 2, CV_32FC2, cv::Scalar(1, 2));
        fs << "grid"
           << "{"
           << "rows" << 6 << "cols" << 9 << "}";
        fs << "points"
           << "[" << 1 << 2 << 3 << "]";
      }
      const OpenCvCalibration c = load_opencv_calibration(path);
      EXPECT_EQ(c.width, 640 + trial);
      EXPECT_EQ(c.height, 480);
      EXPECT_EQ(c.intrinsics.fx, K.at<double>(0, 0)) << path;
      EXPECT_EQ(c.intrinsics.fy, K.at<double>(1, 1));
      EXPECT_EQ(c.intrinsics.cx, K.at<double>(0, 2));
      EXPECT_EQ(c.intrinsics.cy, K.at<double>(1, 2));
      const cv::Mat d = D.reshape(1, 1);
      EXPECT_EQ(c.distortion.k1, d.at<double>(0));
      EXPECT_EQ(c.distortion.k2, d.at<double>(1));
      EXPECT_EQ(c.distortion.p1, d.at<double>(2));
      EXPECT_EQ(c.distortion.p2, d.at<double>(3));
      EXPECT_EQ(c.distortion.k3, d.at<double>(4));
    }
  }
}

}  // namespace
}  // namespace deckhand
