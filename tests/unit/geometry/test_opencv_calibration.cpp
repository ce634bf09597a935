// Importing OpenCV calibration files with our own parser: files written by OpenCV
// (data/pelican-opencv.{yml,xml}, made with python3-opencv's cv2.FileStorage, with the extra
// entries the calibration sample writes), and the errors for what deckhand cannot use.
#include <gtest/gtest.h>

#include "config/toml_reader.h"
#include "geometry/opencv_calibration.h"

namespace deckhand {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_opencv_calibration(text, "c.yml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(OpenCvCalibration, ReadsFilesWrittenByOpenCv) {
  for (const char* f : {"pelican-opencv.yml", "pelican-opencv.xml"}) {
    const OpenCvCalibration c =
        load_opencv_calibration(std::string(DECKHAND_SOURCE_DIR "/tests/unit/geometry/data/") + f);
    EXPECT_EQ(c.width, 752) << f;
    EXPECT_EQ(c.height, 480);
    // OpenCV writes %.16e: the numbers come back exactly.
    EXPECT_EQ(c.intrinsics.fx, 988.4475);
    EXPECT_EQ(c.intrinsics.fy, 1002.34475);
    EXPECT_EQ(c.intrinsics.cx, 299.34709);
    EXPECT_EQ(c.intrinsics.cy, 215.66086);
    EXPECT_EQ(c.distortion.k1, -0.57281);
    EXPECT_EQ(c.distortion.k2, 0.25384);
    EXPECT_EQ(c.distortion.p1, 0.01285);
    EXPECT_EQ(c.distortion.p2, 0.00845);
    EXPECT_EQ(c.distortion.k3, 0.0);
  }
}

const std::string kK =
    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
    "   data: [ 600., 0., 319.5, 0.,\n       600., 239.5, 0., 0., 1. ]\n";

TEST(OpenCvCalibration, YamlVariants) {
  const OpenCvCalibration c = parse_opencv_calibration(
      "%YAML:1.0\n---\n# comment\nimage_width: 640\nimage_height: 480\n"
      "nested:\n   a: 1\n   b: [ 1, 2,\n      3 ]\nflowmap: { x: 1, y: [2, 3] }\n" +
          kK +
          "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n"
          "   data: [ -0.25, 0.08, 5.0e-04, -3.0e-04 ]\n",
      "c.yml");
  EXPECT_EQ(c.intrinsics.cx, 319.5);
  EXPECT_EQ(c.distortion.p2, -3.0e-4);
  EXPECT_EQ(c.distortion.k3, 0.0);
  EXPECT_EQ(c.distortion_raw.size(), 4u);
}

TEST(OpenCvCalibration, ErrorsNameTheLine) {
  const std::string size = "image_width: 640\nimage_height: 480\n";
  EXPECT_EQ(error_of(size + "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                            "   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"),
            "c.yml: camera_matrix missing (OpenCV calibration files carry camera_matrix, "
            "distortion_coefficients, image_width and image_height)");
  EXPECT_EQ(error_of(size + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                            "   data: [ 600., 0., 319.5, 0.,\n       6x0., 239.5, 0., 0., 1. ]\n"),
            "c.yml:8: camera_matrix data: '6x0.' is not a finite number");
  EXPECT_EQ(error_of(size +
                     "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                     "   data: [ 600., 1.5, 319.5, 0.,\n       600., 239.5, 0., 0., 1. ]\n" +
                     "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                     "   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"),
            "c.yml:7: camera_matrix has skew 1.500000; SPEC §2's pinhole model has none");
  const std::string rational =
      error_of(size + kK +
               "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 8\n   dt: d\n"
               "   data: [ -0.2, 0.1, 0., 0., 0.,\n      0.01, 0., 0. ]\n");
  EXPECT_NE(rational.find("c.yml:14: distortion coefficient 5 (rational k4..k6) is non-zero"),
            std::string::npos)
      << rational;
  EXPECT_EQ(error_of(size + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                            "   data: [ 600., 0., 319.5 ]\n"),
            "c.yml:3: camera_matrix: 3x3 matrix has 3 data values");
  EXPECT_EQ(error_of("image_width: 640\n  oops\n"),
            "c.yml:2: unexpected indentation (not inside an entry)");
}

TEST(OpenCvCalibration, XmlErrors) {
  EXPECT_EQ(error_of("<?xml version=\"1.0\"?>\n<storage>\n</storage>\n"),
            "c.yml:2: expected <opencv_storage>, found <storage>");
  EXPECT_EQ(error_of("<?xml version=\"1.0\"?>\n<opencv_storage>\n<image_width>640\n"),
            "c.yml:2: <opencv_storage> is never closed");
  EXPECT_EQ(error_of("<opencv_storage>\n<image_width>six</image_width>\n"
                     "<image_height>480</image_height></opencv_storage>"),
            "c.yml:2: image_width: 'six' is not a finite number");
}

}  // namespace
}  // namespace deckhand
