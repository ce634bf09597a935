#pragma once
// A small physically plausible renderer of the H-marker scene for the hmarker tests, benchmark
// and calibration tool, used until (and alongside) the project renderer in src/render/.
//
// Geometry is exact: every sample is a ray through the distorted pixel (the camera's inverse
// distortion is tabulated once on the pixel-corner grid and interpolated), intersected with the
// deck plane z = 0 of T and with the occluder plane above it. Pixels whose corners and centre
// do not all see the same material are supersampled (s × s). Then: an illumination gradient, a
// Gaussian PSF, a specular glare patch, rain streaks, shot and read noise, 8-bit quantisation.
//
// Not real-time; thread-bound.
#include <cstdint>
#include <random>
#include <vector>

#include "geometry/camera_model.h"
#include "geometry/pose.h"
#include "targets/target_file.h"

namespace deckhand::hmarker::test {

struct Clutter {
  enum Kind { kRect, kDisc, kStripe } kind = kRect;
  Vec2 centre_m = Vec2::Zero();
  Vec2 half_m = Vec2(0.05, 0.05);  // rect/stripe half sizes (stripe: long × half width)
  double angle_rad = 0;
  double dn = 120;
};

struct SynthOptions {
  double paint_dn = 230;
  double deck_dn = 40;
  double wear = 0;  // 0..1: depth of the worn patches (paint fades toward the deck)
  bool draw_marker = true;
  bool draw_ring = true;
  int supersample = 4;
  double psf_sigma_px = 0.0;
  double read_noise_dn = 0.0;
  double full_well_e = 0.0;  // 0: no shot noise
  std::uint64_t seed = 1;
  std::vector<std::vector<Vec2>> occluders;  // polygons in T's xy, at occluder_height_m above
  double occluder_height_m = 0.05;
  double occluder_dn = 25;
  std::vector<Clutter> clutter;
  double glare_strength_dn = 0;  // additive, Gaussian profile
  Vec2 glare_center_px = Vec2::Zero();
  double glare_radius_px = 40;
  int rain_streaks = 0;
  double illumination_gradient = 0;  // relative gain change from one image side to the other
  double illumination_angle_rad = 0;
  double deck_texture_dn = 0;  // low-frequency deck mottling amplitude
};

struct SynthStats {
  double h_occluded_fraction = 0;  // share of the H's area hidden by occluders (or out of view)
  double h_visible_fraction = 1;   // share of the H's area inside the image
};

class SynthRenderer {
 public:
  SynthRenderer(const CameraModel& camera, const HMarkerTarget& target);
  // GREY image (width × height bytes) of the scene seen from the camera pose target_from_camera.
  std::vector<std::uint8_t> render(const Pose& target_from_camera, const SynthOptions& o,
                                   SynthStats* stats = nullptr) const;
  const CameraModel& camera() const { return camera_; }

 private:
  struct Scene;
  double material(const Scene& s, const Vec3& origin, const Vec3& ray, int* id) const;
  Vec2 corner_ray(double u, double v) const;  // normalized undistorted (x, y) at pixel (u, v)

  CameraModel camera_;
  HMarkerTarget target_;
  int w_, h_;
  std::vector<Vec2> grid_;  // (w+1)·(h+1) corner rays, at pixel coordinates (i − 0.5, j − 0.5)
};

// True when (x, y) in T lies in the H's paint.
bool inside_h(const HMarkerTarget& t, double x, double y);
bool inside_ring(const HMarkerTarget& t, double x, double y);

// Camera pose for a body pose (SPEC default mount).
Pose camera_from_body_pose(const Pose& target_from_body);

}  // namespace deckhand::hmarker::test
