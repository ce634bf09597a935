#pragma once
// Shared helpers for the renderer tests: reference files, frame decoding, image sampling.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/camera_file.h"
#include "render/pose_math.h"
#include "render/renderer.h"
#include "targets/target_file.h"

namespace deckhand::render::test {

inline CameraFile reference_camera(const std::string& name) {
  return load_camera_file(std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/" + name + ".toml");
}
inline TargetFile reference_target(const std::string& name) {
  return load_target_file(std::string(DECKHAND_SOURCE_DIR) + "/config/targets/" + name + ".toml");
}

// A camera for measurements: the reference intrinsics, RGB24 (or GREY), linear output so DN is
// proportional to radiance.
inline CameraFile measuring_camera(const std::string& name, PixelFormat format) {
  CameraFile c = reference_camera(name);
  c.model.set_pixel_format(format);
  c.sensor.gamma = 1.0;
  return c;
}

// One channel of a frame as doubles, with bilinear sampling.
struct Plane {
  int width = 0, height = 0;
  std::vector<double> v;
  double at(int x, int y) const { return v[static_cast<std::size_t>(y) * width + x]; }
  double bilinear(double x, double y) const {
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    if (x0 < 0 || y0 < 0 || x0 + 1 >= width || y0 + 1 >= height) {
      return std::nan("");
    }
    const double tx = x - x0, ty = y - y0;
    return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x0 + 1, y0)) +
           ty * ((1 - tx) * at(x0, y0 + 1) + tx * at(x0 + 1, y0 + 1));
  }
};

// channel 0..2 of RGB24, or the only channel of GREY (channel ignored).
inline Plane plane_of(const std::vector<std::uint8_t>& frame, int width, int height,
                      PixelFormat format, int channel) {
  Plane p;
  p.width = width;
  p.height = height;
  p.v.resize(static_cast<std::size_t>(width) * height);
  for (std::size_t i = 0; i < p.v.size(); ++i) {
    p.v[i] =
        format == PixelFormat::kGrey ? frame[i] : frame[3 * i + static_cast<std::size_t>(channel)];
  }
  return p;
}

inline std::uint64_t fnv1a(const std::vector<std::uint8_t>& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint8_t b : bytes) {
    h = (h ^ b) * 1099511628211ull;
  }
  return h;
}

inline Pose level_pose(double x, double y, double altitude_m, double yaw_deg = 0) {
  return pose_from_xyz_rpy_deg(x, y, -altitude_m, 0, 0, yaw_deg);
}

}  // namespace deckhand::render::test
