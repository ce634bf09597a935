#pragma once
// Chi-square distribution: CDF and quantile, for innovation gates (computed once at start-up)
// and for the consistency tests' bounds. Reentrant.

namespace deckhand::est {

// P(X ≤ x) for X ~ χ²(dof), dof ≥ 1 (real-valued dof allowed).
double chi_square_cdf(double x, double dof);
// The x with chi_square_cdf(x, dof) = p, for p in (0, 1); found by bisection to 1e-12 relative.
double chi_square_quantile(double p, double dof);

}  // namespace deckhand::est
