#pragma once
// The moving deck of issue 9 (H-1 on a ship or a platform): heave, roll and pitch as sums of
// sinusoids, the way ship motion is usually synthesised from a few dominant components. The
// deck frame T moves with it: T's origin heaves along the world's down axis and T tilts about
// its own centre; the simulator renders the marker and measures the vehicle in T.
//
// Value type; reentrant.
#include <array>
#include <cstddef>

#include "geometry/pose.h"

namespace deckhand::sim {

struct Sinusoid {
  double amplitude = 0.0;  // m (heave) or rad (roll, pitch)
  double frequency_hz = 0.0;
  double phase_rad = 0.0;
};

struct DeckMotionParams {
  static constexpr std::size_t kMaxComponents = 4;
  std::array<Sinusoid, kMaxComponents> heave{};  // positive down, like z
  std::array<Sinusoid, kMaxComponents> roll{};
  std::array<Sinusoid, kMaxComponents> pitch{};
};

struct DeckState {
  double heave_m = 0.0;  // the deck centre's displacement along the world's down axis
  double heave_rate_m_s = 0.0;
  EulerZyx attitude;                        // roll and pitch of the deck (yaw 0)
  Vec3 attitude_rate_rad_s = Vec3::Zero();  // roll, pitch rates (z 0)
  // Pose of the deck frame T in the world frame W (W: T at rest).
  Pose world_from_deck() const;
};

class DeckMotion {
 public:
  explicit DeckMotion(const DeckMotionParams& p) noexcept : p_(p) {}
  DeckState at(double t_s) const noexcept;
  // World z of the deck surface under the world point (x, y) at time t: what the vehicle's
  // skids touch there.
  double surface_z(double t_s, double x_w, double y_w) const noexcept;
  // Vertical velocity [m/s, down positive] of the deck surface at (x, y).
  double surface_rate(double t_s, double x_w, double y_w) const noexcept;
  // Greatest roll or pitch magnitude over [t, t + horizon] sampled every step (the quiescence a
  // landing waits for).
  double max_tilt(double t_s, double horizon_s, double step_s) const noexcept;

 private:
  DeckMotionParams p_;
};

}  // namespace deckhand::sim
