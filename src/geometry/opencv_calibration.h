#pragma once
// Reading OpenCV's calibration output (cv::FileStorage YAML or XML, as calibrateCamera's sample
// and most tools write it: camera_matrix, distortion_coefficients, image_width, image_height)
// without OpenCV, so the static deckhand binary can import it (`deckhand camera import`).
//
// Only the subset FileStorage writes is understood: a top-level map of scalars, strings,
// !!opencv-matrix / type_id="opencv-matrix" blocks, and other entries (sequences, nested maps,
// nd-matrices), which are skipped. Errors name the file and line (ConfigError).
//
// Reentrant (free functions on value types).
#include <string>
#include <string_view>
#include <vector>

#include "geometry/camera_model.h"

namespace deckhand {

struct OpenCvCalibration {
  int width = 0, height = 0;
  Intrinsics intrinsics;
  Distortion distortion;
  std::vector<double> distortion_raw;  // as written (4, 5, 8, 12 or 14 coefficients)
  std::string source;
};

// Detects the syntax (XML when the text starts with '<' after blanks, YAML otherwise).
OpenCvCalibration parse_opencv_calibration(std::string_view text, const std::string& source);
OpenCvCalibration load_opencv_calibration(const std::string& path);

}  // namespace deckhand
