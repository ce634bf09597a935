#pragma once
// Deterministic H-1 scenarios on cam-pelican for the hmarker tests, the benchmark, the
// calibration and the accuracy table, rendered by the project renderer (src/render): smooth
// sequences over the operating envelope (1.0–2.6 m, deck tilt up to ±15°, any yaw) in four
// conditions — clean; 10–30 % of the H occluded plus clutter; hard (worn paint ~150 on a ~60
// deck, glare, rain, read noise 4–6 DN, PSF σ 1.1 px, strong illumination gradient); and
// marker-free decks with clutter (a third of them with the ring alone). A fifth, heavy occlusion,
// is the ring cue's: blocks of 25 frames, 6 clean then 19 with 40–80 % of the H hidden (one or
// two rectangles that stay put for the block, the ring mostly in view), on a slower flight (the
// sweep of a 600-frame sequence, 30 s at 20 fps, however many frames are asked for).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "geometry/camera_file.h"
#include "render/renderer.h"
#include "targets/target_file.h"

namespace deckhand::hmarker::test {

enum class Condition { kClean, kOccluded, kHard, kMarkerFree, kHeavyOcclusion };
// kHeavyOcclusion: frame i is clean when i % kHeavyBlock < kHeavyClean.
inline constexpr int kHeavyBlock = 25, kHeavyClean = 6;
const char* condition_name(Condition c);
bool parse_condition(const std::string& s, Condition& c);

struct Frame {
  render::RenderRequest request;  // request.target_from_body is the truth
  int sensor = 0;                 // index into Scenes::renderer (read-noise variant)
};

// `n` frames of a smooth flight at `fps`: altitude sweeping 1.0–2.6 m, the deck rolling and
// pitching up to ±15°, yaw turning through a full circle, lateral offsets keeping the H in view.
std::vector<Frame> make_sequence(Condition c, int n, std::uint64_t seed,
                                 const HMarkerTarget& target, const CameraModel& camera);

// Occluder polygons in T covering about `fraction` of the H's paint.
std::vector<std::vector<Vec2>> make_occluders(double fraction, std::uint64_t seed,
                                              const HMarkerTarget& target);

// The reference camera and target, and renderers for the sensor variants the scenarios use
// (0: the camera file's sensor; 1..3: read noise 4, 5, 6 DN with PSF σ 1.1 px).
struct Scenes {
  CameraFile camera;
  TargetFile target_file;
  HMarkerTarget target;
  std::vector<std::unique_ptr<render::Renderer>> renderer;
  explicit Scenes(const std::string& source_dir);
  std::vector<std::uint8_t> render(const Frame& f, render::RenderStats* stats = nullptr);
};

}  // namespace deckhand::hmarker::test
