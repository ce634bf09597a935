#include "vision/tof/deck_plane.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "vision/tof/depth_roi.h"

namespace deckhand::tof {

std::string_view to_string(DeckPlaneStatus s) noexcept {
  switch (s) {
    case DeckPlaneStatus::kOk: return "ok";
    case DeckPlaneStatus::kBadFrame: return "bad-frame";
    case DeckPlaneStatus::kTooFewPoints: return "too-few-points";
    case DeckPlaneStatus::kNoConsensus: return "no-consensus";
    case DeckPlaneStatus::kInconsistent: return "inconsistent";
  }
  return "?";
}

namespace {

// SplitMix64: a small deterministic stream for the sample draws.
std::uint64_t next_random(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
int draw(std::uint64_t& state, int n) noexcept {
  return static_cast<int>(next_random(state) % static_cast<std::uint64_t>(n));
}

struct Plane {
  Vec3 n = Vec3::UnitZ();  // faces away from the camera at D's origin, so that d > 0
  double d = 0.0;
  double distance(const Vec3& p) const noexcept { return n.dot(p) - d; }
};

Plane oriented(const Vec3& n, double d) noexcept {
  return d < 0.0 ? Plane{-n, -d} : Plane{n, d};
}

// Weighted sums of points, centred on a reference point for conditioning; the six distinct
// second moments as scalars (the per-point step of every pass).
struct PointSums {
  double sw = 0.0;
  double x = 0.0, y = 0.0, z = 0.0;
  double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
  int count = 0;
  [[gnu::always_inline]] void add(const Vec3& q, double wt) noexcept {
    const double wx = wt * q.x(), wy = wt * q.y(), wz = wt * q.z();
    sw += wt;
    x += wx;
    y += wy;
    z += wz;
    xx += wx * q.x();
    xy += wx * q.y();
    xz += wx * q.z();
    yy += wy * q.y();
    yz += wy * q.z();
    zz += wz * q.z();
    ++count;
  }
  Vec3 mean() const noexcept { return Vec3(x / sw, y / sw, z / sw); }
  Mat3 scatter() const noexcept {
    const Vec3 m = mean();
    Mat3 s;
    s << xx - sw * m.x() * m.x(), xy - sw * m.x() * m.y(), xz - sw * m.x() * m.z(),  //
        0.0, yy - sw * m.y() * m.y(), yz - sw * m.y() * m.z(),                       //
        0.0, 0.0, zz - sw * m.z() * m.z();
    s(1, 0) = s(0, 1);
    s(2, 0) = s(0, 2);
    s(2, 1) = s(1, 2);
    return s;
  }
};

}  // namespace

struct DeckPlaneFitter::Buffers {
  // Per pixel: point = value × ray; radial distance = value × radial_per_value (0: no ray).
  std::vector<Vec3> ray;
  std::vector<double> radial_per_value;
  // Per valid point of the current frame.
  std::vector<Vec3> points;
  std::vector<double> sigma_m;         // inlier band unit: σ(d) along the ray plus one count
  std::vector<double> inv_sigma;       // 1 / sigma_m
  std::vector<int> pixel;              // its pixel (y · width + x)
  std::vector<std::int16_t> px, py;    // ... as column and row
  std::vector<std::uint8_t> coherent;  // left out by the robust weights
  std::vector<int> subset;
  // Per pixel (+1 row and column): summed-area tables of the inliers' normalised residuals and
  // of their count, for the neighbourhood means of the robust weights.
  std::vector<double> sat_z;
  std::vector<int> sat_n;
  std::vector<double> grid_z;
  std::vector<int> grid_n;
  // Per block of block_px × block_px pixels: the final inliers' Σ g·r/σ² (g: the residual's
  // gradient in the fit's parameters), for the cluster-robust covariance.
  std::vector<Vec3> block_g;
  std::vector<int> block_n;
};

DeckPlaneFitter::DeckPlaneFitter(const DepthCamera& depth, const CameraMount& mount,
                                 const DeckPlaneSettings& settings)
    : depth_(depth),
      body_from_depth_(mount.body_from_camera * depth.main_from_depth),
      settings_(settings),
      buf_(std::make_unique<Buffers>()),
      rng_(settings.seed) {
  const CameraModel& m = depth_.model;
  const std::size_t n = static_cast<std::size_t>(m.width()) * static_cast<std::size_t>(m.height());
  buf_->ray.assign(n, Vec3::Zero());
  buf_->radial_per_value.assign(n, 0.0);
  for (int v = 0; v < m.height(); ++v) {
    for (int u = 0; u < m.width(); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(m.width()) +
                            static_cast<std::size_t>(u);
      const auto xn = m.undistort_pixel(Vec2(u, v));
      if (!xn) {
        continue;
      }
      const Vec3 r(xn->x(), xn->y(), 1.0);
      if (depth_.kind == DepthKind::kZ) {
        buf_->ray[i] = r;
        buf_->radial_per_value[i] = r.norm();
      } else {
        buf_->ray[i] = r.normalized();
        buf_->radial_per_value[i] = 1.0;
      }
    }
  }
  buf_->points.resize(n);
  buf_->sigma_m.resize(n);
  buf_->inv_sigma.resize(n);
  buf_->pixel.resize(n);
  buf_->px.resize(n);
  buf_->py.resize(n);
  buf_->coherent.resize(n);
  buf_->subset.resize(static_cast<std::size_t>(std::max(3, settings_.ransac_subset)));
  const std::size_t sat =
      static_cast<std::size_t>(m.width() + 1) * static_cast<std::size_t>(m.height() + 1);
  buf_->sat_z.assign(sat, 0.0);
  buf_->sat_n.assign(sat, 0);
  buf_->grid_z.assign(n, 0.0);
  buf_->grid_n.assign(n, 0);
  const int bp = std::max(1, settings_.block_px);
  const std::size_t blocks = static_cast<std::size_t>((m.width() + bp - 1) / bp) *
                             static_cast<std::size_t>((m.height() + bp - 1) / bp);
  buf_->block_g.assign(blocks, Vec3::Zero());
  buf_->block_n.assign(blocks, 0);
}

DeckPlaneFitter::~DeckPlaneFitter() = default;

DeckPlane DeckPlaneFitter::fit(std::span<const std::uint16_t> frame, const DepthRoi& roi,
                               const PaintMask* paint) {
  DeckPlane out;
  const CameraModel& m = depth_.model;
  const int w = m.width(), h = m.height();
  if (frame.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h)) {
    out.status = DeckPlaneStatus::kBadFrame;
    return out;
  }
  Buffers& b = *buf_;

  // ---- points of the region ---------------------------------------------------------------
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  roi.bounds(w, h, x0, y0, x1, y1);
  int n = 0;
  for (int y = y0; y <= y1; ++y) {
    int sx0 = 0, sx1 = -1;
    roi.row_span(y, w, sx0, sx1);
    for (int x = std::max(x0, sx0); x <= std::min(x1, sx1); ++x) {
      ++out.roi_pixels;
      const std::size_t i =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const std::uint16_t counts = frame[i];
      const double value = counts * depth_.scale_m;
      if (counts == 0 || value < depth_.min_range_m || value > depth_.max_range_m ||
          b.radial_per_value[i] == 0.0) {
        continue;
      }
      const Vec3 p = value * b.ray[i];
      const double radial = value * b.radial_per_value[i];
      const double sigma = depth_.noise_sigma_m(radial) + depth_.scale_m * b.radial_per_value[i];
      if (paint != nullptr && paint->covers(p)) {
        continue;
      }
      b.points[static_cast<std::size_t>(n)] = p;
      b.pixel[static_cast<std::size_t>(n)] = static_cast<int>(i);
      b.px[static_cast<std::size_t>(n)] = static_cast<std::int16_t>(x);
      b.py[static_cast<std::size_t>(n)] = static_cast<std::int16_t>(y);
      b.coherent[static_cast<std::size_t>(n)] = 0;
      b.sigma_m[static_cast<std::size_t>(n)] = sigma;
      b.inv_sigma[static_cast<std::size_t>(n)] = 1.0 / sigma;
      ++n;
    }
  }
  out.valid_points = n;
  if (n < std::max(3, settings_.min_points)) {
    out.status = DeckPlaneStatus::kTooFewPoints;
    return out;
  }
  const auto P = [&](int k) -> const Vec3& { return b.points[static_cast<std::size_t>(k)]; };
  const auto sig = [&](int k) { return b.sigma_m[static_cast<std::size_t>(k)]; };
  const auto inv = [&](int k) { return b.inv_sigma[static_cast<std::size_t>(k)]; };
  const auto band = [&](int k) { return settings_.inlier_sigmas * sig(k); };
  const double t2 = settings_.inlier_sigmas * settings_.inlier_sigmas;

  // ---- RANSAC on a subset --------------------------------------------------------------------
  const int m_sub = std::min(n, static_cast<int>(b.subset.size()));
  for (int k = 0; k < m_sub; ++k) {
    b.subset[static_cast<std::size_t>(k)] = n <= m_sub ? k : draw(rng_, n);
  }
  const auto S = [&](int k) { return b.subset[static_cast<std::size_t>(k)]; };
  // MSAC: Σ over the subset of max(0, t² − z²) (z: residual in σ, t: the band in σ). Of two
  // planes holding as many points the one they lie closer to wins: a plane tilted to straddle
  // the deck and the paint 1 cm above it holds both spread across its band.
  const auto score = [&](const Plane& q) {
    double sc = 0.0;
    for (int k = 0; k < m_sub; ++k) {
      const double z = q.distance(P(S(k))) * inv(S(k));
      sc += z * z <= t2 ? t2 - z * z : 0.0;
    }
    return sc;
  };
  // Weighted least squares over the points `take` admits within the band of `q`.
  const auto wls = [&](Plane& q, int count, auto&& index, auto&& take, double* narrow_sd) {
    const Vec3 ref = q.d * q.n;
    PointSums sums;
    for (int k = 0; k < count; ++k) {
      const int i = index(k);
      if (take(i) && std::abs(q.distance(P(i))) <= band(i)) {
        sums.add(P(i) - ref, inv(i) * inv(i));
      }
    }
    if (sums.count < 3) {
      return false;
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> es(sums.scatter());
    const Vec3 nn = es.eigenvectors().col(0).normalized();
    q = oriented(nn, nn.dot(ref + sums.mean()));
    if (narrow_sd != nullptr) {
      *narrow_sd = std::sqrt(std::max(0.0, es.eigenvalues()(1)) / sums.sw);
    }
    return true;
  };
  const auto all_points = [](int k) { return k; };
  const auto any_point = [](int) { return true; };

  Plane best;
  double best_score = 0.0;
  for (int it = 0; it < settings_.ransac_iterations; ++it) {
    const int ia = S(draw(rng_, m_sub)), ib = S(draw(rng_, m_sub)), ic = S(draw(rng_, m_sub));
    const Vec3 ab = P(ib) - P(ia), ac = P(ic) - P(ia);
    const Vec3 cr = ab.cross(ac);
    const double len2 = cr.squaredNorm();
    // Degenerate draws (repeated or nearly collinear points: sin of the angle below 1e-2).
    if (!(len2 > 1e-4 * ab.squaredNorm() * ac.squaredNorm()) || len2 == 0.0) {
      continue;
    }
    const Vec3 nn = cr / std::sqrt(len2);
    Plane q = oriented(nn, nn.dot(P(ia)));
    double sc = score(q);
    if (sc <= best_score) {
      continue;
    }
    // Local optimisation of a new best: refit on its subset inliers, kept if it scores more.
    Plane r = q;
    if (wls(r, m_sub, S, any_point, nullptr) && wls(r, m_sub, S, any_point, nullptr)) {
      const double rs = score(r);
      if (rs > sc) {
        q = r;
        sc = rs;
      }
    }
    best_score = sc;
    best = q;
  }
  if (!(best_score > 0.0)) {
    out.status = DeckPlaneStatus::kNoConsensus;
    return out;
  }

  // ---- weighted total least squares over every point, re-selecting the inliers --------------
  Plane pl = best;
  double narrow_sd_m = 0.0;  // the inliers' spread along their narrower in-plane axis
  const auto not_flagged = [&](int k) { return b.coherent[static_cast<std::size_t>(k)] == 0; };
  const auto refine = [&]() {
    for (int pass = 0; pass < std::max(1, settings_.refine_passes); ++pass) {
      if (!wls(pl, n, all_points, not_flagged, &narrow_sd_m)) {
        return false;
      }
    }
    return true;
  };
  if (!refine()) {
    out.status = DeckPlaneStatus::kNoConsensus;
    return out;
  }

  // ---- robust weights: coherent offsets the band lets through ----------------------------------
  // Under the noise model each inlier's normalised residual is an independent N(0, 1), so the sum
  // over the m inliers of a neighbourhood is N(0, m). Paint 1 cm long at 2 m is within the band
  // pixel by pixel, but a neighbourhood of it is many σ off: such points are flagged and the
  // plane refitted without them, a few rounds (the flags are re-derived from each fit).
  const int rad = std::max(0, settings_.coherent_radius_px);
  const int sat_w = w + 1;
  const auto at = [&](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(sat_w) +
           static_cast<std::size_t>(x);
  };
  const double c2 = settings_.coherent_sigmas * settings_.coherent_sigmas;
  for (int round = 0; round < settings_.coherent_passes; ++round) {
    for (int y = y0; y <= y1; ++y) {  // the bounding box is all the tables read
      const auto row = static_cast<std::ptrdiff_t>(y) * w;
      std::fill(b.grid_z.begin() + row + x0, b.grid_z.begin() + row + x1 + 1, 0.0);
      std::fill(b.grid_n.begin() + row + x0, b.grid_n.begin() + row + x1 + 1, 0);
    }
    for (int k = 0; k < n; ++k) {
      const double r = pl.distance(P(k));
      if (std::abs(r) <= band(k)) {
        const auto px = static_cast<std::size_t>(b.pixel[static_cast<std::size_t>(k)]);
        b.grid_z[px] = r * inv(k);
        b.grid_n[px] = 1;
      }
    }
    // Summed-area tables over the region's bounding box: entry (X, Y) holds the sums over
    // x0 <= x < X, y0 <= y < Y; anything at X <= x0 or Y <= y0 is zero (never read from the
    // tables, which keep other frames' values there).
    for (int y = y0; y <= y1; ++y) {
      double row_z = 0.0;
      int row_n = 0;
      for (int x = x0; x <= x1; ++x) {
        const std::size_t px =
            static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
        row_z += b.grid_z[px];
        row_n += b.grid_n[px];
        const std::size_t o = at(x + 1, y + 1);
        b.sat_z[o] = (y > y0 ? b.sat_z[at(x + 1, y)] : 0.0) + row_z;
        b.sat_n[o] = (y > y0 ? b.sat_n[at(x + 1, y)] : 0) + row_n;
      }
    }
    const auto sat_z = [&](int x, int y) { return x <= x0 || y <= y0 ? 0.0 : b.sat_z[at(x, y)]; };
    const auto sat_n = [&](int x, int y) { return x <= x0 || y <= y0 ? 0 : b.sat_n[at(x, y)]; };
    int changed = 0, flagged = 0;
    for (int k = 0; k < n; ++k) {
      const int x = b.px[static_cast<std::size_t>(k)], y = b.py[static_cast<std::size_t>(k)];
      const int xa = std::max(x - rad, x0), ya = std::max(y - rad, y0);
      const int xb = std::min(x + rad, x1) + 1, yb = std::min(y + rad, y1) + 1;
      const double z = sat_z(xb, yb) - sat_z(xa, yb) - sat_z(xb, ya) + sat_z(xa, ya);
      const int cnt = sat_n(xb, yb) - sat_n(xa, yb) - sat_n(xb, ya) + sat_n(xa, ya);
      const std::uint8_t f = cnt >= 3 && z * z > c2 * cnt ? 1 : 0;
      changed += f != b.coherent[static_cast<std::size_t>(k)] ? 1 : 0;
      flagged += f;
      b.coherent[static_cast<std::size_t>(k)] = f;
    }
    out.coherent_outliers = flagged;
    if (changed == 0) {
      break;
    }
    if (!refine()) {
      out.status = DeckPlaneStatus::kNoConsensus;
      return out;
    }
  }

  // ---- final inliers, residuals and the information matrix -----------------------------------
  Vec3 centroid = Vec3::Zero();
  {
    double sw = 0.0;
    for (int k = 0; k < n; ++k) {
      if (not_flagged(k) && std::abs(pl.distance(P(k))) <= band(k)) {
        const double wt = inv(k) * inv(k);
        centroid += wt * P(k);
        sw += wt;
      }
    }
    centroid = sw > 0.0 ? Vec3(centroid / sw) : Vec3(pl.d * pl.n);
  }
  const Vec3 e1 = (std::abs(pl.n.x()) < 0.9 ? pl.n.cross(Vec3::UnitX()) : pl.n.cross(Vec3::UnitY()))
                      .normalized();
  const Vec3 e2 = pl.n.cross(e1);
  Mat3 info = Mat3::Zero();
  double chi2 = 0.0, sum_r2 = 0.0;
  int inliers = 0;
  const int bp = std::max(1, settings_.block_px);
  const int bw = (w + bp - 1) / bp;
  std::fill(b.block_g.begin(), b.block_g.end(), Vec3::Zero());
  std::fill(b.block_n.begin(), b.block_n.end(), 0);
  for (int k = 0; k < n; ++k) {
    const double r = pl.distance(P(k));
    if (!not_flagged(k) || std::abs(r) > band(k)) {
      continue;
    }
    const double wt = inv(k) * inv(k);
    const Vec3 q = P(k) - centroid;
    const Vec3 g(1.0, -e1.dot(q), -e2.dot(q));  // ∂r/∂(offset at the centroid, tilt e1, tilt e2)
    info += wt * g * g.transpose();
    chi2 += wt * r * r;
    sum_r2 += r * r;
    ++inliers;
    const auto blk = static_cast<std::size_t>(b.py[static_cast<std::size_t>(k)] / bp * bw +
                                              b.px[static_cast<std::size_t>(k)] / bp);
    b.block_g[blk] += (wt * r) * g;
    ++b.block_n[blk];
  }
  out.inliers = inliers;
  out.rms_m = inliers > 0 ? std::sqrt(sum_r2 / inliers) : 0.0;
  out.normal_D = pl.n;
  out.distance_D_m = pl.d;
  if (inliers < 4 || inliers < settings_.min_inlier_fraction * n || pl.n.z() < 0.05 ||
      !(info.determinant() > 0.0)) {
    out.status = DeckPlaneStatus::kNoConsensus;
    return out;
  }
  const Mat3 info_inv = info.inverse();
  const double scale = std::max(1.0, chi2 / (inliers - 3));
  const Mat3 cov = info_inv * scale;  // of (δ offset at centroid, tilt e1, tilt e2)
  // The cluster-robust (sandwich) covariance with the blocks as clusters: residuals shared by
  // neighbouring pixels — paint or a strap the robust weights missed, a deck that is not flat,
  // multipath — move the plane more than independent noise would, and show up here.
  Mat3 meat = Mat3::Zero();
  int blocks = 0;
  for (std::size_t i = 0; i < b.block_g.size(); ++i) {
    if (b.block_n[i] > 0) {
      meat += b.block_g[i] * b.block_g[i].transpose();
      ++blocks;
    }
  }
  const Mat3 robust =
      blocks > 6 ? Mat3(info_inv * meat * info_inv * (static_cast<double>(blocks) / (blocks - 3)))
                 : cov;

  // ---- outputs and their covariance ----------------------------------------------------------
  out.range_along_axis_m = pl.d / pl.n.z();
  const Vec3 o_D = body_from_depth_.inverse().p;  // B's origin in D
  out.height_m = pl.d - pl.n.dot(o_D);
  const Mat3& R_BD = body_from_depth_.R;
  const Vec3 n_B = R_BD * pl.n;
  out.roll_rad = std::atan2(n_B.y(), n_B.z());
  out.pitch_rad = std::asin(std::clamp(-n_B.x(), -1.0, 1.0));

  const Vec3 f1 = R_BD * e1, f2 = R_BD * e2;
  const double yz2 = n_B.y() * n_B.y() + n_B.z() * n_B.z();
  const Vec3 g_roll(0.0, n_B.z() / yz2, -n_B.y() / yz2);
  const Vec3 g_pitch(-1.0 / std::sqrt(std::max(1e-12, 1.0 - n_B.x() * n_B.x())), 0.0, 0.0);
  Mat3 G;
  G << 1.0, e1.dot(centroid - o_D), e2.dot(centroid - o_D),  //
      0.0, g_roll.dot(f1), g_roll.dot(f2),                   //
      0.0, g_pitch.dot(f1), g_pitch.dot(f2);
  // Each output's σ: the larger of the model's and the cluster-robust one, the correlations the
  // model's.
  const Mat3 c_model = G * cov * G.transpose(), c_robust = G * robust * G.transpose();
  Vec3 inflate;
  for (int i = 0; i < 3; ++i) {
    inflate(i) = std::sqrt(std::max(1.0, c_robust(i, i) / c_model(i, i)));
  }
  out.covariance = inflate.asDiagonal() * c_model * inflate.asDiagonal();
  out.sigma_scale = scale * inflate.maxCoeff() * inflate.maxCoeff();
  const double nz = pl.n.z();
  const Vec3 g_range(1.0 / nz, (e1.dot(centroid) / nz) - pl.d * e1.z() / (nz * nz),
                     (e2.dot(centroid) / nz) - pl.d * e2.z() / (nz * nz));
  out.sigma_range_m =
      std::sqrt(std::max({0.0, g_range.dot(cov * g_range), g_range.dot(robust * g_range)}));
  const double max_var = settings_.max_tilt_sigma_rad * settings_.max_tilt_sigma_rad;
  // A strip a few noise widths across fits planes rotated about it equally well, and the
  // linearised covariance does not show it: refused by its shape.
  const bool wide = narrow_sd_m >= settings_.min_spread_to_rms * out.rms_m;
  out.status = wide && out.covariance(1, 1) <= max_var && out.covariance(2, 2) <= max_var
                   ? DeckPlaneStatus::kOk
                   : DeckPlaneStatus::kNoConsensus;
  if (out.ok() && (out.sigma_scale > settings_.max_sigma_scale ||
                   out.coherent_outliers > settings_.max_coherent_fraction * inliers)) {
    out.status = DeckPlaneStatus::kInconsistent;
  }
  return out;
}

}  // namespace deckhand::tof
