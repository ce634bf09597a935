#pragma once
// A rendered H-1 flight with the range camera beside the main one, for the replay and daemon
// tests of the depth path: `deckhand render --depth-camera` in-process (render::RenderJob), so
// DIR/NAME (cam-pelican frames), DIR/NAME.depth (PMD-class 165 × 120 counts) and their
// .ts.csv / .truth.csv share poses and times. Rendered once per directory.
#include <cmath>
#include <filesystem>
#include <string>

#include "render/render_job.h"

namespace deckhand::tof::test {

inline const std::string kPelican =
    std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/cam-pelican.toml";
inline const std::string kH1 = std::string(DECKHAND_SOURCE_DIR) + "/config/targets/h1.toml";
inline const std::string kPmd =
    std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/tof-pmd-165x120.toml";

// `frames` frames at 30 fps from `from_m` to `to_m` above the deck (linear), rolling and
// pitching gently (≤ 4°) relative to it. hover: from = to, level, so a simulated hover IMU
// agrees with it.
inline std::string deck_dump(const std::string& dir, const std::string& name, int frames,
                             double from_m, double to_m, bool level = false) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const std::string path = dir + "/" + name;
  if (fs::exists(path) && fs::exists(path + ".depth") && fs::exists(path + ".depth.ts.csv")) {
    return path;
  }
  render::RenderJob job;
  job.camera = load_camera_file(kPelican);
  job.target = load_target_file(kH1);
  job.depth_camera = load_depth_camera_file(kPmd);
  job.depth_scene.invalid_fraction = 0.01;
  job.depth_scene.fixed_pattern_sigma_m = 0.002;
  job.depth_scene.paint_range_bias_m = 0.005;
  job.out_path = path;
  for (int i = 0; i < frames; ++i) {
    render::TrajectorySample s;
    const double f = frames > 1 ? static_cast<double>(i) / (frames - 1) : 0.0;
    s.frame = static_cast<std::uint64_t>(i);
    s.t_ns = 2'000'000'000LL + 33'333'333LL * i;
    s.x_m = level ? 0.02 : 0.03 * std::sin(0.2 * i);
    s.y_m = level ? -0.01 : 0.02 * std::cos(0.15 * i);
    s.z_m = -(from_m + (to_m - from_m) * f);
    s.roll_deg = level ? 0.0 : 4.0 * std::sin(0.25 * i);
    s.pitch_deg = level ? 0.0 : -3.0 * std::cos(0.2 * i);
    s.yaw_deg = 30.0;
    job.trajectory.samples.push_back(s);
  }
  job.trajectory.source = "deck_dump";
  (void)render::run_render_job(job);
  return path;
}

}  // namespace deckhand::tof::test
