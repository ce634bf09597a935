#pragma once
// Per-band accuracy figures of the issue-20 sweeps: found share, RMS error per axis and how
// often the error lies within the reported 2σ (the σ coverage; 95 % for an honest Gaussian σ),
// and which marker the nested estimator read.
//
// Header-only test support; reentrant.
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/unit/nested/nested_scenes.h"

namespace deckhand::nested::test {

struct BandStats {
  double lo = 0, hi = 0;
  int frames = 0, found = 0, inner = 0, twins = 0;
  std::array<double, 6> ss{}, worst{};
  std::array<int, 6> within2{};

  // `yaw_mod_pi`: the H's yaw is compared modulo a half turn.
  void add(const VisionMeasurement& m, const Pose& truth, bool yaw_mod_pi, double marker_col) {
    ++frames;
    if (!m.ok()) {
      return;
    }
    ++found;
    if (marker_col == 1.0) {
      ++inner;
    }
    PoseError e = pose_error(m.target_from_body, truth);
    if (yaw_mod_pi && std::fabs(e.e[5]) > 90) {
      // The H's twin: the truth turned by a half turn about z_T (SPEC §4: yaw modulo 180°).
      Pose twin = truth;
      twin.R.row(0) *= -1.0;
      twin.R.row(1) *= -1.0;
      twin.p.x() = -twin.p.x();
      twin.p.y() = -twin.p.y();
      e = pose_error(m.target_from_body, twin);
      ++twins;
    }
    for (int a = 0; a < 6; ++a) {
      const auto k = static_cast<std::size_t>(a);
      const double v = e.e[k];
      ss[k] += v * v;
      worst[k] = std::max(worst[k], std::fabs(v));
      const double var = m.covariance(a, a);
      const double sigma = a < 3 ? std::sqrt(var) : rad_to_deg(std::sqrt(var));
      if (std::fabs(v) <= 2 * sigma) {
        ++within2[k];
      }
    }
  }
  double rms(int a) const {
    return found ? std::sqrt(ss[static_cast<std::size_t>(a)] / found) : std::nan("");
  }
  double coverage(int a) const {
    return found ? double(within2[static_cast<std::size_t>(a)]) / found : std::nan("");
  }
  double found_share() const { return frames ? double(found) / frames : 0; }
  std::string line() const {
    char b[512];
    std::snprintf(b, sizeof b,
                  "%.2f-%.2f m: found %d/%d (inner %d, twins %d) | RMS x %.2f y %.2f z %.2f mm, "
                  "roll %.3f pitch %.3f yaw %.3f deg | worst x %.1f y %.1f mm | 2s-cover %.0f %.0f "
                  "%.0f %.0f %.0f %.0f %%",
                  lo, hi, found, frames, inner, twins, 1e3 * rms(0), 1e3 * rms(1), 1e3 * rms(2),
                  rms(3), rms(4), rms(5), 1e3 * worst[0], 1e3 * worst[1], 100 * coverage(0),
                  100 * coverage(1), 100 * coverage(2), 100 * coverage(3), 100 * coverage(4),
                  100 * coverage(5));
    return b;
  }
};

}  // namespace deckhand::nested::test
