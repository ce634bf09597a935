#pragma once
// Deterministic test scenarios for the H marker on cam-pelican (shared by the accuracy tests,
// the benchmark, the calibration tool and the accuracy-table generator): smooth sequences over
// the operating envelope (1.0–2.6 m, deck tilt up to ±15°, any yaw) in four conditions.
#include <cstdint>
#include <string>
#include <vector>

#include "synth_scene.h"

namespace deckhand::hmarker::test {

enum class Condition { kClean, kOccluded, kHard, kMarkerFree };
const char* condition_name(Condition c);

struct Frame {
  Pose target_from_body;  // truth (body in the tilted deck frame)
  SynthOptions options;
};

// `n` frames of a smooth flight: altitude sweeping 1.0–2.6 m, the deck rolling and pitching up to
// ±15°, yaw turning through a full circle, lateral offsets keeping the H in view.
std::vector<Frame> make_sequence(Condition c, int n, std::uint64_t seed,
                                 const HMarkerTarget& target, const CameraModel& camera);

// Occluders covering `fraction` of the H's area (approximately, in the target plane), at
// `height_m` above the deck.
std::vector<std::vector<Vec2>> make_occluders(double fraction, std::uint64_t seed,
                                              const HMarkerTarget& target);
std::vector<Clutter> make_clutter(int count, std::uint64_t seed, double keep_out_radius_m,
                                  double deck_dn, double paint_dn);

}  // namespace deckhand::hmarker::test
