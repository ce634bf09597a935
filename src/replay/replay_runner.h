#pragma once
// `deckhand replay` without the command line: a raw dump and its sidecars in, the pose CSV out
// (SPEC §5–§7), plus a summary (frames, detection rate, per-stage time).
//
// Policy on bad input (docs/replay.md): camera, target and config files must be valid before
// anything runs (ConfigError, file:line:key). Faults in the dump or the sidecars stop the
// replay at the first frame they affect; every frame before it is processed and written, then
// the run reports the fault in one line and fails. Thread-bound to the calling thread.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "replay/deck_replay.h"
#include "replay/input_error.h"
#include "replay/truth.h"
#include "vision/integrity_counts.h"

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
  // Ground truth to compare with: --truth, else DUMP.truth.csv when it exists; "" = none.
  std::optional<std::string> truth_path;
  // --allow-partial: a dump cut off mid-frame replays its whole frames (the tail is reported in
  // the summary, not as an error); a .ts.csv with one row for that cut frame is accepted too.
  bool allow_partial = false;
  // --loop N: the dump N times, frame numbers and times continued (soak runs). A fault in the
  // dump or a sidecar stops after the first pass, as without --loop.
  std::uint64_t loops = 1;
  // --depth DEPTH --depth-camera TOF.toml [--deck-out DECK.csv]: the range camera's dump,
  // replayed beside the main one (replay/deck_replay.h); DECK.csv defaults to OUT with ".csv"
  // replaced by ".deck.csv". Not with --loop.
  std::optional<std::string> depth_path;
  std::string depth_camera_path;
  std::string deck_out_path;
  // Called after every frame (the caller throttles what it draws); may be empty.
  std::function<void(std::uint64_t frames_done, std::uint64_t frames_total)> progress;
  // Polled between frames (a SIGTERM seen by the command): true stops the replay there; the
  // frames before it are written and the output renamed into place (summary: interrupted).
  std::function<bool()> stop_requested;
};

// Per-stage time over the run, from a fixed-size LatencyHistogram (so memory stays flat over a
// soak): mean and max exact, p99 the upper edge of its bin (1 µs below 100 µs, ≤ 9 % above).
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
  IntegrityCounts integrity;             // cross-check and history flags, counted by flag
  std::uint64_t loops_done = 0;          // complete passes over the dump
  std::uint64_t ignored_tail_bytes = 0;  // --allow-partial: the cut-off frame's bytes
  bool timestamps_from_file = false;
  double fps_used = 0;
  std::size_t imu_samples = 0;
  double imu_rate_hz = 0;
  std::vector<StageStats> stages;  // plus a final "total"
  std::string truth_path;          // "" when no truth was compared
  std::optional<TruthComparison::Figures> truth;
  std::optional<InputError> truth_error;  // a bad truth file: reported, the poses still stand
  std::optional<DeckReplaySummary> deck;  // with --depth
  std::optional<InputError> error;        // set: exit non-zero with error->text()
  bool interrupted = false;               // stop_requested() ended the run early
  // The pose CSV exists with a row per processed frame. False when the run stopped before
  // creating it (no readable frame: the dump is missing, empty or smaller than one frame).
  bool output_written = false;
};

// Throws ConfigError for bad camera/target/config files and for a dump that is not a whole
// number of frames when the .ts.csv does not confirm a cut-off last frame,
// std::invalid_argument for options that do not go together, and std::runtime_error when the
// output cannot be written. The pose CSV is written to OUT.partial and renamed onto OUT at the
// end, also after a fault in the input (the rows before it) or an interruption.
ReplaySummary run_replay(const ReplayOptions& options);

// The default --deck-out for an --out path.
std::string default_deck_out(const std::string& out_path);

// The human summary printed after the run.
std::string format_summary(const ReplaySummary& s, const std::string& out_path);

}  // namespace deckhand::replay
