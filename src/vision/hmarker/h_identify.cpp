#include "vision/hmarker/h_identify.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace deckhand::hmarker {

namespace {

constexpr double kPiD = 3.14159265358979323846;

Vec2 dehomog(const Vec3& v) {
  return {v.x() / v.z(), v.y() / v.z()};
}
Vec2 map(const Mat3& H, const Vec2& p) {
  return dehomog(H * Vec3(p.x(), p.y(), 1.0));
}

// Image scale (pixels per metre) of H at plane point p.
double local_scale(const Mat3& H, const Vec2& p) {
  const Vec2 a = map(H, p), bx = map(H, p + Vec2(1e-3, 0)), by = map(H, p + Vec2(0, 1e-3));
  const double det = (bx - a).x() * (by - a).y() - (bx - a).y() * (by - a).x();
  return std::sqrt(std::abs(det)) / 1e-3;
}

// Expected polarity of the light side for line i of a family, as the sign along +y (y lines)
// or +x (x lines), for light-on-dark paint.
int inward_sign_y(int i) {
  return (i == 0 || i == 2) ? +1 : -1;
}
int inward_sign_x(int i) {
  return (i == 0 || i == 1) ? +1 : -1;
}

// Overlap of [lo, hi] with the spans where line i of a family carries outline edges.
double span_overlap(const HModel& m, bool along_x, int i, double lo, double hi, double margin) {
  auto ov = [&](double a, double b) {
    return std::max(0.0, std::min(hi, b + margin) - std::max(lo, a - margin));
  };
  const double L = m.x_lines[3], C = m.x_lines[2], W = m.y_lines[3], I = m.y_lines[2];
  if (along_x) {
    if (i == 0 || i == 3) {
      return ov(-L, L);
    }
    return ov(-L, -C) + ov(C, L);
  }
  if (i == 1 || i == 2) {
    return ov(-I, I);
  }
  return ov(-W, -I) + ov(I, W);
}

}  // namespace

bool homography_from_constraints(std::span<const LinePointConstraint> lines,
                                 std::span<const PointConstraint> points, Mat3& H) {
  const std::size_t n = lines.size() + points.size();
  if (n < 5) {
    return false;
  }
  // Normalise the image points (Hartley) and the plane (fixed scale from the points' spread).
  Vec2 c = Vec2::Zero();
  for (const auto& l : lines) {
    c += l.image_point;
  }
  for (const auto& p : points) {
    c += p.image_point;
  }
  c /= double(n);
  double d = 0;
  for (const auto& l : lines) {
    d += (l.image_point - c).norm();
  }
  for (const auto& p : points) {
    d += (p.image_point - c).norm();
  }
  d /= double(n);
  const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
  Mat3 T;
  T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  const double k = 10.0;  // plane metres → ~unit
  Mat3 S = Mat3::Identity();
  S(0, 0) = S(1, 1) = k;
  const Mat3 S_invT = S.inverse().transpose();
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (const auto& l : lines) {
    const Vec3 lp = S_invT * l.plane_line;
    const Vec3 p = T * Vec3(l.image_point.x(), l.image_point.y(), 1.0);
    Eigen::Matrix<double, 9, 1> r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        r(3 * i + j) = lp(i) * p(j);
      }
    }
    AtA += r * r.transpose();
  }
  for (const auto& q : points) {
    const Vec2 X = k * q.plane_point;
    const Vec3 p = T * Vec3(q.image_point.x(), q.image_point.y(), 1.0);
    Eigen::Matrix<double, 9, 1> r1 = Eigen::Matrix<double, 9, 1>::Zero(), r2 = r1;
    for (int j = 0; j < 3; ++j) {
      r1(3 * 2 + j) = X.y() * p(j);
      r1(3 * 1 + j) = -p(j);
      r2(3 * 0 + j) = p(j);
      r2(3 * 2 + j) = -X.x() * p(j);
    }
    AtA += q.weight * (r1 * r1.transpose() + r2 * r2.transpose());
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(AtA);
  if (es.info() != Eigen::Success) {
    return false;
  }
  const Eigen::Matrix<double, 9, 1> g = es.eigenvectors().col(0);
  Mat3 Gn;
  Gn << g(0), g(1), g(2), g(3), g(4), g(5), g(6), g(7), g(8);
  const Mat3 G = S.inverse() * Gn * T;  // image → plane
  Eigen::FullPivLU<Mat3> lu(G);
  if (!lu.isInvertible()) {
    return false;
  }
  H = lu.inverse();
  if (!(std::abs(H(2, 2)) > 1e-300)) {
    return false;
  }
  H /= H(2, 2);
  return H.allFinite();
}

HIdentifier::HIdentifier(const HModel& model, const IdentifyParams& params)
    : model_(model), params_(params) {}

bool HIdentifier::assign(std::span<const IdealSegment> segs, const Mat3& H, double tol_px,
                         int& n_assigned) {
  n_assigned_ = 0;
  Eigen::FullPivLU<Mat3> lu(H);
  if (!lu.isInvertible()) {
    return false;
  }
  const Mat3 G = lu.inverse();
  const double scale = local_scale(H, Vec2::Zero());
  if (!(scale > 0)) {
    return false;
  }
  const double tol_m = tol_px / scale;
  const double tan_tol = std::tan(12.0 * kPiD / 180.0);
  const double sgn = model_.paint_sign();
  for (std::size_t k = 0; k < segs.size() && k < kMaxSegments; ++k) {
    const IdealSegment& s = segs[k];
    if (s.length < params_.min_segment_px) {
      continue;
    }
    const Vec3 A3 = G * Vec3(s.a.x(), s.a.y(), 1), B3 = G * Vec3(s.b.x(), s.b.y(), 1);
    if (!(A3.z() * B3.z() > 0)) {
      continue;
    }
    const Vec2 A = dehomog(A3), B = dehomog(B3);
    const Vec2 D = B - A;
    const double len_m = D.norm();
    if (!(len_m > 0)) {
      continue;
    }
    const Vec2 M = map(G, s.mid());
    const Vec2 N = map(G, s.mid() + s.normal) - M;  // light side direction on the plane
    int best_line = -1;
    double best_off = 1e9;
    if (std::abs(D.y()) <= tan_tol * std::abs(D.x())) {
      for (int i = 0; i < 4; ++i) {
        const double yi = model_.y_lines[static_cast<std::size_t>(i)];
        const double off = std::max(std::abs(A.y() - yi), std::abs(B.y() - yi));
        if (off <= tol_m && off < best_off && sgn * N.y() * inward_sign_y(i) > 0 &&
            span_overlap(model_, true, i, std::min(A.x(), B.x()), std::max(A.x(), B.x()), tol_m) >=
                0.6 * len_m) {
          best_off = off;
          best_line = i;
        }
      }
    } else if (std::abs(D.x()) <= tan_tol * std::abs(D.y())) {
      for (int i = 0; i < 4; ++i) {
        const double xi = model_.x_lines[static_cast<std::size_t>(i)];
        const double off = std::max(std::abs(A.x() - xi), std::abs(B.x() - xi));
        if (off <= tol_m && off < best_off && sgn * N.x() * inward_sign_x(i) > 0 &&
            span_overlap(model_, false, i, std::min(A.y(), B.y()), std::max(A.y(), B.y()), tol_m) >=
                0.6 * len_m) {
          best_off = off;
          best_line = 4 + i;
        }
      }
    }
    if (best_line >= 0) {
      assigned_[static_cast<std::size_t>(n_assigned_++)] = {static_cast<std::int16_t>(k),
                                                            static_cast<std::int8_t>(best_line)};
    }
  }
  n_assigned = n_assigned_;
  return true;
}

bool HIdentifier::fit(std::span<const IdealSegment> segs, const Mat3& H0, HCandidate& out) {
  Mat3 H = H0;
  const double size_px = local_scale(H0, Vec2::Zero()) * model_.length_m;
  const double tols[3] = {std::max(8.0, 0.06 * size_px), std::max(4.0, 0.03 * size_px), 2.5};
  auto& lc_buf = line_constraints_;
  auto& pc_buf = point_constraints_;
  int n = 0;
  for (double tol : tols) {
    if (!assign(segs, H, tol, n) || n < 3) {
      return false;
    }
    std::size_t nl = 0, np = 0;
    std::array<bool, 8> used{};
    for (int k = 0; k < n_assigned_; ++k) {
      const auto& as = assigned_[static_cast<std::size_t>(k)];
      const IdealSegment& s = segs[static_cast<std::size_t>(as.seg)];
      const bool along_x = as.line < 4;
      const Vec3 l = model_.plane_line(along_x, along_x ? as.line : as.line - 4);
      used[static_cast<std::size_t>(static_cast<unsigned char>(as.line))] = true;
      lc_buf[nl++] = {l, s.a};
      lc_buf[nl++] = {l, s.b};
    }
    int ny = 0, nx = 0;
    for (int i = 0; i < 4; ++i) {
      ny += used[static_cast<std::size_t>(i)];
      nx += used[static_cast<std::size_t>(4 + i)];
    }
    if (ny < 2) {
      return false;
    }
    if (nx < 2) {
      // Too few lines across the axis: the ends of the upright edges pin the H along it.
      const Mat3 G = H.inverse();
      const double tol_m = 2 * tol / local_scale(H, Vec2::Zero());
      for (int k = 0; k < n_assigned_ && np < pc_buf.size(); ++k) {
        const auto& as = assigned_[static_cast<std::size_t>(k)];
        if (as.line >= 4) {
          continue;
        }
        const IdealSegment& s = segs[static_cast<std::size_t>(as.seg)];
        const double yi =
            model_.y_lines[static_cast<std::size_t>(static_cast<unsigned char>(as.line))];
        for (const Vec2& e : {s.a, s.b}) {
          const Vec2 P = map(G, e);
          for (int j = 0; j < 4 && np < pc_buf.size(); ++j) {
            const double xj = model_.x_lines[static_cast<std::size_t>(j)];
            const bool inner_end = (j == 1 || j == 2);
            if (inner_end && (as.line == 0 || as.line == 3)) {
              continue;  // the outer edges run through, they do not end at ±C
            }
            if (std::abs(P.x() - xj) <= tol_m) {
              pc_buf[np++] = {Vec2(xj, yi), e};
            }
          }
        }
      }
      if (nx + static_cast<int>(np) < 2) {
        return false;
      }
    }
    // Weak anchors at the outer corners from the current estimate: they remove the directions
    // the line constraints leave free (one family alone admits degenerate solutions) without
    // pulling a well-constrained fit.
    const double L = model_.x_lines[3], W = model_.y_lines[3];
    for (const Vec2& c : {Vec2(-L, -W), Vec2(L, -W), Vec2(L, W), Vec2(-L, W)}) {
      if (np < pc_buf.size()) {
        pc_buf[np++] = {c, map(H, c), 0.02};
      }
    }
    Mat3 Hn;
    if (!homography_from_constraints(std::span(lc_buf.data(), nl), std::span(pc_buf.data(), np),
                                     Hn)) {
      return false;
    }
    // Keep only geometrically sane updates: same orientation, similar scale.
    const double s_old = local_scale(H, Vec2::Zero()), s_new = local_scale(Hn, Vec2::Zero());
    const Vec2 o = map(Hn, Vec2::Zero());
    const Vec2 ex = map(Hn, Vec2(1e-3, 0)) - o, ey = map(Hn, Vec2(0, 1e-3)) - o;
    if (!(s_new > 0.7 * s_old && s_new < 1.4 * s_old) || ex.x() * ey.y() - ex.y() * ey.x() <= 0) {
      return false;
    }
    H = Hn;
  }
  if (!assign(segs, H, tols[2], n)) {
    return false;
  }
  // Coverage of the projected outline, and the per-line refits for the vertices.
  double outline_px = 0;
  for (const HEdge& e : model_.edge) {
    outline_px += (map(H, model_.vertex[static_cast<std::size_t>(e.b)]) -
                   map(H, model_.vertex[static_cast<std::size_t>(e.a)]))
                      .norm();
  }
  out = HCandidate{};
  out.H = H;
  struct Acc {
    double w = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  };
  std::array<Acc, 8> acc{};
  for (int k = 0; k < n_assigned_; ++k) {
    const auto& as = assigned_[static_cast<std::size_t>(k)];
    const IdealSegment& s = segs[static_cast<std::size_t>(as.seg)];
    out.assigned_px += s.length;
    Acc& a = acc[static_cast<std::size_t>(static_cast<unsigned char>(as.line))];
    for (const Vec2& p : {s.a, s.b}) {
      const double w = s.length;
      a.w += w;
      a.sx += w * p.x();
      a.sy += w * p.y();
      a.sxx += w * p.x() * p.x();
      a.sxy += w * p.x() * p.y();
      a.syy += w * p.y() * p.y();
    }
  }
  out.support = outline_px > 0 ? std::min(1.0, out.assigned_px / outline_px) : 0;
  if (outline_px < 4 * params_.min_segment_px) {
    return false;
  }
  const Mat3 HinvT = H.inverse().transpose();
  std::array<Vec3, 8> img_line{};
  for (int i = 0; i < 8; ++i) {
    const bool along_x = i < 4;
    const Vec3 predicted = HinvT * model_.plane_line(along_x, along_x ? i : i - 4);
    const Acc& a = acc[static_cast<std::size_t>(i)];
    const double min_len =
        0.25 * local_scale(H, Vec2::Zero()) * (along_x ? model_.length_m * 0.3 : model_.stroke_m);
    if (a.w / 2 >= std::max(min_len, params_.min_segment_px)) {
      const double mx = a.sx / a.w, my = a.sy / a.w;
      const double cxx = a.sxx / a.w - mx * mx, cxy = a.sxy / a.w - mx * my,
                   cyy = a.syy / a.w - my * my;
      const double half = 0.5 * (cxx - cyy);
      const double lam = 0.5 * (cxx + cyy) + std::sqrt(half * half + cxy * cxy);
      Vec2 v1{cxy, lam - cxx}, v2{lam - cyy, cxy};
      Vec2 dir = v1.squaredNorm() > v2.squaredNorm() ? v1 : v2;
      dir.normalize();
      const Vec2 nrm{-dir.y(), dir.x()};
      img_line[static_cast<std::size_t>(i)] = Vec3(nrm.x(), nrm.y(), -nrm.dot(Vec2(mx, my)));
      out.line_seen[static_cast<std::size_t>(i)] = true;
      ++out.lines_seen;
    } else {
      img_line[static_cast<std::size_t>(i)] = predicted;
      out.reconstructed = true;
    }
  }
  for (int v = 0; v < 12; ++v) {
    const auto& vl = model_.vertex_lines[static_cast<std::size_t>(v)];
    const Vec3 p = img_line[static_cast<std::size_t>(vl[1])].cross(
        img_line[static_cast<std::size_t>(4 + vl[0])]);
    out.vertices[static_cast<std::size_t>(v)] =
        std::abs(p.z()) > 1e-12 ? dehomog(p) : map(H, model_.vertex[static_cast<std::size_t>(v)]);
  }
  // Layer-4 chain figure: vertices where segments of both its lines end nearby.
  const Mat3 G = H.inverse();
  const double tol_m = 3.0 * tols[2] / local_scale(H, Vec2::Zero());
  for (int v = 0; v < 12; ++v) {
    const Vec2& V = model_.vertex[static_cast<std::size_t>(v)];
    const auto& vl = model_.vertex_lines[static_cast<std::size_t>(v)];
    bool ya = false, xa = false;
    for (int k = 0; k < n_assigned_; ++k) {
      const auto& as = assigned_[static_cast<std::size_t>(k)];
      const IdealSegment& s = segs[static_cast<std::size_t>(as.seg)];
      const bool near = (map(G, s.a) - V).norm() <= tol_m || (map(G, s.b) - V).norm() <= tol_m;
      ya |= near && as.line == vl[1];
      xa |= near && as.line == 4 + vl[0];
    }
    out.perpendicular_junctions += (ya && xa) ? 1 : 0;
  }
  return out.support >= params_.min_support;
}

void HIdentifier::add_candidate(const HCandidate& c, BoundedVector<HCandidate>& out) {
  // Same H seen twice (another direction peak or another along-axis guess): keep the better.
  const Vec2 centre = map(c.H, Vec2::Zero());
  for (auto& o : out) {
    if ((map(o.H, Vec2::Zero()) - centre).norm() < 3.0) {
      if (c.assigned_px > o.assigned_px) {
        o = c;
      }
      return;
    }
  }
  if (!out.push_back(c)) {
    // Full: replace the weakest if this one is better.
    std::size_t worst = 0;
    for (std::size_t i = 1; i < out.size(); ++i) {
      if (out[i].assigned_px < out[worst].assigned_px) {
        worst = i;
      }
    }
    if (c.assigned_px > out[worst].assigned_px) {
      out[worst] = c;
    }
  }
}

void HIdentifier::try_pattern(std::span<const IdealSegment> segs, const Vec2& o, const Vec2& d,
                              const Vec2& n, const std::array<int, 4>& lines, double alpha,
                              double beta, BoundedVector<HCandidate>& out) {
  const double L = model_.x_lines[3], C = model_.x_lines[2];
  const double W = model_.y_lines[3], I = model_.y_lines[2];
  const double sgn = model_.paint_sign();
  // Upright edge extents along the axis.
  double s_lo = 1e18, s_hi = -1e18;
  for (int i = 0; i < 4; ++i) {
    const int li = lines[static_cast<std::size_t>(i)];
    if (li < 0) {
      continue;
    }
    s_lo = std::min(s_lo, lines_[static_cast<std::size_t>(li)].s_min);
    s_hi = std::max(s_hi, lines_[static_cast<std::size_t>(li)].s_max);
  }
  // Across-axis segments: skew, crossbar and end edges.
  const double cos_cross = std::cos((90.0 - params_.cross_tolerance_deg) * kPiD / 180.0);
  const double rho_w0 = alpha - beta * W, rho_w1 = alpha + beta * W;
  const double rho_i0 = alpha - beta * I, rho_i1 = alpha + beta * I;
  const double margin = 0.5 * beta * (W - I);
  Vec2 dB_acc = Vec2::Zero();
  std::array<double, 8> cross_minus{}, cross_plus{}, end_minus{}, end_plus{};
  int ncm = 0, ncp = 0, nem = 0, nep = 0;
  for (std::size_t k = 0; k < segs.size() && k < kMaxSegments; ++k) {
    const IdealSegment& s = segs[k];
    if (s.length < params_.min_segment_px) {
      continue;
    }
    Vec2 sd = s.dir();
    if (std::abs(sd.dot(d)) > cos_cross) {
      continue;  // not across the axis
    }
    if (sd.dot(n) < 0) {
      sd = -sd;
    }
    const double ra = n.dot(s.a - o), rb = n.dot(s.b - o);
    const double rlo = std::min(ra, rb), rhi = std::max(ra, rb);
    if (rlo < rho_w0 - margin || rhi > rho_w1 + margin) {
      continue;
    }
    // Axial position where the segment's line crosses the axis line ρ = α.
    const double sm = d.dot(s.mid() - o), rm = n.dot(s.mid() - o);
    const double kappa = sd.dot(d) / sd.dot(n);
    const double s_axis = sm + (alpha - rm) * kappa;
    const bool light_forward = sgn * s.normal.dot(d) > 0;  // paint toward +x
    const bool crossbar =
        rlo >= rho_i0 - margin && rhi <= rho_i1 + margin && (rhi - rlo) >= 0.5 * beta * 2 * I;
    const bool end = ((rlo >= rho_w0 - margin && rhi <= rho_i0 + margin) ||
                      (rlo >= rho_i1 - margin && rhi <= rho_w1 + margin)) &&
                     (rhi - rlo) >= 0.4 * beta * (W - I);
    if (crossbar) {
      dB_acc += s.length * sd;
      if (light_forward && ncm < 8) {
        cross_minus[static_cast<std::size_t>(ncm++)] = s_axis;  // edge at x = −C
      } else if (!light_forward && ncp < 8) {
        cross_plus[static_cast<std::size_t>(ncp++)] = s_axis;  // edge at x = +C
      }
    } else if (end) {
      dB_acc += s.length * sd;
      if (light_forward && nem < 8) {
        end_minus[static_cast<std::size_t>(nem++)] = s_axis;  // x = −L
      } else if (!light_forward && nep < 8) {
        end_plus[static_cast<std::size_t>(nep++)] = s_axis;  // x = +L
      }
    }
  }
  double kappa = 0;
  if (dB_acc.squaredNorm() > 0) {
    const Vec2 dB = dB_acc.normalized();
    kappa = dB.dot(d) / dB.dot(n);
  }
  // Along-axis hypotheses (centre a, scale b).
  struct Guess {
    double a, b;
  };
  std::array<Guess, 48> guesses{};
  int ng = 0;
  const double b_lo = beta * params_.min_aspect, b_hi = beta * params_.max_aspect;
  auto add = [&](double a, double b) {
    if (ng < 48 && b >= b_lo && b <= b_hi) {
      guesses[static_cast<std::size_t>(ng++)] = {a, b};
    }
  };
  const bool have_extent = s_hi > s_lo;
  const double b_ext = have_extent ? (s_hi - s_lo) / (2 * L) : beta;
  for (int i = 0; i < ncm; ++i) {
    for (int j = 0; j < ncp; ++j) {
      const double s1 = cross_minus[static_cast<std::size_t>(i)];
      const double s2 = cross_plus[static_cast<std::size_t>(j)];
      if (s2 > s1) {
        const double a = 0.5 * (s1 + s2);
        add(a, beta);
        add(a, b_ext);
      }
    }
  }
  for (int i = 0; i < nem; ++i) {
    for (int j = 0; j < nep; ++j) {
      const double s1 = end_minus[static_cast<std::size_t>(i)];
      const double s2 = end_plus[static_cast<std::size_t>(j)];
      if (s2 > s1) {
        add(0.5 * (s1 + s2), (s2 - s1) / (2 * L));
      }
    }
  }
  {
    // Single edges with the aspect-1 scale: what is left when occlusion hides their partners.
    for (int i = 0; i < ncm; ++i) {
      add(cross_minus[static_cast<std::size_t>(i)] + beta * C, beta);
    }
    for (int j = 0; j < ncp; ++j) {
      add(cross_plus[static_cast<std::size_t>(j)] - beta * C, beta);
    }
    for (int i = 0; i < nem; ++i) {
      add(end_minus[static_cast<std::size_t>(i)] + beta * L, beta);
    }
    for (int j = 0; j < nep; ++j) {
      add(end_plus[static_cast<std::size_t>(j)] - beta * L, beta);
    }
  }
  if (have_extent) {
    add(0.5 * (s_lo + s_hi), b_ext);
    add(0.5 * (s_lo + s_hi), beta);
  }
  HCandidate best, c;
  bool found = false;
  for (int g = 0; g < ng; ++g) {
    const double a = guesses[static_cast<std::size_t>(g)].a;
    const double b = guesses[static_cast<std::size_t>(g)].b;
    // p = o + d·(a + b x + κ(α + β y)) + n·(α + β y)
    Mat3 H0;
    H0 << d.x() * b, d.x() * kappa * beta + n.x() * beta,
        o.x() + d.x() * (a + kappa * alpha) + n.x() * alpha,  //
        d.y() * b, d.y() * kappa * beta + n.y() * beta,
        o.y() + d.y() * (a + kappa * alpha) + n.y() * alpha,  //
        0, 0, 1;
    if (fit(segs, H0, c) && (!found || c.assigned_px > best.assigned_px)) {
      best = c;
      found = true;
    }
  }
  if (found) {
    add_candidate(best, out);
  }
}

void HIdentifier::try_direction(std::span<const IdealSegment> segs, double theta,
                                BoundedVector<HCandidate>& out) {
  const Vec2 d{std::cos(theta), std::sin(theta)};
  const Vec2 n{-d.y(), d.x()};
  const double cos_tol = std::cos(params_.direction_tolerance_deg * kPiD / 180.0);
  int nf = 0;
  Vec2 o = Vec2::Zero();
  double wsum = 0;
  for (std::size_t k = 0; k < segs.size() && k < kMaxSegments; ++k) {
    const IdealSegment& s = segs[k];
    if (s.length >= params_.min_segment_px && std::abs(s.dir().dot(d)) >= cos_tol) {
      fam_[static_cast<std::size_t>(nf++)] = static_cast<std::int16_t>(k);
      o += s.length * s.mid();
      wsum += s.length;
    }
  }
  if (nf < 2) {
    return;
  }
  o /= wsum;
  auto rho = [&](int k) { return n.dot(segs[static_cast<std::size_t>(k)].mid() - o); };
  std::sort(fam_.begin(), fam_.begin() + nf, [&](std::int16_t a, std::int16_t b) {
    const double ra = rho(a), rb = rho(b);
    return ra < rb || (ra == rb && a < b);
  });
  // Merge collinear segments into lines.
  n_lines_ = 0;
  const double sgn = model_.paint_sign();
  for (int i = 0; i < nf; ++i) {
    const int k = fam_[static_cast<std::size_t>(i)];
    const IdealSegment& s = segs[static_cast<std::size_t>(k)];
    const double r = rho(k);
    const double sa = d.dot(s.a - o), sb = d.dot(s.b - o);
    const int pol = sgn * s.normal.dot(n) > 0 ? 1 : -1;
    Line* cur = n_lines_ > 0 ? &lines_[static_cast<std::size_t>(n_lines_ - 1)] : nullptr;
    const bool merge = cur && std::abs(r - cur->rho) <= params_.line_merge_px &&
                       cur->polarity == pol && cur->n_members < 24;
    if (!merge) {
      if (n_lines_ == static_cast<int>(kMaxLines)) {
        break;
      }
      cur = &lines_[static_cast<std::size_t>(n_lines_++)];
      *cur = Line{};
      cur->rho = r;
      cur->polarity = pol;
      cur->s_min = std::min(sa, sb);
      cur->s_max = std::max(sa, sb);
    }
    cur->rho = (cur->rho * cur->weight + r * s.length) / (cur->weight + s.length);
    cur->weight += s.length;
    cur->s_min = std::min(cur->s_min, std::min(sa, sb));
    cur->s_max = std::max(cur->s_max, std::max(sa, sb));
    cur->members[static_cast<std::size_t>(cur->n_members++)] = static_cast<std::int16_t>(k);
  }
  // Patterns of four (or three) lines with the model's spacing and polarities.
  const auto P = model_.y_pattern();
  const double span_m = model_.y_lines[3] - model_.y_lines[0];
  const double min_span = params_.min_scale_px_per_m * span_m;
  const double max_span = params_.max_scale_px_per_m * span_m;
  const int want_pol[4] = {inward_sign_y(0), inward_sign_y(1), inward_sign_y(2), inward_sign_y(3)};
  struct Pat {
    std::array<int, 4> lines;
    double alpha, beta, score;
  };
  std::array<Pat, 6> best{};
  int nbest = 0;
  auto keep = [&](const Pat& p) {
    if (nbest < 6) {
      best[static_cast<std::size_t>(nbest++)] = p;
      return;
    }
    int worst = 0;
    for (int i = 1; i < nbest; ++i) {
      if (best[static_cast<std::size_t>(i)].score < best[static_cast<std::size_t>(worst)].score) {
        worst = i;
      }
    }
    if (p.score > best[static_cast<std::size_t>(worst)].score) {
      best[static_cast<std::size_t>(worst)] = p;
    }
  };
  const int nl = n_lines_;
  auto L_ = [&](int i) -> const Line& { return lines_[static_cast<std::size_t>(i)]; };
  for (int i = 0; i < nl; ++i) {
    if (L_(i).polarity != want_pol[0]) {
      continue;
    }
    for (int l = i + 1; l < nl; ++l) {
      const double span = L_(l).rho - L_(i).rho;
      if (span > max_span) {
        break;
      }
      if (span < min_span || L_(l).polarity != want_pol[3]) {
        continue;
      }
      for (int j = i + 1; j < l; ++j) {
        if (L_(j).polarity != want_pol[1]) {
          continue;
        }
        const double qj = (L_(j).rho - L_(i).rho) / span;
        if (std::abs(qj - P[1]) > params_.pattern_tolerance) {
          continue;
        }
        for (int k = j + 1; k < l; ++k) {
          if (L_(k).polarity != want_pol[2]) {
            continue;
          }
          const double qk = (L_(k).rho - L_(i).rho) / span;
          const double err = std::max(std::abs(qj - P[1]), std::abs(qk - P[2]));
          if (err > params_.pattern_tolerance) {
            continue;
          }
          const double beta = span / span_m;
          const double alpha = L_(i).rho - beta * model_.y_lines[0];
          keep({{i, j, k, l},
                alpha,
                beta,
                L_(i).weight + L_(j).weight + L_(k).weight + L_(l).weight - 50 * err});
        }
      }
    }
  }
  if (nbest == 0) {
    // One line missing (occluded): three lines, one slot empty; fit ρ = α + β y on three.
    for (int miss = 0; miss < 4; ++miss) {
      int slot[3], s = 0;
      for (int q = 0; q < 4; ++q) {
        if (q != miss) {
          slot[s++] = q;
        }
      }
      for (int i = 0; i < nl; ++i) {
        if (L_(i).polarity != want_pol[slot[0]]) {
          continue;
        }
        for (int j = i + 1; j < nl; ++j) {
          if (L_(j).polarity != want_pol[slot[1]]) {
            continue;
          }
          for (int k = j + 1; k < nl; ++k) {
            if (L_(k).polarity != want_pol[slot[2]]) {
              continue;
            }
            const double ys[3] = {model_.y_lines[static_cast<std::size_t>(slot[0])],
                                  model_.y_lines[static_cast<std::size_t>(slot[1])],
                                  model_.y_lines[static_cast<std::size_t>(slot[2])]};
            const double rs[3] = {L_(i).rho, L_(j).rho, L_(k).rho};
            const double my = (ys[0] + ys[1] + ys[2]) / 3, mr = (rs[0] + rs[1] + rs[2]) / 3;
            double syy = 0, syr = 0;
            for (int q = 0; q < 3; ++q) {
              syy += (ys[q] - my) * (ys[q] - my);
              syr += (ys[q] - my) * (rs[q] - mr);
            }
            const double beta = syr / syy;
            if (beta * span_m < min_span || beta * span_m > max_span) {
              continue;
            }
            const double alpha = mr - beta * my;
            double err = 0;
            for (int q = 0; q < 3; ++q) {
              err = std::max(err, std::abs(alpha + beta * ys[q] - rs[q]) / (beta * span_m));
            }
            if (err > 0.5 * params_.pattern_tolerance) {
              continue;
            }
            std::array<int, 4> ls{-1, -1, -1, -1};
            ls[static_cast<std::size_t>(slot[0])] = i;
            ls[static_cast<std::size_t>(slot[1])] = j;
            ls[static_cast<std::size_t>(slot[2])] = k;
            keep({ls, alpha, beta, L_(i).weight + L_(j).weight + L_(k).weight - 50 * err});
          }
        }
      }
    }
  }
  for (int b = 0; b < nbest; ++b) {
    const Pat& p = best[static_cast<std::size_t>(b)];
    try_pattern(segs, o, d, n, p.lines, p.alpha, p.beta, out);
  }
}

std::size_t HIdentifier::identify(std::span<const IdealSegment> segs,
                                  BoundedVector<HCandidate>& out) {
  out.clear();
  // Length-weighted direction histogram (1° bins, modulo 180°), smoothed over ±2°.
  std::array<double, 180> hist{}, sm{};
  for (std::size_t k = 0; k < segs.size() && k < kMaxSegments; ++k) {
    const IdealSegment& s = segs[k];
    if (s.length < params_.min_segment_px) {
      continue;
    }
    const Vec2 dv = s.b - s.a;
    double a = std::atan2(dv.y(), dv.x()) * 180.0 / kPiD;
    if (a < 0) {
      a += 180;
    }
    const int bin = std::min(179, static_cast<int>(a));
    hist[static_cast<std::size_t>(bin)] += s.length;
  }
  for (int i = 0; i < 180; ++i) {
    double v = 0;
    for (int k = -2; k <= 2; ++k) {
      v += hist[static_cast<std::size_t>((i + k + 180) % 180)] * (3 - std::abs(k));
    }
    sm[static_cast<std::size_t>(i)] = v;
  }
  std::array<int, 4> peaks{-1, -1, -1, -1};
  for (int p = 0; p < 4; ++p) {
    int best = -1;
    for (int i = 0; i < 180; ++i) {
      bool taken = false;
      for (int q = 0; q < p; ++q) {
        const int dd = std::abs(i - peaks[static_cast<std::size_t>(q)]);
        taken |= std::min(dd, 180 - dd) < 6;
      }
      if (!taken && sm[static_cast<std::size_t>(i)] > 0 &&
          (best < 0 || sm[static_cast<std::size_t>(i)] > sm[static_cast<std::size_t>(best)])) {
        best = i;
      }
    }
    peaks[static_cast<std::size_t>(p)] = best;
  }
  for (int p = 0; p < 4; ++p) {
    const int pk = peaks[static_cast<std::size_t>(p)];
    if (pk < 0 ||
        sm[static_cast<std::size_t>(pk)] < 0.15 * sm[static_cast<std::size_t>(peaks[0])]) {
      continue;
    }
    // Refine the peak angle: length-weighted mean of the raw bins around it.
    double w = 0, m = 0;
    for (int k = -3; k <= 3; ++k) {
      const double h = hist[static_cast<std::size_t>((pk + k + 180) % 180)];
      w += h;
      m += h * (pk + k + 0.5);
    }
    try_direction(segs, (w > 0 ? m / w : pk + 0.5) * kPiD / 180.0, out);
  }
  std::sort(out.begin(), out.end(),
            [](const HCandidate& a, const HCandidate& b) { return a.assigned_px > b.assigned_px; });
  return out.size();
}

}  // namespace deckhand::hmarker
