#pragma once
// `deckhand replay --depth DEPTH`: the range camera beside the main camera (docs/tof.md). A depth
// dump (16-bit little-endian counts, back to back, as `v4l2-ctl --stream-to` writes Y16/Z16; the
// project's extension of SPEC §5) with its own DEPTH.ts.csv, replayed in capture-time order with
// the main dump: each depth frame takes its region and paint mask from the newest marker pose
// measured before it (DeckTracker), and its plane goes to DECK.csv, one row per depth frame:
//
//   frame,t_ns,status,roi,range_m,height_m,roll_deg,pitch_deg,sigma_height_m,sigma_roll_deg,
//   sigma_pitch_deg,valid_points,inliers,rms_m
//
// status: ok | too-few-points | no-consensus | bad-frame; roi: marker | window. Numbers are empty
// unless status is ok. A fault in the depth dump or its .ts.csv stops the depth stream at the
// first frame it affects (reported, every row before it kept); the main poses go on.
// Thread-bound to the replay thread.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/atomic_output.h"
#include "geometry/pose.h"
#include "replay/input_error.h"
#include "replay/raw_dump.h"
#include "replay/sidecars.h"
#include "replay/truth.h"
#include "targets/target_file.h"
#include "vision/tof/deck_tracker.h"

namespace deckhand::replay {

struct DeckReplaySummary {
  std::string depth_path, out_path;
  int width = 0, height = 0;
  std::string format;
  std::uint64_t frames_in_dump = 0;
  std::uint64_t frames_processed = 0;
  std::uint64_t planes_ok = 0;
  std::uint64_t roi_from_marker = 0;
  bool timestamps_from_file = false;
  // Against the main dump's truth (the body relative to the deck), over the ok planes.
  std::uint64_t compared = 0;
  double rmse_height_m = 0, rmse_roll_deg = 0, rmse_pitch_deg = 0;
  std::optional<InputError> error;
};

class DeckReplay {
 public:
  // Throws std::runtime_error when `out_path` cannot be created. `fps` times the frames when
  // there is no DEPTH.ts.csv.
  DeckReplay(const std::string& depth_path, const DepthCamera& camera, const CameraMount& mount,
             std::optional<HMarkerTarget> marker, const std::string& out_path, double fps);
  ~DeckReplay();
  DeckReplay(const DeckReplay&) = delete;
  DeckReplay& operator=(const DeckReplay&) = delete;

  // Every depth frame captured before `t_ns` (all of them: INT64_MAX).
  void run_until(std::int64_t t_ns);
  // The marker pose (and its covariance, which widens the paint mask) for the depth frames after
  // it.
  void marker_pose(const Pose& target_from_body, std::int64_t t_ns,
                   const Eigen::Matrix<double, 6, 6>& covariance);
  // Ground truth of the main dump (matched by frame number), optional.
  void set_truth(const TruthFile* truth) noexcept { truth_ = truth; }
  // Flushes the CSV; throws std::runtime_error on a write error.
  DeckReplaySummary finish();

 private:
  std::int64_t frame_time(std::uint64_t i) const;
  void process(std::uint64_t i);
  void compare(std::uint64_t frame, const tof::DeckPlane& p);

  DeckReplaySummary sum_;
  RawDumpReader dump_;
  std::optional<TimestampFile> ts_;
  double fps_;
  std::uint64_t limit_ = 0;
  std::uint64_t next_ = 0;
  tof::DeckTracker tracker_;
  std::vector<std::uint8_t> buffer_;
  std::unique_ptr<AtomicOutputFile> out_file_;
  std::FILE* out_ = nullptr;  // out_file_'s
  std::string line_;
  bool write_ok_ = true;
  const TruthFile* truth_ = nullptr;
  std::size_t truth_cursor_ = 0;
  double sq_[3] = {0, 0, 0};
};

}  // namespace deckhand::replay
