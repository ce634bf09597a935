#pragma once
// Turbulent gusts for the campaigns of issue 20: the Dryden model (MIL-F-8785C, its low-altitude
// form as MIL-HDBK-1797 gives it), the usual stand-in for atmospheric turbulence in flight
// simulation. Frozen turbulence carried past a hovering vehicle by the mean wind (Taylor's
// hypothesis), so time constants are scale length / mean wind speed:
//
//   u (along the mean wind):  H_u(s) = σ_u √(2τ_u)            / (1 + τ_u s)          τ_u = L_u / V
//   v (across), w (vertical): H(s)   = σ √τ · (1 + √3 τ s)   / (1 + τ s)²            τ = L / V
//
// each driven by unit white noise: the stationary σ is σ_u, σ_v, σ_w exactly, the spectra are
// Dryden's. Low altitude (h in feet, as the standard writes it): L_w = h, L_u = L_v =
// h / (0.177 + 0.000823 h)^1.2, σ_w = 0.1 W20, σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4, with
// W20 the wind speed at 20 ft; the standard's formulas hold from 10 ft, so h is held at 10 ft
// or above. A scale on σ lets a scenario ask for gustier or calmer air than the standard's
// "light/moderate" rule of thumb at that wind speed.
//
// Value type; deterministic for a seed (the renderer's generator); no allocation.
#include <cstdint>

#include "geometry/pose.h"
#include "render/random.h"

namespace deckhand::sim {

struct GustParams {
  double sigma_u_m_s = 0.0;  // along the mean wind (horizontal)
  double sigma_v_m_s = 0.0;  // across it (horizontal)
  double sigma_w_m_s = 0.0;  // vertical
  double length_u_m = 1.0;   // scale lengths
  double length_v_m = 1.0;
  double length_w_m = 1.0;
  double speed_m_s = 1.0;      // V: the mean wind speed that carries the turbulence past
  double direction_rad = 0.0;  // of the mean wind in T (0: along +x), sets the u axis
  bool enabled() const noexcept { return sigma_u_m_s > 0 || sigma_v_m_s > 0 || sigma_w_m_s > 0; }
};

// The standard's low-altitude parameters at height h [m] above the surface, mean wind speed
// `w20_m_s` from `direction_rad`, σ scaled by `intensity_scale` (1: the standard's).
GustParams dryden_low_altitude(double height_m, double w20_m_s, double direction_rad,
                               double intensity_scale) noexcept;

class GustModel {
 public:
  GustModel(const GustParams& p, std::uint64_t seed) noexcept;
  // Advances by dt [s] and returns the gust velocity in T [m/s] (the air's, to add to the
  // mean wind). dt must stay the same between calls (the loop's fixed physics step).
  Vec3 step(double dt) noexcept;
  const GustParams& params() const noexcept { return p_; }

 private:
  // One Dryden channel: first order (u) or the two-lag form with the lead (v, w).
  struct Channel {
    double sigma = 0.0, tau = 1.0;
    bool second_order = false;
    double x1 = 0.0, x2 = 0.0;
    double dt = -1.0, a = 0.0, gain = 0.0;  // the step's AR(1) factors, for the last dt
    double step(double step_s, double n) noexcept;
  };
  GustParams p_;
  render::GaussianSampler gauss_;
  Channel u_, v_, w_;
  double cos_dir_ = 1.0, sin_dir_ = 0.0;
};

}  // namespace deckhand::sim
