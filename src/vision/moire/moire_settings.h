#pragma once
// Estimator settings: the [moire] table of the daemon config (`deckhand replay --config`).
// Defaults are the measured best choices (docs/moire.md); every key is optional.
//
//   [moire]
//   mode = "moire"               # moire | lights-only (the PnP baseline)
//   channel = "band-sum"         # band-sum | luma | green (RGB24; YUYV and GREY use Y)
//   linearize_gamma = true       # undo the camera's output gamma before the DFT
//   dc = "least-squares"         # none | mean-removal | least-squares
//   refraction = "exact"         # exact | small-angle (the paper's k)
//   lines_per_window = 6
//   sample_spacing_px = 1.2
//   edge_margin_px = 3.0
//   tracking = true              # search the previous frame's region first
//   ...
//
// Value type; reentrant.
#include "config/toml_reader.h"
#include "vision/moire/light_detector.h"
#include "vision/moire/light_identify.h"
#include "vision/moire/refraction.h"
#include "vision/moire/window_phase.h"
#include "vision/moire/window_sampler.h"

namespace deckhand::moire {

enum class MoireMode : std::uint8_t { kMoire, kLightsOnly };

struct MoireSettings {
  MoireMode mode = MoireMode::kMoire;
  SampleChannel channel = SampleChannel::kBandSum;  // RGB24 only; measured in docs/moire.md
  bool linearize_gamma = true;
  RefractionModel refraction = RefractionModel::kExact;
  PlanSettings plan;
  WindowPhaseSettings phase;
  LightDetectorSettings lights;
  IdentifySettings identify;
  bool tracking = true;
  double roi_margin_px = 24.0;         // added around last frame's lights
  double roi_margin_frac = 0.35;       // … plus this fraction of their extent
  int history_frames = 3;              // frames of loss after which tracking state is dropped
  double max_light_residual_px = 4.0;  // PnP RMS beyond this: mis-identified, frame lost
};

// Reads the [moire] table (unknown keys are errors, naming the file and line).
MoireSettings read_moire_settings(TableReader& table);
const char* to_string(MoireMode m) noexcept;

}  // namespace deckhand::moire
