#include "vision/moire/window_phase.h"

#include <algorithm>
#include <cmath>

namespace deckhand::moire {

namespace {

struct Fit {
  double a = 0, bc = 0, bs = 0;
  bool ok = false;
};

Fit fit_sums(const DftSums& s) {
  Fit f;
  if (s.n < 4) {
    return f;
  }
  const double n = static_cast<double>(s.n);
  const double sv = static_cast<double>(s.sv), sc = static_cast<double>(s.sc),
               ss = static_cast<double>(s.ss);
  const double svc = static_cast<double>(s.svc) - sv * sc / n;
  const double svs = static_cast<double>(s.svs) - sv * ss / n;
  const double scc = static_cast<double>(s.scc) - sc * sc / n;
  const double sss = static_cast<double>(s.sss) - ss * ss / n;
  const double scs = static_cast<double>(s.scs) - sc * ss / n;
  const double det = scc * sss - scs * scs;
  if (!(det > 0)) {
    return f;
  }
  f.bc = (sss * svc - scs * svs) / det;
  f.bs = (scc * svs - scs * svc) / det;
  f.a = (sv - f.bc * sc - f.bs * ss) / n;
  f.ok = true;
  return f;
}

// RMS of v − (a + bc·c + bs·s) over one segment, from its sums alone.
double segment_rms(const DftSums& s, const Fit& f) {
  if (s.n == 0) {
    return 0;
  }
  const double n = static_cast<double>(s.n);
  const double svv = static_cast<double>(s.svv), sv = static_cast<double>(s.sv);
  const double svc = static_cast<double>(s.svc), svs = static_cast<double>(s.svs);
  const double sc = static_cast<double>(s.sc), ss = static_cast<double>(s.ss);
  const double scc = static_cast<double>(s.scc), sss = static_cast<double>(s.sss),
               scs = static_cast<double>(s.scs);
  const double cross = f.a * sv + f.bc * svc + f.bs * svs;
  const double model2 = f.a * f.a * n + f.bc * f.bc * scc + f.bs * f.bs * sss +
                        2.0 * (f.a * f.bc * sc + f.a * f.bs * ss + f.bc * f.bs * scs);
  const double rss = std::max(0.0, svv - 2.0 * cross + model2);
  return std::sqrt(rss / n);
}

struct BlockFit {
  int line = 0, first = 0, count = 0;  // segments [first, first + count) of the line
  double amplitude = 0, phase = 0;
  bool judged = false;
};

double circular_distance(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * kDetPi));
}

// Fringe-long blocks fitted one by one: an occluder (flat, or a stray pattern) shows as a
// block whose amplitude collapses or whose phase disagrees with the rest of the window. Those
// segments are dropped before the joint fit. Blocks shorter than ~one fringe cannot be judged.
void screen_blocks(const WindowPlan& plan, const SegmentSums& sums, WindowPhase* w) {
  constexpr int kMaxBlocks = kMaxSegments;
  static_assert(kMaxBlocks <= 1024);
  std::array<BlockFit, kMaxBlocks> blocks;
  int nb = 0;
  const int spl = plan.segments_per_line();
  for (int l = 0; l < plan.lines; ++l) {
    int first = 0;
    while (first < spl) {
      int last = first;
      // Grow until the block spans 0.9 of a fringe of reference phase.
      while (last + 1 < spl && std::abs(plan.geom_at(l, last + 1).theta_rad -
                                        plan.geom_at(l, first).theta_rad) < 0.9 * 2.0 * kDetPi) {
        ++last;
      }
      BlockFit& b = blocks[static_cast<std::size_t>(nb++)];
      b.line = l;
      b.first = first;
      b.count = last - first + 1;
      DftSums sum;
      for (int k = first; k <= last; ++k) {
        const auto i = static_cast<std::size_t>(l * spl + k);
        if (w->kept[i]) {
          sum.add(sums.sums[i]);
        }
      }
      const FitQuality q = fit_quality(sum);
      const Fit f = fit_sums(sum);
      b.judged = f.ok && q.conditioning > 0.5 && sum.n >= 3 * kSegmentSamples;
      b.amplitude = q.amplitude;
      b.phase = std::atan2(-f.bs, f.bc);
      first = last + 1;
    }
  }
  std::array<double, kMaxBlocks> amps{};
  int nj = 0;
  for (int i = 0; i < nb; ++i) {
    if (blocks[static_cast<std::size_t>(i)].judged) {
      amps[static_cast<std::size_t>(nj++)] = blocks[static_cast<std::size_t>(i)].amplitude;
    }
  }
  if (nj < 3) {
    return;
  }
  // The reference is the upper quartile: an occluder may cover more than half the window.
  const int q3 = (3 * nj) / 4;
  std::nth_element(amps.begin(), amps.begin() + q3, amps.begin() + nj);
  const double amp_ref = amps[static_cast<std::size_t>(q3)];
  // Circular medoid of the phases of the strong blocks.
  double best_cost = 1e300, ref = 0;
  auto strong = [&](const BlockFit& b) { return b.judged && b.amplitude >= 0.5 * amp_ref; };
  for (int i = 0; i < nb; ++i) {
    const BlockFit& a = blocks[static_cast<std::size_t>(i)];
    if (!strong(a)) {
      continue;
    }
    double cost = 0;
    for (int j = 0; j < nb; ++j) {
      if (strong(blocks[static_cast<std::size_t>(j)])) {
        cost += circular_distance(a.phase, blocks[static_cast<std::size_t>(j)].phase);
      }
    }
    if (cost < best_cost) {
      best_cost = cost;
      ref = a.phase;
    }
  }
  for (int i = 0; i < nb; ++i) {
    const BlockFit& b = blocks[static_cast<std::size_t>(i)];
    const bool bad_amp = b.amplitude < 0.35 * amp_ref;
    const bool bad_phase = strong(b) && circular_distance(b.phase, ref) > 0.6;
    if (!bad_amp && !bad_phase) {
      continue;
    }
    for (int k = b.first; k < b.first + b.count; ++k) {
      const auto idx = static_cast<std::size_t>(b.line * spl + k);
      if (w->kept[idx]) {
        w->kept[idx] = false;
        w->occluded = true;
      }
    }
  }
}

// The spread of fringe-long block phases about the window's phase, as the standard error of
// their weighted mean: the frame's own measure of what the sinusoid fit cannot see (a backlight
// gradient, harmonics, a carrier alias), which leaves the residual of the joint fit small while
// the phase drifts along the window. 0 when fewer than three blocks can be judged.
double block_phase_sigma(const WindowPlan& plan, const SegmentSums& sums, const WindowPhase& w,
                         double phase) {
  const int spl = plan.segments_per_line();
  double swd2 = 0, sw = 0;
  int nb = 0;
  for (int l = 0; l < plan.lines; ++l) {
    int first = 0;
    while (first < spl) {
      int last = first;
      while (last + 1 < spl && std::abs(plan.geom_at(l, last + 1).theta_rad -
                                        plan.geom_at(l, first).theta_rad) < 0.9 * 2.0 * kDetPi) {
        ++last;
      }
      DftSums sum;
      for (int k = first; k <= last; ++k) {
        const auto i = static_cast<std::size_t>(l * spl + k);
        if (w.kept[i]) {
          sum.add(sums.sums[i]);
        }
      }
      first = last + 1;
      const FitQuality q = fit_quality(sum);
      const Fit f = fit_sums(sum);
      if (!f.ok || q.conditioning < 0.5 || sum.n < 3 * kSegmentSamples) {
        continue;
      }
      const double d = std::remainder(std::atan2(-f.bs, f.bc) - phase, 2.0 * kDetPi);
      const double n = static_cast<double>(sum.n);
      swd2 += n * n * d * d;
      sw += n;
      ++nb;
    }
  }
  return nb >= 3 && sw > 0 ? std::sqrt(swd2 / (nb - 1.0) * nb) / sw : 0.0;
}

}  // namespace

void measure_window_phase(const WindowPlan& plan, const SegmentSums& sums,
                          const WindowPhaseSettings& settings, WindowPhase* out) noexcept {
  WindowPhase& w = *out;
  w.valid = false;
  w.occluded = w.saturated = w.partial = false;
  w.segments_total = plan.valid ? plan.segment_count() : 0;
  w.segments_inside = w.segments_kept = w.segments_saturated = 0;
  if (w.segments_total == 0) {
    return;
  }
  const int max_sat = static_cast<int>(settings.max_saturated_fraction * kSegmentSamples);
  for (int i = 0; i < w.segments_total; ++i) {
    const auto k = static_cast<std::size_t>(i);
    w.kept[k] = false;
    if (!sums.sampled[k]) {
      continue;
    }
    ++w.segments_inside;
    if (sums.saturated[k] > max_sat) {
      ++w.segments_saturated;
      continue;
    }
    w.kept[k] = true;
  }
  w.partial = w.segments_inside < w.segments_total;
  for (int i = 0; i < w.segments_total && !w.saturated; ++i) {
    w.saturated = sums.sampled[static_cast<std::size_t>(i)] &&
                  sums.saturated[static_cast<std::size_t>(i)] > 0;
  }

  screen_blocks(plan, sums, &w);
  std::array<double, kMaxSegments> rms{};
  std::array<double, kMaxSegments> scratch{};
  DftSums total;
  for (int pass = 0; pass < 3; ++pass) {
    total = DftSums{};
    for (int i = 0; i < w.segments_total; ++i) {
      if (w.kept[static_cast<std::size_t>(i)]) {
        total.add(sums.sums[static_cast<std::size_t>(i)]);
      }
    }
    if (pass == 2) {
      break;
    }
    const Fit f = fit_sums(total);
    if (!f.ok) {
      break;
    }
    int m = 0;
    for (int i = 0; i < w.segments_total; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (w.kept[k]) {
        rms[k] = segment_rms(sums.sums[k], f);
        scratch[static_cast<std::size_t>(m++)] = rms[k];
      }
    }
    if (m < 3) {
      break;
    }
    std::nth_element(scratch.begin(), scratch.begin() + m / 2, scratch.begin() + m);
    const double median = scratch[static_cast<std::size_t>(m / 2)];
    // The floor keeps a clean window from shedding segments over noise alone.
    const double amplitude = std::sqrt(f.bc * f.bc + f.bs * f.bs) * kQ15One;
    const double limit = std::max(settings.outlier_factor * median, 0.08 * amplitude);
    bool dropped = false;
    for (int i = 0; i < w.segments_total; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (w.kept[k] && rms[k] > limit) {
        w.kept[k] = false;
        dropped = true;
        w.occluded = true;
      }
    }
    if (!dropped) {
      break;
    }
  }
  for (int i = 0; i < w.segments_total; ++i) {
    w.segments_kept += w.kept[static_cast<std::size_t>(i)] ? 1 : 0;
  }
  const FixedPhaseResult r = solve_phase_fixed(total, settings.dc);
  const FitQuality q = fit_quality(total);
  w.phase_turns = r.phase_turns;
  w.phase_rad = rad_from_turns(static_cast<Turns>(r.phase_turns));
  w.amplitude = q.amplitude;
  w.residual_rms = q.residual_rms;
  w.conditioning = q.conditioning;
  const double snr = q.residual_rms > 0 ? q.amplitude / q.residual_rms : 1e9;
  w.sigma_rad = q.phase_sigma_rad > 0 ? q.phase_sigma_rad : 1.0;
  w.block_sigma_rad = block_phase_sigma(plan, sums, w, w.phase_rad);
  // Clipped segments are not evidence of an occluder: the kept fraction counts the rest.
  const int usable = w.segments_inside - w.segments_saturated;
  w.valid = r.valid && usable > 0 && w.segments_kept >= settings.min_kept_fraction * usable &&
            q.conditioning >= settings.min_conditioning && snr >= settings.min_snr;
}

double reference_window_phase(const WindowPlan& plan, const SegmentSumsF& sums,
                              const WindowPhase& phase, DcHandling dc) noexcept {
  DftSumsF total;
  const int n = plan.valid ? plan.segment_count() : 0;
  for (int i = 0; i < n; ++i) {
    if (phase.kept[static_cast<std::size_t>(i)]) {
      total.add(sums.sums[static_cast<std::size_t>(i)]);
    }
  }
  return solve_phase_double(total, dc);
}

}  // namespace deckhand::moire
