#include "estimation/nis.h"

#include "estimation/chi_square.h"

namespace deckhand::est {

NisBand nis_band(std::uint32_t count, std::uint32_t dof, double probability) {
  NisBand b;
  if (count == 0 || dof == 0 || !(probability > 0.0 && probability < 1.0)) {
    return b;
  }
  const double k = static_cast<double>(count) * dof;
  const double tail = 0.5 * (1.0 - probability);
  b.lo = chi_square_quantile(tail, k) / count;
  b.hi = chi_square_quantile(1.0 - tail, k) / count;
  return b;
}

}  // namespace deckhand::est
