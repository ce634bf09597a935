#include "vision/moire/light_identify.h"

#include <algorithm>

#include "vision/moire/det_linalg.h"
#include "vision/moire/planar_pose.h"

namespace deckhand::moire {

namespace {

constexpr int kD = 3, kE = 4;      // light indices (A = 0 … E = 4) used by name below
constexpr int kMaxConsidered = 8;  // strongest blobs tried when there are more than five

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}
double dot2(const Vec2& a, const Vec2& b) {
  return a.x() * b.x() + a.y() * b.y();
}

// Positive winding B→C→D→E (convex) in image coordinates.
bool winds_positively(const Vec2& b, const Vec2& c, const Vec2& d, const Vec2& e) {
  return cross2(c - b, d - b) > 0 && cross2(d - c, e - c) > 0 && cross2(e - d, b - d) > 0 &&
         cross2(b - e, c - e) > 0;
}

struct TripleFit {
  int a = -1, b = -1, c = -1;
  double dist = 1e9;  // A's distance from line BC / |BC|
};

// The most collinear triple with a middle point, among `idx` (count points).
TripleFit best_triple(const std::array<Vec2, kLightCount>& n, const int* idx, int count) {
  TripleFit best;
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < count; ++j) {
      for (int m = 0; m < count; ++m) {
        if (i >= j || m == i || m == j) {
          continue;
        }
        const Vec2& e1 = n[static_cast<std::size_t>(idx[i])];
        const Vec2& e2 = n[static_cast<std::size_t>(idx[j])];
        const Vec2& p = n[static_cast<std::size_t>(idx[m])];
        const Vec2 d = e2 - e1;
        const double len2 = dot2(d, d);
        if (!(len2 > 0)) {
          continue;
        }
        const double t = dot2(p - e1, d) / len2;
        // A is 5/24 of the way from B in the plane; perspective moves it, but not past the middle.
        const bool near_e1 = t > 0.04 && t<0.46, near_e2 = t> 0.54 && t < 0.96;
        if (!near_e1 && !near_e2) {
          continue;
        }
        const double dist = det_abs(cross2(d, p - e1)) / len2;
        if (dist < best.dist) {
          best.dist = dist;
          best.a = idx[m];
          best.b = near_e1 ? idx[i] : idx[j];
          best.c = near_e1 ? idx[j] : idx[i];
        }
      }
    }
  }
  return best;
}

// Labels five points; order[k] = index into n of light k (A..E).
bool label_five(const std::array<Vec2, kLightCount>& n, const int* idx, double max_col,
                std::array<int, kLightCount>* order, double* score) {
  const TripleFit t = best_triple(n, idx, 5);
  if (t.a < 0 || t.dist > max_col) {
    return false;
  }
  int rest[2], nr = 0;
  for (int k = 0; k < 5; ++k) {
    if (idx[k] != t.a && idx[k] != t.b && idx[k] != t.c) {
      rest[nr++] = idx[k];
    }
  }
  const auto P = [&](int i) { return n[static_cast<std::size_t>(i)]; };
  for (int s = 0; s < 2; ++s) {
    const int d = rest[s], e = rest[1 - s];
    if (winds_positively(P(t.b), P(t.c), P(d), P(e))) {
      *order = {t.a, t.b, t.c, d, e};
      *score = t.dist;
      return true;
    }
  }
  return false;
}

// Four points, no history: A-B-C must be complete; the fourth is E when the right angle of
// the corner triangle is at B, D when it is at C.
bool label_four_from_line(const std::array<Vec2, kLightCount>& n, const int* idx, double max_col,
                          std::array<int, kLightCount>* order) {
  const TripleFit t = best_triple(n, idx, 4);
  if (t.a < 0 || t.dist > max_col) {
    return false;
  }
  int x = -1;
  for (int k = 0; k < 4; ++k) {
    if (idx[k] != t.a && idx[k] != t.b && idx[k] != t.c) {
      x = idx[k];
    }
  }
  const Vec2& b = n[static_cast<std::size_t>(t.b)];
  const Vec2& c = n[static_cast<std::size_t>(t.c)];
  const Vec2& p = n[static_cast<std::size_t>(x)];
  const Vec2 bc = c - b, bp = p - b, cb = b - c, cp = p - c;
  const double cos_b = det_abs(dot2(bc, bp)) / det_sqrt(dot2(bc, bc) * dot2(bp, bp));
  const double cos_c = det_abs(dot2(cb, cp)) / det_sqrt(dot2(cb, cb) * dot2(cp, cp));
  *order = {t.a, t.b, t.c, -1, -1};
  if (cos_b < cos_c) {
    (*order)[kE] = x;
    return cross2(c - b, p - b) > 0;
  }
  (*order)[kD] = x;
  return cross2(c - b, p - b) > 0;
}

// How far H ∝ [r1 r2 t] is from a calibrated camera's: columns 1 and 2 orthogonal, equal length.
double homography_inconsistency(const Mat3& H) {
  const Vec3 h1 = H.col(0), h2 = H.col(1);
  const double l1 = norm3(h1), l2 = norm3(h2);
  return det_abs(l1 - l2) / (0.5 * (l1 + l2)) + det_abs(dot3(h1, h2)) / (l1 * l2);
}

// RMS distance of the five from the homography that maps the layout onto them, and how far
// that homography is from one a calibrated camera can produce (columns 1 and 2 of
// H ∝ [r1 r2 t] are orthogonal and of equal length): a homography can shear a wrong set into
// place, a camera cannot.
double homography_rms(const std::array<Vec2, kLightCount>& layout,
                      const std::array<Vec2, kLightCount>& n, const std::array<int, kLightCount>& o,
                      double* inconsistency) {
  *inconsistency = 1e9;
  PlanarPoints pts;
  for (int k = 0; k < kLightCount; ++k) {
    pts.add(layout[static_cast<std::size_t>(k)],
            n[static_cast<std::size_t>(o[static_cast<std::size_t>(k)])]);
  }
  Mat3 H;
  if (!fit_homography(pts, &H)) {
    return 1e9;
  }
  *inconsistency = homography_inconsistency(H);
  double ss = 0;
  for (int k = 0; k < kLightCount; ++k) {
    const Vec2& L = layout[static_cast<std::size_t>(k)];
    const Vec3 p = mulv(H, Vec3(L.x(), L.y(), 1.0));
    if (!(p.z() > 0)) {
      return 1e9;
    }
    const Vec2 d = pts.image_n[static_cast<std::size_t>(k)] - Vec2(p.x() / p.z(), p.y() / p.z());
    ss += dot2(d, d);
  }
  return det_sqrt(ss / kLightCount);
}

}  // namespace

std::array<Vec2, kLightCount> light_layout(const MoireTarget& target) {
  std::array<Vec2, kLightCount> l{};
  for (int k = 0; k < kLightCount; ++k) {
    l[static_cast<std::size_t>(k)] = target.light("ABCDE"[k]).position_m;
  }
  return l;
}

bool identify_lights(std::span<const LightBlob> blobs, const CameraModel& camera,
                     const std::array<Vec2, kLightCount>& layout, const IdentifiedLights* previous,
                     const IdentifySettings& settings, IdentifiedLights* out) {
  *out = IdentifiedLights{};
  // Undistort the candidates (border-clipped blobs are not trusted for geometry).
  std::array<Vec2, kMaxConsidered> px{}, nn{};
  std::array<int, kMaxConsidered> src{};
  int m = 0;
  for (std::size_t i = 0; i < blobs.size() && m < kMaxConsidered; ++i) {
    if (blobs[i].touches_border) {
      continue;
    }
    const auto u = camera.undistort_pixel(blobs[i].centroid_px);
    if (!u) {
      continue;
    }
    px[static_cast<std::size_t>(m)] = blobs[i].centroid_px;
    nn[static_cast<std::size_t>(m)] = *u;
    src[static_cast<std::size_t>(m)] = static_cast<int>(i);
    ++m;
  }

  std::array<int, kLightCount> order{{-1, -1, -1, -1, -1}};
  bool found = false;
  const double max_rms_n = settings.max_fit_rms_px / camera.intrinsics().fx;
  if (m >= 5) {
    double best = 1e9;
    // Every 5-subset of the (at most 8) strongest candidates; fewest first is the common case.
    std::array<int, 5> c{{0, 1, 2, 3, 4}};
    while (true) {
      std::array<Vec2, kLightCount> pts{};
      int local[5];
      for (int k = 0; k < 5; ++k) {
        pts[static_cast<std::size_t>(k)] =
            nn[static_cast<std::size_t>(c[static_cast<std::size_t>(k)])];
        local[k] = k;
      }
      std::array<int, kLightCount> o{};
      double col = 0;
      if (label_five(pts, local, settings.max_collinearity, &o, &col)) {
        // A labelling is only as good as its fit to the layout: clutter can line up by chance,
        // it cannot also sit where a homography of the target puts it.
        double incons = 0;
        const double rms = homography_rms(layout, pts, o, &incons);
        // Rank by residual in pixels plus ~1 px per 5 % of inconsistency.
        const double score = rms * camera.intrinsics().fx + 20.0 * incons;
        if (score < best && rms < max_rms_n && incons < settings.max_inconsistency) {
          best = score;
          out->fit_rms_n = rms;
          out->collinearity = col;
          for (int k = 0; k < 5; ++k) {
            order[static_cast<std::size_t>(k)] =
                c[static_cast<std::size_t>(o[static_cast<std::size_t>(k)])];
          }
          found = true;
        }
      }
      // Next combination in lexicographic order.
      int k = 4;
      while (k >= 0 && c[static_cast<std::size_t>(k)] == m - 5 + k) {
        --k;
      }
      if (k < 0) {
        break;
      }
      ++c[static_cast<std::size_t>(k)];
      for (int j = k + 1; j < 5; ++j) {
        c[static_cast<std::size_t>(j)] = c[static_cast<std::size_t>(j - 1)] + 1;
      }
    }
  }
  if (!found && m >= 4 && previous != nullptr && previous->count >= 4) {
    // Continuity: closest (light, candidate) pairs inside the gate first, so a missing light's
    // old position cannot steal its neighbour's blob.
    struct Pair {
      double d2;
      int light, cand;
    };
    std::array<Pair, kLightCount * kMaxConsidered> pairs{};
    int np = 0;
    const double gate2 = settings.gate_px * settings.gate_px;
    for (int l = 0; l < kLightCount; ++l) {
      if (!previous->present[static_cast<std::size_t>(l)]) {
        continue;
      }
      for (int k = 0; k < m; ++k) {
        const Vec2 d =
            px[static_cast<std::size_t>(k)] - previous->pixel[static_cast<std::size_t>(l)];
        if (dot2(d, d) < gate2) {
          pairs[static_cast<std::size_t>(np++)] = {dot2(d, d), l, k};
        }
      }
    }
    std::sort(pairs.begin(), pairs.begin() + np, [](const Pair& a, const Pair& b) {
      return a.d2 != b.d2 ? a.d2 < b.d2
                          : (a.light != b.light ? a.light < b.light : a.cand < b.cand);
    });
    std::array<bool, kMaxConsidered> taken{};
    int matched = 0;
    for (int i2 = 0; i2 < np; ++i2) {
      const Pair& p = pairs[static_cast<std::size_t>(i2)];
      if (taken[static_cast<std::size_t>(p.cand)] ||
          order[static_cast<std::size_t>(p.light)] >= 0) {
        continue;
      }
      taken[static_cast<std::size_t>(p.cand)] = true;
      order[static_cast<std::size_t>(p.light)] = p.cand;
      ++matched;
    }
    // Certain only where the gate (the motion bound) holds one last position per candidate:
    // then no other light could have moved onto it.
    for (int l = 0; l < kLightCount && matched >= 4; ++l) {
      const int k = order[static_cast<std::size_t>(l)];
      if (k < 0) {
        continue;
      }
      int near = 0;
      for (int l2 = 0; l2 < kLightCount; ++l2) {
        if (previous->present[static_cast<std::size_t>(l2)]) {
          const Vec2 d =
              px[static_cast<std::size_t>(k)] - previous->pixel[static_cast<std::size_t>(l2)];
          near += dot2(d, d) < gate2 ? 1 : 0;
        }
      }
      if (near != 1) {
        matched = 0;
      }
    }
    found = matched >= 4;
    if (found && matched == 4) {
      // The frame's own check of carried labels: four points always fit a homography, but
      // only a right labelling fits one a calibrated camera can make.
      PlanarPoints pts;
      for (int l = 0; l < kLightCount; ++l) {
        const int k = order[static_cast<std::size_t>(l)];
        if (k >= 0) {
          pts.add(layout[static_cast<std::size_t>(l)], nn[static_cast<std::size_t>(k)]);
        }
      }
      Mat3 H;
      found = fit_homography(pts, &H) && homography_inconsistency(H) < settings.max_inconsistency;
    }
    out->from_history = found;
  }
  if (!found && m == 4) {
    const int local[4] = {0, 1, 2, 3};
    std::array<Vec2, kLightCount> pts{};
    for (int k = 0; k < 4; ++k) {
      pts[static_cast<std::size_t>(k)] = nn[static_cast<std::size_t>(k)];
    }
    found = label_four_from_line(pts, local, settings.max_collinearity, &order);
  }
  if (!found) {
    return false;
  }
  for (int l = 0; l < kLightCount; ++l) {
    const int k = order[static_cast<std::size_t>(l)];
    if (k < 0) {
      continue;
    }
    const auto kk = static_cast<std::size_t>(k);
    const auto ll = static_cast<std::size_t>(l);
    out->pixel[ll] = px[kk];
    out->normalized[ll] = nn[kk];
    out->present[ll] = true;
    out->blob_index[ll] = src[kk];
    ++out->count;
  }
  return out->count >= 4;
}

}  // namespace deckhand::moire
