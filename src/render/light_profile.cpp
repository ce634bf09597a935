#include "render/light_profile.h"

#include <cmath>

#include "render/det_math.h"

namespace deckhand::render {

void tilt_moments(double kappa, double& centroid, double& mean) {
  constexpr int kN = 256;
  double w_sum = 0, e_sum = 0, se_sum = 0;
  for (int i = 0; i < kN; ++i) {
    const double s = -1.0 + (i + 0.5) * (2.0 / kN);
    const double w = std::sqrt(1.0 - s * s);
    const double e = det::exp(kappa * s);
    w_sum += w;
    e_sum += w * e;
    se_sum += w * e * s;
  }
  centroid = se_sum / e_sum;
  mean = e_sum / w_sum;
}

// κ whose tilted profile puts the brightness centroid at `fraction` of the radius.
double kappa_for_centroid(double fraction) {
  if (fraction <= 0) {
    return 0;
  }
  double lo = 0, hi = 200;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    double c = 0, m = 0;
    tilt_moments(mid, c, m);
    (c < fraction ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace deckhand::render
