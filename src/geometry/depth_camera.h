#pragma once
// A time-of-flight depth camera (issue 11): 16-bit depth frames, its own intrinsics and the
// pose of its optical frame D in the main camera's frame C.
//
// Depth files are camera files (SPEC §7 layout: name, size, [intrinsics], [distortion]) with
// pixel_format "Z16" or "Y16" and two more tables:
//   [depth]      scale_m (metres per count), kind = "z" (distance along the optical axis, as
//                V4L2 Z16 modules report) or "radial" (along the ray, as PMD sensors report),
//                min_range_m / max_range_m (valid band; 0 counts are always invalid),
//                noise_sigma0_m, noise_sigma_quad_per_m (1σ along the ray: σ0 + k·d²).
//   [extrinsic]  rotation_rpy_deg = [roll, pitch, yaw] (R_CD, ZYX as SPEC §1) and
//                translation_m = [x, y, z] (p_CD), both optional (identity / zero).
// Value type; reentrant.
#include <cstdint>
#include <string>

#include "config/toml_reader.h"
#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace deckhand {

enum class DepthKind : std::uint8_t {
  kZ,       // value = z of the point in D
  kRadial,  // value = |point| in D
};

// Frame layout: little-endian 16-bit counts, row-major, width × height, no padding. V4L2's
// Z16 and Y16 are both this layout; the names only differ in what the counts mean, which the
// [depth] table states.
enum class DepthFormat : std::uint8_t { kZ16, kY16 };

struct DepthCamera {
  CameraModel model;  // size, intrinsics, distortion (its pixel_format is unused: see format)
  DepthFormat format = DepthFormat::kZ16;
  DepthKind kind = DepthKind::kZ;
  double scale_m = 0.001;
  double min_range_m = 0.05;
  double max_range_m = 5.0;
  double noise_sigma0_m = 0.002;
  double noise_sigma_quad_per_m = 0.003;
  Pose main_from_depth;  // R_CD, p_CD
  std::string source;

  // 1σ of one depth sample at distance d along its ray.
  double noise_sigma_m(double d_m) const noexcept {
    return noise_sigma0_m + noise_sigma_quad_per_m * d_m * d_m;
  }
  // The V4L2 capture format of this camera's frames.
  PixelFormat pixel_format() const noexcept {
    return format == DepthFormat::kZ16 ? PixelFormat::kZ16 : PixelFormat::kY16;
  }
  std::size_t frame_bytes() const noexcept {
    return static_cast<std::size_t>(model.width()) * static_cast<std::size_t>(model.height()) * 2;
  }
};

// Errors (ConfigError) name the file, line and key.
DepthCamera load_depth_camera_file(const std::string& path);
DepthCamera read_depth_camera_file(TableReader& root);

}  // namespace deckhand
