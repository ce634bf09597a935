#include "vision/hmarker/h_contour.h"

#include <algorithm>
#include <cmath>

namespace deckhand::hmarker {

namespace {

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

std::int32_t root_of(BoundedVector<std::int32_t>& parent, std::int32_t a) {
  while (parent[static_cast<std::size_t>(a)] != a) {
    parent[static_cast<std::size_t>(a)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
    a = parent[static_cast<std::size_t>(a)];
  }
  return a;
}

// Distance of p from the segment a–b.
double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

}  // namespace

ContourCandidates::ContourCandidates(const CameraModel& camera, const HModel& model,
                                     const ContourParams& params)
    : camera_(camera),
      model_(model),
      params_(params),
      runs_(static_cast<std::size_t>(camera.width()) * camera.height() / 6 + 4096),
      parent_(static_cast<std::size_t>(camera.width()) * camera.height() / 6 + 4096),
      comps_(static_cast<std::size_t>(camera.width()) * camera.height() / 6 + 4096),
      order_(static_cast<std::size_t>(std::max(params.max_components, 1))),
      contour_(static_cast<std::size_t>(8 * (camera.width() + camera.height()))),
      keep_(4096) {
  const double lx = model.x_lines[3] - model.x_lines[0], wy = model.y_lines[3] - model.y_lines[0];
  fill_min_ = 1;
  fill_max_ = 0;
  for (int deg = 0; deg <= 90; deg += 5) {
    const double c = std::abs(std::cos(deg_to_rad(deg))), s = std::abs(std::sin(deg_to_rad(deg)));
    const double fill = model.paint_area_m2 / ((lx * c + wy * s) * (lx * s + wy * c));
    fill_min_ = std::min(fill_min_, fill);
    fill_max_ = std::max(fill_max_, fill);
  }
}

void ContourCandidates::label_runs(const ImageView& grey, const ThresholdResult& t, int W, int H) {
  runs_.clear();
  parent_.clear();
  const MarkerPolarity pol = model_.polarity;
  std::size_t prev_begin = 0, prev_end = 0;
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* row = grey.row(y);
    const std::size_t cur_begin = runs_.size();
    std::size_t p = prev_begin;
    int x = 0;
    while (x < W) {
      while (x < W && !is_marker_class(row[x], t, pol)) {
        ++x;
      }
      if (x >= W) {
        break;
      }
      const int x0 = x;
      while (x < W && is_marker_class(row[x], t, pol)) {
        ++x;
      }
      const int x1 = x;  // [x0, x1)
      if (runs_.full() || parent_.full()) {
        return;  // more runs than a real frame has: the rest of the frame stays unlabelled
      }
      const auto id = static_cast<std::int32_t>(parent_.size());
      parent_.push_back(id);
      Run r{x0, x1, y, id};
      // 8-connected: a run of the row above overlaps [x0 − 1, x1].
      while (p < prev_end && runs_[p].x1 < x0) {
        ++p;
      }
      for (std::size_t q = p; q < prev_end && runs_[q].x0 <= x1; ++q) {
        const std::int32_t a = root_of(parent_, runs_[q].label), b = root_of(parent_, r.label);
        if (a != b) {
          parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
        }
        r.label = std::min(a, b);
      }
      runs_.push_back(r);
    }
    prev_begin = cur_begin;
    prev_end = runs_.size();
  }
}

bool ContourCandidates::trace(const ImageView& grey, const ThresholdResult& t, int sx, int sy,
                              int W, int H) {
  // Moore-neighbour tracing of the outer border of the 8-connected region holding (sx, sy), its
  // raster-first pixel (nothing of it to the left or above).
  contour_.clear();
  const MarkerPolarity pol = model_.polarity;
  auto in = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < W && y < H && is_marker_class(grey.row(y)[x], t, pol);
  };
  static constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
  static constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  int x = sx, y = sy, dir = 7;
  const std::size_t limit = contour_.capacity();
  for (std::size_t steps = 0; steps < limit; ++steps) {
    contour_.push_back(Vec2(x, y));
    const int k = (dir + 6) % 8;
    bool moved = false;
    for (int i = 0; i < 8; ++i) {
      const int nd = (k + i) % 8;
      if (in(x + kDx[nd], y + kDy[nd])) {
        x += kDx[nd];
        y += kDy[nd];
        dir = nd;
        moved = true;
        break;
      }
    }
    if (!moved) {
      return false;
    }
    if (x == sx && y == sy && contour_.size() > 2) {
      return true;
    }
  }
  return false;
}

bool ContourCandidates::twelve_corners(std::array<Vec2, 12>& corners, double& size_px) {
  const int n = static_cast<int>(contour_.size());
  if (n < 40) {
    return false;
  }
  if (camera_.distortion().k1 != 0 || camera_.distortion().k2 != 0 ||
      camera_.distortion().p1 != 0 || camera_.distortion().p2 != 0 ||
      camera_.distortion().k3 != 0) {
    const Intrinsics& k = camera_.intrinsics();
    for (Vec2& p : contour_) {
      const auto u = camera_.undistort_pixel(p);
      if (!u) {
        return false;
      }
      p = {k.fx * u->x() + k.cx, k.fy * u->y() + k.cy};
    }
  }
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (const Vec2& p : contour_) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  size_px = std::max(x1 - x0, y1 - y0);
  // Douglas–Peucker with a small tolerance, split at the point farthest from the start.
  const double eps = std::max(0.9, 0.006 * size_px);
  int far = 0;
  for (int i = 1; i < n; ++i) {
    if ((contour_[static_cast<std::size_t>(i)] - contour_[0]).squaredNorm() >
        (contour_[static_cast<std::size_t>(far)] - contour_[0]).squaredNorm()) {
      far = i;
    }
  }
  keep_.clear();
  std::array<std::int32_t, 1024> stack{};
  int sp = 0;
  auto run = [&](int a, int b) {
    stack[static_cast<std::size_t>(sp++)] = a;
    stack[static_cast<std::size_t>(sp++)] = b;
    while (sp > 0) {
      const int e = stack[static_cast<std::size_t>(--sp)];
      const int s = stack[static_cast<std::size_t>(--sp)];
      const Vec2 A = contour_[static_cast<std::size_t>(s % n)];
      const Vec2 B = contour_[static_cast<std::size_t>(e % n)];
      const Vec2 d = B - A;
      const double len = d.norm();
      double best = -1;
      int bi = -1;
      for (int i = s + 1; i < e; ++i) {
        const Vec2 P = contour_[static_cast<std::size_t>(i % n)];
        const double dist = len > 0 ? std::abs(cross2(d, P - A)) / len : (P - A).norm();
        if (dist > best) {
          best = dist;
          bi = i;
        }
      }
      if (bi >= 0 && best > eps && sp + 4 <= static_cast<int>(stack.size())) {
        stack[static_cast<std::size_t>(sp++)] = bi;
        stack[static_cast<std::size_t>(sp++)] = e;
        stack[static_cast<std::size_t>(sp++)] = s;
        stack[static_cast<std::size_t>(sp++)] = bi;
      } else if (!keep_.push_back(s % n)) {
        return;
      }
    }
  };
  run(0, far);
  run(far, n);
  std::sort(keep_.begin(), keep_.end());
  if (keep_.size() < 12 || keep_.size() > 400) {
    return false;
  }
  // Reduce to 12: drop the vertex nearest the chord of its neighbours, one at a time.
  auto significance = [&](std::size_t i) {
    const std::size_t km = keep_.size();
    const Vec2& A = contour_[static_cast<std::size_t>(keep_[(i + km - 1) % km])];
    const Vec2& P = contour_[static_cast<std::size_t>(keep_[i])];
    const Vec2& B = contour_[static_cast<std::size_t>(keep_[(i + 1) % km])];
    const double len = (B - A).norm();
    return len > 0 ? std::abs(cross2(B - A, P - A)) / len : 0.0;
  };
  while (keep_.size() > 12) {
    std::size_t worst = 0;
    double w = 1e18;
    for (std::size_t i = 0; i < keep_.size(); ++i) {
      const double s = significance(i);
      if (s < w) {
        w = s;
        worst = i;
      }
    }
    for (std::size_t j = worst; j + 1 < keep_.size(); ++j) {
      keep_[j] = keep_[j + 1];
    }
    keep_.pop_back();
  }
  std::array<Vec2, 12> poly{};
  std::array<int, 12> idx{};
  for (int i = 0; i < 12; ++i) {
    idx[static_cast<std::size_t>(i)] = keep_[static_cast<std::size_t>(i)];
    poly[static_cast<std::size_t>(i)] =
        contour_[static_cast<std::size_t>(idx[static_cast<std::size_t>(i)])];
  }
  // Every border pixel near the 12-gon: an H, not a blob that happens to reduce to 12 corners.
  const double max_dev = 1.5 + params_.max_deviation_share * size_px;
  for (int i = 0; i < 12; ++i) {
    const int a = idx[static_cast<std::size_t>(i)];
    int b = idx[static_cast<std::size_t>((i + 1) % 12)];
    if (b <= a) {
      b += n;
    }
    const Vec2 A = poly[static_cast<std::size_t>(i)],
               B = poly[static_cast<std::size_t>((i + 1) % 12)];
    for (int q = a; q <= b; q += 2) {
      if (segment_distance(contour_[static_cast<std::size_t>(q % n)], A, B) > max_dev) {
        return false;
      }
    }
  }
  double area2 = 0;
  for (int i = 0; i < 12; ++i) {
    area2 +=
        cross2(poly[static_cast<std::size_t>(i)], poly[static_cast<std::size_t>((i + 1) % 12)]);
  }
  // Sharpen each corner: lines through the contour runs on either side, half a pixel outward.
  std::array<Vec3, 12> lines{};
  for (int i = 0; i < 12; ++i) {
    const int a = idx[static_cast<std::size_t>(i)];
    int b = idx[static_cast<std::size_t>((i + 1) % 12)];
    if (b <= a) {
      b += n;
    }
    const int trim = std::max(1, (b - a) / 6);
    double w = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (int q = a + trim; q <= b - trim; ++q) {
      const Vec2 P = contour_[static_cast<std::size_t>(q % n)];
      w += 1;
      sx += P.x();
      sy += P.y();
      sxx += P.x() * P.x();
      sxy += P.x() * P.y();
      syy += P.y() * P.y();
    }
    const Vec2 A = poly[static_cast<std::size_t>(i)],
               B = poly[static_cast<std::size_t>((i + 1) % 12)];
    Vec2 dir = (B - A).normalized();
    Vec2 c = 0.5 * (A + B);
    if (w >= 3) {
      c = {sx / w, sy / w};
      const double cxx = sxx / w - c.x() * c.x(), cxy = sxy / w - c.x() * c.y(),
                   cyy = syy / w - c.y() * c.y();
      const double half = 0.5 * (cxx - cyy);
      const double lam = 0.5 * (cxx + cyy) + std::sqrt(half * half + cxy * cxy);
      const Vec2 v1{cxy, lam - cxx}, v2{lam - cyy, cxy};
      const Vec2 v = v1.squaredNorm() > v2.squaredNorm() ? v1 : v2;
      if (v.squaredNorm() > 0) {
        dir = v.normalized();
      }
    }
    if (dir.dot(B - A) < 0) {
      dir = -dir;
    }
    const Vec2 out = area2 > 0 ? Vec2(dir.y(), -dir.x()) : Vec2(-dir.y(), dir.x());
    lines[static_cast<std::size_t>(i)] = Vec3(out.x(), out.y(), -out.dot(c) - 0.5);
  }
  for (int i = 0; i < 12; ++i) {
    const Vec3 p =
        lines[static_cast<std::size_t>((i + 11) % 12)].cross(lines[static_cast<std::size_t>(i)]);
    const Vec2 q = std::abs(p.z()) > 1e-9 ? Vec2(p.x() / p.z(), p.y() / p.z())
                                          : poly[static_cast<std::size_t>(i)];
    // A corner between two almost parallel runs flies off: keep the traced one.
    corners[static_cast<std::size_t>(i)] =
        (q - poly[static_cast<std::size_t>(i)]).norm() < 0.1 * size_px + 2
            ? q
            : poly[static_cast<std::size_t>(i)];
  }
  return true;
}

void ContourCandidates::collect_components() {
  // Components: area, box and raster-first pixel per root.
  comps_.clear();
  for (std::size_t i = 0; i < parent_.size(); ++i) {
    comps_.push_back(Component{});
  }
  for (const Run& r : runs_) {
    const auto root = static_cast<std::size_t>(root_of(parent_, r.label));
    Component& c = comps_[root];
    if (c.area == 0) {
      c.box = {r.x0, r.y, r.x1, r.y + 1};
      c.sx = r.x0;
      c.sy = r.y;
    } else {
      c.box.x0 = std::min(c.box.x0, r.x0);
      c.box.x1 = std::max(c.box.x1, r.x1);
      c.box.y1 = std::max(c.box.y1, r.y + 1);
    }
    c.area += r.x1 - r.x0;
  }
}

std::size_t ContourCandidates::blobs(const ImageView& grey, const ThresholdResult& t,
                                     BoundedVector<Blob>& out) {
  out.clear();
  const int W = std::min(grey.width, camera_.width()), H = std::min(grey.height, camera_.height());
  label_runs(grey, t, W, H);
  collect_components();
  for (std::size_t i = 0; i < comps_.size(); ++i) {
    const Component& c = comps_[i];
    if (c.area == 0 || parent_[i] != static_cast<std::int32_t>(i)) {
      continue;
    }
    const Blob b{static_cast<std::int32_t>(i), c.area, c.box};
    if (!out.push_back(b)) {
      std::size_t small = 0;  // full: keep the largest
      for (std::size_t k = 1; k < out.size(); ++k) {
        if (out[k].area < out[small].area) {
          small = k;
        }
      }
      if (b.area > out[small].area) {
        out[small] = b;
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const Blob& x, const Blob& y) {
    return x.area > y.area || (x.area == y.area && x.label < y.label);
  });
  return out.size();
}

std::size_t ContourCandidates::find(const ImageView& grey, const ThresholdResult& t,
                                    BoundedVector<HCandidate>& out) {
  out.clear();
  stats_ = {};
  if (!params_.enabled || t.method == ThresholdMethod::kFlat) {
    return 0;
  }
  const int W = std::min(grey.width, camera_.width()), H = std::min(grey.height, camera_.height());
  label_runs(grey, t, W, H);
  collect_components();
  // The largest plausible components.
  order_.clear();
  for (std::size_t i = 0; i < comps_.size(); ++i) {
    const Component& c = comps_[i];
    if (c.area == 0 || parent_[i] != static_cast<std::int32_t>(i)) {
      continue;
    }
    ++stats_.components;
    const int side = std::max(c.box.width(), c.box.height());
    if (side < params_.min_side_px || c.box.x0 <= 0 || c.box.y0 <= 0 || c.box.x1 >= W ||
        c.box.y1 >= H) {
      continue;
    }
    const double fill = double(c.area) / (double(c.box.width()) * c.box.height());
    if (fill < params_.fill_low * fill_min_ || fill > params_.fill_high * fill_max_) {
      continue;
    }
    ++stats_.plausible;
    const auto id = static_cast<std::int32_t>(i);
    if (!order_.push_back(id)) {
      std::size_t small = 0;
      for (std::size_t k = 1; k < order_.size(); ++k) {
        if (comps_[static_cast<std::size_t>(order_[k])].area <
            comps_[static_cast<std::size_t>(order_[small])].area) {
          small = k;
        }
      }
      if (c.area > comps_[static_cast<std::size_t>(order_[small])].area) {
        order_[small] = id;
      }
    }
  }
  std::sort(order_.begin(), order_.end(), [&](std::int32_t a, std::int32_t b) {
    const int aa = comps_[static_cast<std::size_t>(a)].area,
              ab = comps_[static_cast<std::size_t>(b)].area;
    return aa > ab || (aa == ab && a < b);
  });
  // The model's turning pattern (convex / concave at each vertex of its walk).
  std::array<bool, 12> want{};
  for (int i = 0; i < 12; ++i) {
    const Vec2& p = model_.vertex[static_cast<std::size_t>((i + 11) % 12)];
    const Vec2& c = model_.vertex[static_cast<std::size_t>(i)];
    const Vec2& q = model_.vertex[static_cast<std::size_t>((i + 1) % 12)];
    want[static_cast<std::size_t>(i)] = cross2(c - p, q - c) > 0;
  }
  for (const std::int32_t id : order_) {
    const Component& c = comps_[static_cast<std::size_t>(id)];
    ++stats_.traced;
    std::array<Vec2, 12> corners{};
    double size_px = 0;
    if (!trace(grey, t, c.sx, c.sy, W, H) || !twelve_corners(corners, size_px)) {
      continue;
    }
    ++stats_.twelve_gons;
    double area2 = 0;
    for (int i = 0; i < 12; ++i) {
      area2 += cross2(corners[static_cast<std::size_t>(i)],
                      corners[static_cast<std::size_t>((i + 1) % 12)]);
    }
    // The model walks with positive area in (x, y); the image sees it mirrored by nothing (a
    // camera above the deck), so the image polygon must walk the same way.
    if (area2 < 0) {
      std::reverse(corners.begin(), corners.end());
    }
    std::array<bool, 12> convex{};
    for (int i = 0; i < 12; ++i) {
      const Vec2& p = corners[static_cast<std::size_t>((i + 11) % 12)];
      const Vec2& v = corners[static_cast<std::size_t>(i)];
      const Vec2& q = corners[static_cast<std::size_t>((i + 1) % 12)];
      convex[static_cast<std::size_t>(i)] = cross2(v - p, q - v) > 0;
    }
    for (int off = 0; off < 6; ++off) {  // off and off + 6: the half-turn twins
      bool match = true;
      for (int i = 0; i < 12 && match; ++i) {
        match =
            convex[static_cast<std::size_t>((i + off) % 12)] == want[static_cast<std::size_t>(i)];
      }
      if (!match) {
        continue;
      }
      HCandidate cand;
      std::array<PointConstraint, 12> pc{};
      for (int i = 0; i < 12; ++i) {
        cand.vertices[static_cast<std::size_t>(i)] =
            corners[static_cast<std::size_t>((i + off) % 12)];
        pc[static_cast<std::size_t>(i)] = {model_.vertex[static_cast<std::size_t>(i)],
                                           cand.vertices[static_cast<std::size_t>(i)], 1.0};
      }
      if (!homography_from_constraints({}, pc, cand.H)) {
        break;
      }
      cand.line_seen.fill(true);
      cand.lines_seen = 8;
      cand.support = 1;
      cand.assigned_px = size_px;
      cand.perpendicular_junctions = 12;
      out.push_back(cand);
      break;
    }
    if (out.full()) {
      break;
    }
  }
  return out.size();
}

}  // namespace deckhand::hmarker
