#pragma once
// Rendering a trajectory to files (what `deckhand render` runs): the raw frame dump of SPEC §5
// plus FILE.ts.csv (frame,t_ns) and FILE.truth.csv (the pose and the projected features).
//
// Trajectory CSV: header `frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg` (further columns
// are ignored), one row per frame: the body pose in T at mid-exposure (SPEC §1), frame and t_ns
// strictly increasing. Blank lines and lines starting with '#' are skipped. Errors name the
// file, line and column.
//
// Reentrant (free functions on value types).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "render/depth_renderer.h"
#include "render/renderer.h"

namespace deckhand::render {

struct TrajectorySample {
  std::uint64_t frame = 0;
  std::int64_t t_ns = 0;
  double x_m = 0, y_m = 0, z_m = 0;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  Pose target_from_body() const;
};

struct Trajectory {
  std::vector<TrajectorySample> samples;
  std::string source;
};

// Throws ConfigError("FILE:LINE: ...") on any malformed row; nothing is returned partially.
Trajectory parse_trajectory_csv(std::string_view text, const std::string& source);
Trajectory load_trajectory_csv(const std::string& path);

// The pose at time t (ns) by constant-velocity interpolation between the neighbouring samples
// (extrapolating past the ends from the nearest pair). Needs at least two samples.
Pose trajectory_pose_at(const Trajectory& trajectory, std::int64_t t_ns);

struct RenderJob {
  CameraFile camera;
  TargetFile target;
  Trajectory trajectory;
  RenderRequest base;        // scene and sensor options; pose and seed are set per frame
  bool motion_blur = false;  // integrate the pose over the camera's exposure_s
  std::string out_path;      // the dump; sidecars are out_path + ".ts.csv" / ".truth.csv"
  // Also a depth dump of the same poses and times (H-1 decks only): out_path + ".depth" and
  // out_path + ".depth.ts.csv", the deck and its paint seen by this time-of-flight camera
  // (docs/tof.md). The depth camera sits at its extrinsic in the main camera (base.mount).
  std::optional<DepthCamera> depth_camera;
  DepthSceneOptions depth_scene;  // its marker is set from the target
};

struct RenderJobSummary {
  std::size_t frames = 0;
  std::uint64_t bytes = 0;
  std::uint32_t saturated_values = 0;
};

// Renders every trajectory sample in order (and its depth frame when depth_camera is set). Each
// output is written to a temporary file and renamed into place at the end, so a failure (or a bad
// input found late) never leaves a truncated dump over a good one. Per-frame seed: a mix of
// base.seed and the frame number. Throws std::runtime_error on I/O errors. `progress` (optional) is
// called after each frame.
RenderJobSummary run_render_job(const RenderJob& job,
                                const std::function<void(std::size_t done)>& progress = {});

// The header of FILE.truth.csv for a target (documented in docs/render.md).
std::string truth_csv_header(const TargetFile& target);

}  // namespace deckhand::render
