#pragma once
// `deckhand replay` without the command line: a raw dump and its sidecars in, the pose CSV out
// (SPEC §5–§7), plus a summary (frames, detection rate, per-stage time).
//
// Policy on bad input (docs/replay.md): camera, target and config files must be valid before
// anything runs (ConfigError, file:line:key). Faults in the dump or the sidecars stop the
// replay at the first frame they affect; every frame before it is processed and written, then
// the run reports the fault in one line and fails. Thread-bound to the calling thread.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "replay/input_error.h"

namespace deckhand::replay {

struct ReplayOptions {
  std::string dump_path;
  std::string camera_path;
  std::string target_path;
  std::string out_path;
  std::optional<std::pair<int, int>> size;  // --size WxH
  std::optional<PixelFormat> pixel_format;  // --pixel-format
  std::optional<double> fps;                // --fps (period when there is no .ts.csv)
  std::optional<std::string> config_path;   // --config
  bool timing_columns = false;              // --timings (breaks byte-identity)
};

struct StageStats {
  std::string name;
  double mean_us = 0;
  double p99_us = 0;
  double max_us = 0;
};

struct ReplaySummary {
  std::string estimator;
  int width = 0, height = 0;
  PixelFormat format = PixelFormat::kGrey;
  std::uint64_t frames_in_dump = 0;
  std::uint64_t frames_processed = 0;
  std::uint64_t frames_ok = 0;
  bool timestamps_from_file = false;
  double fps_used = 0;
  std::size_t imu_samples = 0;
  double imu_rate_hz = 0;
  std::vector<StageStats> stages;   // plus a final "total"
  std::optional<InputError> error;  // set: exit non-zero with error->text()
};

// Throws ConfigError for bad camera/target/config files and std::runtime_error when the output
// cannot be written.
ReplaySummary run_replay(const ReplayOptions& options);

// The human summary printed after the run.
std::string format_summary(const ReplaySummary& s, const std::string& out_path);

}  // namespace deckhand::replay
