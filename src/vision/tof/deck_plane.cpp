#include "vision/tof/deck_plane.h"

#include <Eigen/Eigenvalues>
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
  }
  return "?";
}

struct DeckPlaneFitter::Buffers {
  // Per pixel: point = value × ray; radial distance = value × radial_per_value (0: no ray).
  std::vector<Vec3> ray;
  std::vector<double> radial_per_value;
  // Per valid point of the current frame.
  std::vector<Vec3> points;
  std::vector<double> sigma_m;  // inlier band unit: σ(d) along the ray plus one count
  std::vector<int> subset;
};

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
  Vec3 n = Vec3::UnitZ();
  double d = 0.0;
  double distance(const Vec3& p) const noexcept { return n.dot(p) - d; }
};

// Faces the plane's normal away from the camera at D's origin, so that d > 0.
Plane oriented(const Vec3& n, double d) noexcept {
  return d < 0.0 ? Plane{-n, -d} : Plane{n, d};
}

}  // namespace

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
  buf_->subset.resize(static_cast<std::size_t>(std::max(3, settings_.ransac_subset)));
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
      if (paint != nullptr && paint->covers(p)) {
        continue;
      }
      const double radial = value * b.radial_per_value[i];
      b.points[static_cast<std::size_t>(n)] = p;
      b.sigma_m[static_cast<std::size_t>(n)] =
          depth_.noise_sigma_m(radial) + depth_.scale_m * b.radial_per_value[i];
      ++n;
    }
  }
  out.valid_points = n;
  if (n < std::max(3, settings_.min_points)) {
    out.status = DeckPlaneStatus::kTooFewPoints;
    return out;
  }
  const auto P = [&](int k) -> const Vec3& { return b.points[static_cast<std::size_t>(k)]; };
  const auto band = [&](int k) {
    return settings_.inlier_sigmas * b.sigma_m[static_cast<std::size_t>(k)];
  };

  // ---- RANSAC on a subset --------------------------------------------------------------------
  const int m_sub = std::min(n, static_cast<int>(b.subset.size()));
  for (int k = 0; k < m_sub; ++k) {
    b.subset[static_cast<std::size_t>(k)] = n <= m_sub ? k : draw(rng_, n);
  }
  const auto S = [&](int k) { return b.subset[static_cast<std::size_t>(k)]; };
  Plane best;
  int best_count = 0;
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
    const Plane pl = oriented(nn, nn.dot(P(ia)));
    int count = 0;
    for (int k = 0; k < m_sub; ++k) {
      count += std::abs(pl.distance(P(S(k)))) <= band(S(k)) ? 1 : 0;
    }
    if (count > best_count) {
      best_count = count;
      best = pl;
    }
  }
  if (best_count < 3) {
    out.status = DeckPlaneStatus::kNoConsensus;
    return out;
  }

  // ---- weighted total least squares, re-selecting the inliers --------------------------------
  Plane pl = best;
  Vec3 centroid = Vec3::Zero();
  int inliers = 0;
  double narrow_sd_m = 0.0;  // the inliers' spread along their narrower in-plane axis
  for (int pass = 0; pass < std::max(1, settings_.refine_passes); ++pass) {
    const Vec3 ref = pl.d * pl.n;  // centring point: keeps the sums well conditioned
    double sw = 0.0;
    Vec3 s1 = Vec3::Zero();
    Mat3 s2 = Mat3::Zero();
    inliers = 0;
    for (int k = 0; k < n; ++k) {
      if (std::abs(pl.distance(P(k))) > band(k)) {
        continue;
      }
      const double sg = b.sigma_m[static_cast<std::size_t>(k)];
      const double wt = 1.0 / (sg * sg);
      const Vec3 q = P(k) - ref;
      sw += wt;
      s1 += wt * q;
      s2 += wt * q * q.transpose();
      ++inliers;
    }
    if (inliers < 3) {
      out.status = DeckPlaneStatus::kNoConsensus;
      return out;
    }
    const Vec3 mean = s1 / sw;
    const Mat3 scatter = s2 - sw * mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Mat3> es(scatter);
    const Vec3 nn = es.eigenvectors().col(0).normalized();
    narrow_sd_m = std::sqrt(std::max(0.0, es.eigenvalues()(1)) / sw);
    centroid = ref + mean;
    pl = oriented(nn, nn.dot(centroid));
  }

  // ---- final inliers, residuals and the information matrix -----------------------------------
  const Vec3 e1 = (std::abs(pl.n.x()) < 0.9 ? pl.n.cross(Vec3::UnitX()) : pl.n.cross(Vec3::UnitY()))
                      .normalized();
  const Vec3 e2 = pl.n.cross(e1);
  Mat3 info = Mat3::Zero();
  double chi2 = 0.0, sum_r2 = 0.0;
  inliers = 0;
  for (int k = 0; k < n; ++k) {
    const double r = pl.distance(P(k));
    if (std::abs(r) > band(k)) {
      continue;
    }
    const double sg = b.sigma_m[static_cast<std::size_t>(k)];
    const double wt = 1.0 / (sg * sg);
    const Vec3 q = P(k) - centroid;
    const Vec3 g(1.0, -e1.dot(q), -e2.dot(q));  // ∂r/∂(offset at the centroid, tilt e1, tilt e2)
    info += wt * g * g.transpose();
    chi2 += wt * r * r;
    sum_r2 += r * r;
    ++inliers;
  }
  out.inliers = inliers;
  out.rms_m = inliers > 0 ? std::sqrt(sum_r2 / inliers) : 0.0;
  out.normal_D = pl.n;
  out.distance_D_m = pl.d;
  if (inliers < 4 || inliers < settings_.min_inlier_fraction * n || pl.n.z() < 0.05 ||
      info.determinant() <= 0.0) {
    out.status = DeckPlaneStatus::kNoConsensus;
    return out;
  }
  const double scale = std::max(1.0, chi2 / (inliers - 3));
  const Mat3 cov = info.inverse() * scale;  // of (δ offset at centroid, tilt a, tilt b)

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
  out.covariance = G * cov * G.transpose();
  const double nz = pl.n.z();
  const Vec3 g_range(1.0 / nz, (e1.dot(centroid) / nz) - pl.d * e1.z() / (nz * nz),
                     (e2.dot(centroid) / nz) - pl.d * e2.z() / (nz * nz));
  out.sigma_range_m = std::sqrt(std::max(0.0, g_range.dot(cov * g_range)));
  const double max_var = settings_.max_tilt_sigma_rad * settings_.max_tilt_sigma_rad;
  // A strip a few noise widths across fits planes rotated about it equally well, and the
  // linearised covariance does not show it: refused by its shape.
  const bool wide = narrow_sd_m >= settings_.min_spread_to_rms * out.rms_m;
  out.status = wide && out.covariance(1, 1) <= max_var && out.covariance(2, 2) <= max_var
                   ? DeckPlaneStatus::kOk
                   : DeckPlaneStatus::kNoConsensus;
  return out;
}

}  // namespace deckhand::tof
