#pragma once
// Procedural surface texture (deck paint, concrete floor, worn paint): a periodic tile of
// multi-octave value noise generated from a seed, sampled bilinearly in target coordinates.
// Tabulating it once keeps the per-ray cost at four loads, and the tile's integer lattice
// hashing makes it identical on every architecture.
//
// Thread-bound (regenerate() rewrites the tile); sample() is const and reentrant.
#include <cmath>
#include <cstdint>
#include <vector>

#include "render/det_math.h"

namespace deckhand::render {

class TextureTile {
 public:
  static constexpr int kSize = 1024;        // texels per side (power of two: cheap wrap)
  static constexpr double kTexelM = 0.005;  // 5 mm texels: the tile repeats every 5.12 m

  TextureTile();
  // Rebuilds the tile for `seed` (no allocation). Values in [0, 1], mean ~0.5.
  void regenerate(std::uint64_t seed) noexcept;
  std::uint64_t seed() const noexcept { return seed_; }

  // Bilinear sample at a point in metres (scale multiplies the coordinates first).
  float sample(double x_m, double y_m) const noexcept {
    const double fx = x_m * (1.0 / kTexelM);
    const double fy = y_m * (1.0 / kTexelM);
    const double ix = det::floor_fast(fx), iy = det::floor_fast(fy);
    const float tx = static_cast<float>(fx - ix), ty = static_cast<float>(fy - iy);
    const int x0 = static_cast<int>(static_cast<long long>(ix) & (kSize - 1));
    const int y0 = static_cast<int>(static_cast<long long>(iy) & (kSize - 1));
    const int x1 = (x0 + 1) & (kSize - 1), y1 = (y0 + 1) & (kSize - 1);
    const float* r0 = &texels_[static_cast<std::size_t>(y0) * kSize];
    const float* r1 = &texels_[static_cast<std::size_t>(y1) * kSize];
    const float top = r0[x0] + tx * (r0[x1] - r0[x0]);
    const float bottom = r1[x0] + tx * (r1[x1] - r1[x0]);
    return top + ty * (bottom - top);
  }

 private:
  std::vector<float> texels_;
  std::uint64_t seed_ = 0;
};

}  // namespace deckhand::render
