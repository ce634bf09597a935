#include "render/random.h"

#include <cmath>

#include "render/det_math.h"

namespace deckhand::render {
namespace {

constexpr int kLayers = 256;
// Marsaglia & Tsang's constants for 256 layers: the tail start r and the common layer area v.
constexpr double kR = 3.6541528853610088;
constexpr double kV = 0.00492867323399;

struct ZigguratTables {
  // x[i]: right edge of layer i's box (x[0] is the base layer's virtual width v/f(r)), x[256]=0.
  // f[i] = exp(-x[i]²/2).
  double x[kLayers + 1];
  double f[kLayers + 1];
  ZigguratTables() noexcept {
    const auto pdf = [](double t) { return det::exp(-0.5 * t * t); };
    x[0] = kV / pdf(kR);
    x[1] = kR;
    for (int i = 1; i < kLayers - 1; ++i) {
      const double y = pdf(x[i]) + kV / x[i];
      x[i + 1] = std::sqrt(-2.0 * det::log(y));
    }
    x[kLayers] = 0.0;
    for (int i = 0; i <= kLayers; ++i) {
      f[i] = pdf(x[i]);
    }
    f[0] = 0.0;  // the base layer's box runs from y = 0
  }
};

const ZigguratTables& tables() noexcept {
  static const ZigguratTables t;
  return t;
}

// Uniform in (0, 1), never 0 (for logarithms).
double open_uniform(Xoshiro256& rng) noexcept {
  return (static_cast<double>(rng.next() >> 11) + 0.5) * 0x1.0p-53;
}

}  // namespace

const double* GaussianSampler::layer_edges() noexcept {
  return tables().x;
}

GaussianSampler::GaussianSampler(std::uint64_t seed) noexcept : rng_(seed) {}

double GaussianSampler::slow_path(int layer, double x, bool negative) noexcept {
  const ZigguratTables& t = tables();
  if (layer == 0) {
    // Tail beyond r (Marsaglia 1964).
    double a = 0, b = 0;
    do {
      a = -det::log(open_uniform(rng_)) / kR;
      b = -det::log(open_uniform(rng_));
    } while (b + b < a * a);
    return negative ? -(kR + a) : kR + a;
  }
  // Wedge: accept when a uniform height under the box lies under the density.
  const double y = t.f[layer] + rng_.uniform() * (t.f[layer + 1] - t.f[layer]);
  if (y < det::exp(-0.5 * x * x)) {
    return negative ? -x : x;
  }
  return next();  // rejected: a fresh sample
}

}  // namespace deckhand::render
