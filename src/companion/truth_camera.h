#pragma once
// The camera of a simulated flight whose truth comes from the autopilot's simulator (SITL's
// SIM_STATE): a pipeline FrameSource that renders each frame from the newest truth, at a frame
// rate in the autopilot's (simulated) time, with motion blur over the camera's exposure and the
// renderer's sensor noise, stamped with the truth's arrival time — what `deckhand sitl` feeds
// the daemon's vision thread. The renderer sits behind TruthRenderer so a faster camera path
// can replace the project's renderer without touching the source.
//
// Faults for the SITL scenarios (docs/faults.md): the target covered for a while (black
// frames, like a covered lens in the simulator) and frames whose capture stamp is late.
// Triggered once, in the descent, when the true height above the target first falls below the
// fault's height.
//
// Thread model: constructed on the control thread; next() is thread-bound to dh-capture. It
// reads the link's truth mailbox (its one reader). No allocation in next().
#include <cstdint>
#include <memory>
#include <span>

#include "companion/autopilot_link.h"
#include "companion/geodetic.h"
#include "companion/sighting_log.h"
#include "core/frame_pool.h"
#include "geometry/camera_file.h"
#include "pipeline/stages.h"
#include "targets/target_file.h"

namespace deckhand::companion {

class TruthRenderer {
 public:
  virtual ~TruthRenderer() = default;
  // One frame of the target seen from the body at `mid` (mid-exposure), blurred to `end`;
  // `seed` draws the frame's noise.
  virtual void render(const Pose& mid, const Pose& end, std::uint64_t seed, int supersample,
                      std::span<std::uint8_t> out) = 0;
  virtual std::size_t frame_bytes() const noexcept = 0;
};

// The project's renderer (src/render), with the camera's sensor noise and motion blur.
std::unique_ptr<TruthRenderer> make_project_renderer(const CameraFile& camera,
                                                     const TargetFile& target,
                                                     const CameraMount& mount);

struct TruthCameraSettings {
  double fps = 10.0;          // in the autopilot's time
  double exposure_s = 0.005;  // motion blur (the camera file's exposure)
  // Rays per pixel per axis. 1 by default: a quarter of the renderer's default cost, so the
  // frames keep up with the autopilot's clock on a loaded machine (MT-1's rulings are integrated
  // over each sub-pixel's footprint, so they do not alias at 1).
  int supersample = 1;
  TargetPlacement target;
  std::uint64_t seed = 1;
  // Faults (height < 0: off). Covered: frames black for cover_s of autopilot time.
  double cover_below_m = -1.0;
  double cover_s = 2.0;
  // Late stamps: late_frames frames stamped late_s (local time) before their truth.
  double late_below_m = -1.0;
  int late_frames = 5;
  double late_s = 0.8;
};

struct TruthCameraStats {
  std::uint64_t frames = 0;
  std::uint64_t covered = 0;
  std::uint64_t late = 0;
  std::uint64_t pool_exhausted = 0;
  double cover_started_height_m = -1.0;
};

class TruthFrameSource final : public pipeline::FrameSource {
 public:
  TruthFrameSource(AutopilotLink& link, std::unique_ptr<TruthRenderer> renderer,
                   const CameraFile& camera, const TruthCameraSettings& settings);
  TruthFrameSource(const TruthFrameSource&) = delete;
  TruthFrameSource& operator=(const TruthFrameSource&) = delete;

  pipeline::SourcePoll next(FrameRef& out, int timeout_ms) noexcept override;
  const char* name() const noexcept override { return "sitl-truth"; }
  std::size_t frames_held() const noexcept override { return pool_.held_count(); }

  // Read after the pipeline stopped (or racy-but-harmless for progress lines).
  const TruthCameraStats& stats() const noexcept { return stats_; }
  // The origin (home: the first truth, on the ground) once known.
  bool has_origin() const noexcept { return have_origin_; }
  const GeoOrigin& origin() const noexcept { return origin_; }
  // Diagnostics (`deckhand sitl --diag-out`): record the truth of each frame in `log` (lent,
  // written on dh-capture; read after the pipeline stopped). Call before the pipeline starts.
  void set_truth_log(FrameTruthLog* log) noexcept { truth_log_ = log; }

 private:
  AutopilotLink& link_;
  std::unique_ptr<TruthRenderer> renderer_;
  TruthCameraSettings s_;
  int width_, height_;
  PixelFormat format_;
  FramePool pool_;
  std::uint64_t seen_ = 0;
  std::int64_t next_due_remote_ = 0;
  std::uint64_t sequence_ = 0;
  bool have_origin_ = false;
  GeoOrigin origin_;
  std::int64_t cover_until_remote_ = -1;  // -1: not started
  bool cover_done_ = false;
  int late_left_ = -1;  // -1: not started
  TruthCameraStats stats_;
  FrameTruthLog* truth_log_ = nullptr;
};

}  // namespace deckhand::companion
