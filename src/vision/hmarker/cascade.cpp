#include "vision/hmarker/cascade.h"

#include <algorithm>
#include <cmath>

namespace deckhand::hmarker {

FeaturePoint feature_point(const IdealSegment& s) noexcept {
  FeaturePoint f;
  f.mid = s.mid();
  const double dx = s.b.x() - s.a.x(), dy = s.b.y() - s.a.y();
  f.slope = std::abs(dx) > 1e-12 ? dy / dx : 1e9;
  f.length = std::sqrt(dx * dx + dy * dy);
  return f;
}

Cascade::Cascade(int width, int height, const CascadeParams& params)
    : width_(width), height_(height), params_(params), cell_head_(16384) {}

std::size_t Cascade::dbscan(std::span<const FeaturePoint> pts, double eps) {
  const std::size_t n = std::min(pts.size(), kMaxPoints);
  n_points_ = n;
  eps = std::max(eps, 1.0);
  // Uniform grid of eps-sized cells over the (slightly padded) image.
  const double pad = 64;
  const int gw = static_cast<int>((width_ + 2 * pad) / eps) + 1;
  const int gh = static_cast<int>((height_ + 2 * pad) / eps) + 1;
  const std::size_t cells = static_cast<std::size_t>(gw) * gh;
  if (cells > cell_head_.capacity()) {
    return 0;  // eps too small for the grid: treated as "no clusters"
  }
  cell_head_.clear();
  for (std::size_t c = 0; c < cells; ++c) {
    cell_head_.push_back(-1);
  }
  auto cell_of = [&](const Vec2& p, int& cx, int& cy) {
    cx = std::clamp(static_cast<int>((p.x() + pad) / eps), 0, gw - 1);
    cy = std::clamp(static_cast<int>((p.y() + pad) / eps), 0, gh - 1);
  };
  for (std::size_t i = n; i-- > 0;) {
    int cx, cy;
    cell_of(pts[i].mid, cx, cy);
    const std::size_t c = static_cast<std::size_t>(cy) * gw + cx;
    next_[i] = cell_head_[c];
    cell_head_[c] = static_cast<std::int32_t>(i);
  }
  const double eps2 = eps * eps;
  auto for_neighbours = [&](std::size_t i, auto&& fn) {
    int cx, cy;
    cell_of(pts[i].mid, cx, cy);
    for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, gh - 1); ++y) {
      for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, gw - 1); ++x) {
        for (std::int32_t j = cell_head_[static_cast<std::size_t>(y) * gw + x]; j >= 0;
             j = next_[static_cast<std::size_t>(j)]) {
          if ((pts[static_cast<std::size_t>(j)].mid - pts[i].mid).squaredNorm() <= eps2) {
            fn(static_cast<std::size_t>(j));
          }
        }
      }
    }
  };
  auto neighbour_count = [&](std::size_t i) {
    int c = 0;
    for_neighbours(i, [&](std::size_t) { ++c; });
    return c;
  };
  constexpr std::int32_t kUnvisited = -2, kNoise = -1;
  std::fill_n(labels_.begin(), n, kUnvisited);
  std::int32_t cluster = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (labels_[i] != kUnvisited) {
      continue;
    }
    if (neighbour_count(i) < params_.min_pts) {
      labels_[i] = kNoise;
      continue;
    }
    std::size_t head = 0, tail = 0;
    labels_[i] = cluster;
    queue_[tail++] = static_cast<std::int32_t>(i);
    while (head < tail) {
      const std::size_t p = static_cast<std::size_t>(queue_[head++]);
      if (neighbour_count(p) < params_.min_pts) {
        continue;  // border point: in the cluster, does not expand it
      }
      for_neighbours(p, [&](std::size_t j) {
        if (labels_[j] == kUnvisited || labels_[j] == kNoise) {
          if (labels_[j] == kUnvisited && tail < kMaxPoints) {
            queue_[tail++] = static_cast<std::int32_t>(j);
          }
          labels_[j] = cluster;
        }
      });
    }
    ++cluster;
  }
  return static_cast<std::size_t>(cluster);
}

void Cascade::run_one(std::span<const FeaturePoint> pts, const ImageView& grey,
                      const ThresholdResult& global, MarkerPolarity polarity, double h,
                      BoundedVector<ClusterCandidate>& out) {
  const std::size_t nc = dbscan(pts, params_.eps_px(h));
  stats_.clusters += static_cast<std::uint32_t>(nc);
  const double want = params_.points(h);
  const double side = std::max(16.0, params_.roi_px(h));
  for (std::size_t c = 0; c < nc; ++c) {
    ClusterCandidate cand;
    cand.altitude_m = h;
    Vec2 sum = Vec2::Zero();
    for (std::size_t i = 0; i < n_points_; ++i) {
      if (labels_[i] == static_cast<std::int32_t>(c)) {
        ++cand.points;
        sum += pts[i].mid;
      }
    }
    // Layer 1: feature-point count for this altitude.
    if (std::abs(cand.points - want) > params_.points_delta) {
      continue;
    }
    cand.layer = 1;
    ++stats_.passed[1];
    cand.centre = sum / cand.points;
    const int half = static_cast<int>(side / 2);
    cand.roi = {static_cast<int>(cand.centre.x()) - half, static_cast<int>(cand.centre.y()) - half,
                static_cast<int>(cand.centre.x()) + half, static_cast<int>(cand.centre.y()) + half};
    // Layer 2: marker-class share in the ROI (ideal-pixel ROI used on the raw image: the
    // distortion only shifts it by a few pixels, which a share does not notice).
    const PixelRect r = cand.roi.clipped(grey.width, grey.height);
    if (r.width() < 4 || r.height() < 4) {
      continue;
    }
    ThresholdResult thr = global;
    if (params_.local_threshold) {
      thr = two_peak_threshold(grey, r, polarity, {});
    }
    std::uint32_t white = 0, total = 0;
    for (int y = r.y0; y < r.y1; y += 2) {
      const std::uint8_t* row = grey.row(y);
      for (int x = r.x0; x < r.x1; x += 2) {
        white += is_marker_class(row[x], thr, polarity);
        ++total;
      }
    }
    cand.white_ratio = total ? double(white) / total : 0;
    if (std::abs(cand.white_ratio - params_.white_ratio) > params_.white_delta) {
      continue;
    }
    cand.layer = 2;
    ++stats_.passed[2];
    // Layer 3: the cluster's segments lie in the ROI.
    int inside = 0;
    for (std::size_t i = 0; i < n_points_; ++i) {
      if (labels_[i] == static_cast<std::int32_t>(c) &&
          cand.roi.contains(pts[i].mid.x(), pts[i].mid.y())) {
        ++inside;
      }
    }
    cand.in_roi_share = double(inside) / cand.points;
    if (cand.in_roi_share < params_.in_roi_share) {
      continue;
    }
    cand.layer = 3;
    ++stats_.passed[3];
    // Deduplicate across altitude hypotheses: same place, keep the first.
    bool dup = false;
    for (const auto& o : out) {
      dup |= (o.centre - cand.centre).norm() < 0.25 * side;
    }
    if (!dup) {
      out.push_back(cand);
    }
  }
}

std::size_t Cascade::run(std::span<const FeaturePoint> pts, const ImageView& grey,
                         const ThresholdResult& global, MarkerPolarity polarity, double altitude_m,
                         BoundedVector<ClusterCandidate>& out) {
  out.clear();
  stats_ = {};
  if (altitude_m > 0) {
    run_one(pts, grey, global, polarity, altitude_m, out);
  } else {
    for (int i = 0; i < params_.n_hypotheses; ++i) {
      run_one(pts, grey, global, polarity,
              params_.altitude_hypotheses_m[static_cast<std::size_t>(i)], out);
    }
  }
  return out.size();
}

}  // namespace deckhand::hmarker
