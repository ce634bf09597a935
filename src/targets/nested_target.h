#pragma once
// Nested targets (issue 20; SPEC §8 MT-1N, §9 H-1N): the [inner] table of a target file — a
// small marker of the same family inside the outer one, so that the camera keeps seeing a
// marker down to the deck. The inner table holds the same keys as a top-level target of that
// kind (name, lights, windows, ... or length_m, stroke_m, ...) plus where it sits:
//
//   [inner]
//   offset_m = [0.0, 0.0]   # origin of the inner frame I in T (metres, in the target plane)
//   yaw_deg = 90.0          # I turned by this angle about z_T: R_TI = Rz(yaw)
//
// What makes the two markers coexist is checked here, with a message naming file, line and key:
//   moiré: the inner cell's opaque square lies inside the outer board's free centre (clear of
//          every outer window and light) and its lights have the other colour;
//   H:     the inner H lies on the outer H's paint (inside |x| <= crossbar/2, |y| <= width/2,
//          which is all paint), has the opposite polarity and no ring.
//
// Free functions; reentrant.
#include "config/toml_reader.h"
#include "targets/target_file.h"

namespace deckhand {

InnerMarker read_inner_marker(TableReader& t, const TargetDefinition& outer);

// cos and sin of an angle in degrees with the same bits on every architecture (only + − × /):
// exact at multiples of 90°. Reentrant.
Vec2 det_cos_sin_deg(double deg) noexcept;

// The inner marker's frame in T for an offset and a yaw (rotation about z_T).
Pose inner_frame_pose(const Vec2& offset_m, double yaw_deg) noexcept;

// A point of the inner marker's plane (frame I) in T.
Vec2 inner_to_target(const InnerMarker& inner, const Vec2& p_I) noexcept;

}  // namespace deckhand
