#pragma once
// Shared fixtures of the ToF tests: the bundled PMD-class depth camera and poses over the deck.
#include <string>

#include "geometry/depth_camera.h"
#include "geometry/pose.h"
#include "targets/target_file.h"

namespace deckhand::tof::test {

inline DepthCamera pmd() {
  return load_depth_camera_file(std::string(DECKHAND_SOURCE_DIR) +
                                "/config/cameras/tof-pmd-165x120.toml");
}
inline HMarkerTarget h1() {
  return std::get<HMarkerTarget>(
      load_target_file(std::string(DECKHAND_SOURCE_DIR) + "/config/targets/h1.toml").target);
}
// The body `height_m` above the deck centre (offset by x, y), attitude in degrees.
inline Pose body_over_deck(double x_m, double y_m, double height_m, double roll_deg,
                           double pitch_deg, double yaw_deg) {
  Pose p;
  p.R = rotation_from_euler({deg_to_rad(roll_deg), deg_to_rad(pitch_deg), deg_to_rad(yaw_deg)});
  p.p = Vec3(x_m, y_m, -height_m);
  return p;
}

}  // namespace deckhand::tof::test
