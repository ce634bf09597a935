#pragma once
// Iteratively reweighted least squares, shared by the joint edge refinement (6 pose parameters)
// and the ring cue (5): Huber weights (full within `huber`, then huber/|r|) for the first
// rounds, Tukey's biweight (zero beyond `tukey`) once the pose is close enough that outliers can
// be cut off entirely. Value type; no allocation.
#include <Eigen/Core>
#include <cmath>

namespace deckhand::hmarker {

inline double robust_weight(double residual, bool tukey, double huber, double tukey_c) noexcept {
  const double a = std::abs(residual);
  if (tukey) {
    const double u = a / tukey_c;
    return u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
  }
  return a <= huber ? 1.0 : huber / a;
}

template <int N>
struct WeightedNormalEquations {
  Eigen::Matrix<double, N, N> JtJ = Eigen::Matrix<double, N, N>::Zero();  // lower half until done()
  Eigen::Matrix<double, N, 1> Jtr = Eigen::Matrix<double, N, 1>::Zero();
  double wr2 = 0, wsum = 0;

  // Adds residual `res` with Jacobian row `J` at its robust weight, which it returns.
  double add(const Eigen::Matrix<double, N, 1>& J, double res, bool tukey, double huber,
             double tukey_c) noexcept {
    const double w = robust_weight(res, tukey, huber, tukey_c);
    if (w > 0) {
      JtJ.template selfadjointView<Eigen::Lower>().rankUpdate(J, w);
      Jtr += w * res * J;
      wr2 += w * res * res;
      wsum += w;
    }
    return w;
  }
  void done() noexcept { JtJ = JtJ.template selfadjointView<Eigen::Lower>(); }
  double sigma() const noexcept { return wsum > 0 ? std::sqrt(wr2 / wsum) : 0; }
};

}  // namespace deckhand::hmarker
