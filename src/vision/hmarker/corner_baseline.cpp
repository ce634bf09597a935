#include "vision/hmarker/corner_baseline.h"

#include <algorithm>
#include <cmath>

namespace deckhand::hmarker {

namespace {

std::int32_t find_root(BoundedVector<std::int32_t>& parent, std::int32_t a) {
  while (parent[static_cast<std::size_t>(a)] != a) {
    parent[static_cast<std::size_t>(a)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
    a = parent[static_cast<std::size_t>(a)];
  }
  return a;
}

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

CornerBaseline::CornerBaseline(const CameraModel& camera, const HModel& model,
                               const CornerBaselineParams& params)
    : camera_(camera),
      model_(model),
      params_(params),
      labels_(camera.width(), camera.height()),
      parent_(static_cast<std::size_t>(camera.width()) * camera.height() / 2 + 1),
      area_(static_cast<std::size_t>(camera.width()) * camera.height() / 2 + 1),
      first_(static_cast<std::size_t>(camera.width()) * camera.height() / 2 + 1),
      box_(static_cast<std::size_t>(camera.width()) * camera.height() / 2 + 1),
      contour_(static_cast<std::size_t>(2 * (camera.width() + camera.height())) * 4),
      keep_(20000) {}

bool CornerBaseline::trace(int label, int sx, int sy) {
  // Moore-neighbour tracing of the outer border, clockwise in image coordinates, starting at
  // the component's raster-first pixel (its left neighbour is background).
  contour_.clear();
  const int W = labels_.width(), H = labels_.height();
  auto in = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < W && y < H && labels_.at(x, y) == label;
  };
  static constexpr int dx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
  static constexpr int dy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  int x = sx, y = sy, dir = 7;  // came from the west
  const int limit = static_cast<int>(contour_.capacity());
  for (int steps = 0; steps < limit; ++steps) {
    contour_.push_back(Vec2(x, y));
    int k = (dir + 6) % 8;  // start the scan left of the arrival direction
    bool moved = false;
    for (int i = 0; i < 8; ++i) {
      const int nd = (k + i) % 8;
      if (in(x + dx[nd], y + dy[nd])) {
        x += dx[nd];
        y += dy[nd];
        dir = nd;
        moved = true;
        break;
      }
    }
    if (!moved) {
      return false;  // single pixel
    }
    if (x == sx && y == sy && contour_.size() > 2) {
      return true;
    }
  }
  return false;
}

bool CornerBaseline::polygon(std::array<Vec2, 12>& corners) {
  const int n = static_cast<int>(contour_.size());
  if (n < 24) {
    return false;
  }
  // Work in ideal (undistorted) pixels: the H's edges are straight there.
  const Intrinsics& k = camera_.intrinsics();
  for (Vec2& p : contour_) {
    const auto u = camera_.undistort_pixel(p);
    if (!u) {
      return false;
    }
    p = {k.fx * u->x() + k.cx, k.fy * u->y() + k.cy};
  }
  double perim = 0;
  for (int i = 0; i < n; ++i) {
    perim +=
        (contour_[static_cast<std::size_t>((i + 1) % n)] - contour_[static_cast<std::size_t>(i)])
            .norm();
  }
  const double eps = std::max(1.0, params_.dp_epsilon_share * perim);
  // Douglas–Peucker on the closed contour, split at the point farthest from the start.
  int far = 0;
  for (int i = 1; i < n; ++i) {
    if ((contour_[static_cast<std::size_t>(i)] - contour_[0]).squaredNorm() >
        (contour_[static_cast<std::size_t>(far)] - contour_[0]).squaredNorm()) {
      far = i;
    }
  }
  keep_.clear();
  std::array<std::int32_t, 512> stack{};
  int sp = 0;
  auto run = [&](int a, int b) {  // indices, b may exceed n (wrap)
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
        const double dist = len > 0 ? std::abs(cross(d, P - A)) / len : (P - A).norm();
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
      } else {
        keep_.push_back(s % n);
      }
    }
  };
  run(0, far);
  run(far, n);
  std::sort(keep_.begin(), keep_.end());
  // The two split points are kept whatever they are; drop any kept vertex (those two included)
  // that lies within eps of the chord of its neighbours.
  for (bool changed = true; changed && keep_.size() > 3;) {
    changed = false;
    const std::size_t km = keep_.size();
    for (std::size_t i = 0; i < km; ++i) {
      const Vec2& A = contour_[static_cast<std::size_t>(keep_[(i + km - 1) % km])];
      const Vec2& P = contour_[static_cast<std::size_t>(keep_[i])];
      const Vec2& B = contour_[static_cast<std::size_t>(keep_[(i + 1) % km])];
      const double len = (B - A).norm();
      if (len > 0 && std::abs(cross(B - A, P - A)) / len < eps) {
        for (std::size_t j = i; j + 1 < km; ++j) {
          keep_[j] = keep_[j + 1];
        }
        keep_.pop_back();
        changed = true;
        break;
      }
    }
  }
  const int m = static_cast<int>(keep_.size());
  if (m != 12) {
    return false;
  }
  ++result_.twelve_gons;
  std::array<Vec2, 12> poly{};
  std::array<int, 12> idx{};
  for (int i = 0; i < 12; ++i) {
    idx[static_cast<std::size_t>(i)] = keep_[static_cast<std::size_t>(i)];
    poly[static_cast<std::size_t>(i)] =
        contour_[static_cast<std::size_t>(idx[static_cast<std::size_t>(i)])];
  }
  // Orientation of the model's walk (positive area).
  double area2 = 0;
  for (int i = 0; i < 12; ++i) {
    area2 += cross(poly[static_cast<std::size_t>(i)], poly[static_cast<std::size_t>((i + 1) % 12)]);
  }
  // Sharpen: each corner is the intersection of lines fitted to the contour runs on either side,
  // moved out by half a pixel: the contour runs through the centres of the boundary pixels, half
  // a pixel inside the threshold crossing.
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
      Vec2 v1{cxy, lam - cxx}, v2{lam - cyy, cxy};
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
    corners[static_cast<std::size_t>(i)] = std::abs(p.z()) > 1e-9
                                               ? Vec2(p.x() / p.z(), p.y() / p.z())
                                               : poly[static_cast<std::size_t>(i)];
  }
  return true;
}

void CornerBaseline::label(const ImageView& grey, const ThresholdResult& t) {
  const int W = std::min(grey.width, labels_.width()), H = std::min(grey.height, labels_.height());
  // Two-pass 4-connected labelling with union–find.
  parent_.clear();
  area_.clear();
  first_.clear();
  box_.clear();
  parent_.push_back(0);
  area_.push_back(0);
  first_.push_back(0);
  box_.push_back(PixelRect{});
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* row = grey.row(y);
    std::int32_t* lab = labels_.row(y);
    const std::int32_t* up = y > 0 ? labels_.row(y - 1) : nullptr;
    for (int x = 0; x < W; ++x) {
      if (!is_marker_class(row[x], t, model_.polarity)) {
        lab[x] = 0;
        continue;
      }
      const std::int32_t l = x > 0 ? lab[x - 1] : 0;
      const std::int32_t u = up ? up[x] : 0;
      if (l == 0 && u == 0) {
        const auto id = static_cast<std::int32_t>(parent_.size());
        if (!parent_.push_back(id)) {
          lab[x] = 0;
          continue;
        }
        area_.push_back(0);
        first_.push_back(y * W + x);
        box_.push_back(PixelRect{x, y, x + 1, y + 1});
        lab[x] = id;
      } else if (l != 0 && u != 0 && l != u) {
        const std::int32_t rl = find_root(parent_, l), ru = find_root(parent_, u);
        const std::int32_t r = std::min(rl, ru);
        parent_[static_cast<std::size_t>(std::max(rl, ru))] = r;
        lab[x] = r;
      } else {
        lab[x] = l != 0 ? l : u;
      }
    }
  }
  for (int y = 0; y < H; ++y) {
    std::int32_t* lab = labels_.row(y);
    for (int x = 0; x < W; ++x) {
      if (lab[x] != 0) {
        lab[x] = find_root(parent_, lab[x]);
        const auto r = static_cast<std::size_t>(lab[x]);
        ++area_[r];
        PixelRect& bb = box_[r];
        bb.x0 = std::min(bb.x0, x);
        bb.y0 = std::min(bb.y0, y);
        bb.x1 = std::max(bb.x1, x + 1);
        bb.y1 = std::max(bb.y1, y + 1);
      }
    }
  }
}

std::size_t CornerBaseline::blobs(const ImageView& grey, const ThresholdResult& t,
                                  BoundedVector<Blob>& out) {
  label(grey, t);
  out.clear();
  for (std::size_t id = 1; id < parent_.size(); ++id) {
    if (parent_[id] != static_cast<std::int32_t>(id)) {
      continue;
    }
    const Blob b{static_cast<std::int32_t>(id), area_[id], box_[id]};
    if (!out.push_back(b)) {
      std::size_t small = 0;  // full: keep the largest
      for (std::size_t i = 1; i < out.size(); ++i) {
        if (out[i].area < out[small].area) {
          small = i;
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

const CornerBaselineResult& CornerBaseline::detect(const ImageView& grey, const PnpPriors& priors) {
  result_ = CornerBaselineResult{};
  const int W = std::min(grey.width, labels_.width()), H = std::min(grey.height, labels_.height());
  result_.threshold =
      two_peak_threshold(grey, PixelRect::full(W, H), model_.polarity, params_.threshold);
  label(grey, result_.threshold);
  double best_rms = 1e9;
  for (std::size_t id = 1; id < parent_.size(); ++id) {
    if (parent_[id] != static_cast<std::int32_t>(id)) {
      continue;
    }
    ++result_.components;
    const int area = area_[id];
    if (area < params_.min_area_px || area > params_.max_area_px) {
      continue;
    }
    const int sx = first_[id] % W, sy = first_[id] / W;
    std::array<Vec2, 12> corners{};
    if (!trace(static_cast<int>(id), sx, sy) || !polygon(corners)) {
      continue;
    }
    // Orientation: the model walks counter-clockwise in (x, y); make the image polygon do the
    // same in (u, v), then find where vertex 0 sits from the convexity pattern.
    double area2 = 0;
    for (int i = 0; i < 12; ++i) {
      area2 += cross(corners[static_cast<std::size_t>(i)],
                     corners[static_cast<std::size_t>((i + 1) % 12)]);
    }
    if (area2 < 0) {
      std::reverse(corners.begin(), corners.end());
    }
    std::array<bool, 12> convex{};
    for (int i = 0; i < 12; ++i) {
      const Vec2& p = corners[static_cast<std::size_t>((i + 11) % 12)];
      const Vec2& c = corners[static_cast<std::size_t>(i)];
      const Vec2& q = corners[static_cast<std::size_t>((i + 1) % 12)];
      convex[static_cast<std::size_t>(i)] = cross(c - p, q - c) > 0;
    }
    std::array<bool, 12> want{};
    for (int i = 0; i < 12; ++i) {
      const Vec2& p = model_.vertex[static_cast<std::size_t>((i + 11) % 12)];
      const Vec2& c = model_.vertex[static_cast<std::size_t>(i)];
      const Vec2& q = model_.vertex[static_cast<std::size_t>((i + 1) % 12)];
      want[static_cast<std::size_t>(i)] = cross(c - p, q - c) > 0;
    }
    for (int off = 0; off < 6; ++off) {  // off and off + 6 are the half-turn twins
      bool match = true;
      for (int i = 0; i < 12 && match; ++i) {
        match =
            convex[static_cast<std::size_t>((i + off) % 12)] == want[static_cast<std::size_t>(i)];
      }
      if (!match) {
        continue;
      }
      std::array<Vec2, 12> px{}, xn{};
      const Intrinsics& k = camera_.intrinsics();
      for (int i = 0; i < 12; ++i) {
        const Vec2& c = corners[static_cast<std::size_t>((i + off) % 12)];
        xn[static_cast<std::size_t>(i)] = {(c.x() - k.cx) / k.fx, (c.y() - k.cy) / k.fy};
        px[static_cast<std::size_t>(i)] = camera_.normalized_to_pixel(
            camera_.distort_normalized(xn[static_cast<std::size_t>(i)]));
      }
      const PnpResult pnp = solve_planar_pnp(model_.vertex, xn, priors);
      const double fpx = camera_.intrinsics().fx;
      // A genuine H fits the model to about a pixel; other 12-gons with the same pattern don't.
      if (pnp.ok && pnp.pose.rms * fpx < 3.0 && pnp.pose.t_CT.z() > 0 && pnp.pose.rms < best_rms) {
        best_rms = pnp.pose.rms;
        result_.found = true;
        result_.vertices_px = px;
        result_.vertices_n = xn;
        result_.pnp = pnp;
      }
      break;
    }
  }
  return result_;
}

}  // namespace deckhand::hmarker
