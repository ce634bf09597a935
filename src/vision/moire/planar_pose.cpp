#include "vision/moire/planar_pose.h"

#include "vision/moire/det_linalg.h"

namespace deckhand::moire {

Vec3 CameraPoseCT::camera_in_target() const {
  return -mulv_t(R_CT, t_CT);
}
Mat3 CameraPoseCT::R_TC() const {
  return transpose3(R_CT);
}

namespace {

// Accumulates JᵀJ and Jᵀr for one residual row.
template <int N>
void accumulate_normal(const std::array<double, N>& j, double r,
                       std::array<std::array<double, N>, N>& jtj, std::array<double, N>& jtr) {
  for (int a = 0; a < N; ++a) {
    jtr[static_cast<std::size_t>(a)] += j[static_cast<std::size_t>(a)] * r;
    for (int b = 0; b < N; ++b) {
      jtj[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] +=
          j[static_cast<std::size_t>(a)] * j[static_cast<std::size_t>(b)];
    }
  }
}

double reprojection_rms(const PlanarPoints& pts, const Mat3& R, const Vec3& t) {
  double ss = 0;
  for (int i = 0; i < pts.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3 p = mulv(R, Vec3(pts.target_m[k].x(), pts.target_m[k].y(), 0.0)) + t;
    if (!(p.z() > 0)) {
      return 1e9;
    }
    const double ex = pts.image_n[k].x() - p.x() / p.z();
    const double ey = pts.image_n[k].y() - p.y() / p.z();
    ss += ex * ex + ey * ey;
  }
  return det_sqrt(ss / (2.0 * pts.count));
}

}  // namespace

template <int N>
bool solve_linear(std::array<std::array<double, N>, N> A, std::array<double, N> b,
                  std::array<double, N>* x) {
  for (int col = 0; col < N; ++col) {
    int piv = col;
    for (int r = col + 1; r < N; ++r) {
      if (det_abs(A[static_cast<std::size_t>(r)][static_cast<std::size_t>(col)]) >
          det_abs(A[static_cast<std::size_t>(piv)][static_cast<std::size_t>(col)])) {
        piv = r;
      }
    }
    if (!(det_abs(A[static_cast<std::size_t>(piv)][static_cast<std::size_t>(col)]) > 1e-300)) {
      return false;
    }
    std::swap(A[static_cast<std::size_t>(piv)], A[static_cast<std::size_t>(col)]);
    std::swap(b[static_cast<std::size_t>(piv)], b[static_cast<std::size_t>(col)]);
    const auto c = static_cast<std::size_t>(col);
    for (int r = col + 1; r < N; ++r) {
      const auto rr = static_cast<std::size_t>(r);
      const double f = A[rr][c] / A[c][c];
      for (int k = col; k < N; ++k) {
        A[rr][static_cast<std::size_t>(k)] -= f * A[c][static_cast<std::size_t>(k)];
      }
      b[rr] -= f * b[c];
    }
  }
  for (int r = N - 1; r >= 0; --r) {
    const auto rr = static_cast<std::size_t>(r);
    double s = b[rr];
    for (int k = r + 1; k < N; ++k) {
      s -= A[rr][static_cast<std::size_t>(k)] * (*x)[static_cast<std::size_t>(k)];
    }
    (*x)[rr] = s / A[rr][rr];
  }
  return true;
}

template bool solve_linear<2>(std::array<std::array<double, 2>, 2>, std::array<double, 2>,
                              std::array<double, 2>*);
template bool solve_linear<3>(std::array<std::array<double, 3>, 3>, std::array<double, 3>,
                              std::array<double, 3>*);
template bool solve_linear<4>(std::array<std::array<double, 4>, 4>, std::array<double, 4>,
                              std::array<double, 4>*);
template bool solve_linear<6>(std::array<std::array<double, 6>, 6>, std::array<double, 6>,
                              std::array<double, 6>*);
template bool solve_linear<8>(std::array<std::array<double, 8>, 8>, std::array<double, 8>,
                              std::array<double, 8>*);

Mat3 rotation_exp(const Vec3& w) {
  const double th2 = dot3(w, w);
  const Mat3 K = skew3(w);
  if (th2 < 1e-24) {
    return Mat3::Identity() + K;
  }
  const double th = det_sqrt(th2);
  const SinCos sc = det_sincos(th);
  return Mat3::Identity() + K * (sc.sin / th) + mul3(K, K) * ((1.0 - sc.cos) / th2);
}

Mat3 rotation_between(const Vec3& a, const Vec3& b) {
  const Vec3 v = cross3(a, b);
  const double c = dot3(a, b);
  if (c <= -1.0 + 1e-12) {
    // Opposite vectors never occur here (both point into the target); keep it defined.
    return -Mat3::Identity();
  }
  const Mat3 K = skew3(v);
  return Mat3::Identity() + K + mul3(K, K) * (1.0 / (1.0 + c));
}

Mat3 orthonormalize(const Mat3& M) {
  Mat3 X = M;
  for (int it = 0; it < 12; ++it) {
    // X⁻ᵀ = cofactor(X) / det(X).
    Mat3 cof;
    cof(0, 0) = X(1, 1) * X(2, 2) - X(1, 2) * X(2, 1);
    cof(0, 1) = X(1, 2) * X(2, 0) - X(1, 0) * X(2, 2);
    cof(0, 2) = X(1, 0) * X(2, 1) - X(1, 1) * X(2, 0);
    cof(1, 0) = X(0, 2) * X(2, 1) - X(0, 1) * X(2, 2);
    cof(1, 1) = X(0, 0) * X(2, 2) - X(0, 2) * X(2, 0);
    cof(1, 2) = X(0, 1) * X(2, 0) - X(0, 0) * X(2, 1);
    cof(2, 0) = X(0, 1) * X(1, 2) - X(0, 2) * X(1, 1);
    cof(2, 1) = X(0, 2) * X(1, 0) - X(0, 0) * X(1, 2);
    cof(2, 2) = X(0, 0) * X(1, 1) - X(0, 1) * X(1, 0);
    const double det = (X(0, 0) * cof(0, 0) + X(0, 1) * cof(0, 1)) + X(0, 2) * cof(0, 2);
    if (!(det_abs(det) > 1e-300)) {
      return Mat3::Identity();
    }
    const Mat3 next = (X + cof * (1.0 / det)) * 0.5;
    double change = 0;
    for (int i = 0; i < 9; ++i) {
      change += det_abs(next.data()[i] - X.data()[i]);
    }
    X = next;
    if (change < 1e-15) {
      break;
    }
  }
  return X;
}

bool fit_homography(const PlanarPoints& pts, Mat3* H) {
  if (pts.count < 4) {
    return false;
  }
  // Target coordinates are scaled to ~1 for conditioning.
  constexpr double kScale = 8.0;
  std::array<std::array<double, 8>, 8> ata{};
  std::array<double, 8> atb{};
  for (int i = 0; i < pts.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double X = pts.target_m[k].x() * kScale, Y = pts.target_m[k].y() * kScale;
    const double u = pts.image_n[k].x(), v = pts.image_n[k].y();
    const std::array<double, 8> ru{X, Y, 1, 0, 0, 0, -u * X, -u * Y};
    const std::array<double, 8> rv{0, 0, 0, X, Y, 1, -v * X, -v * Y};
    accumulate_normal<8>(ru, u, ata, atb);
    accumulate_normal<8>(rv, v, ata, atb);
  }
  std::array<double, 8> h{};
  if (!solve_linear<8>(ata, atb, &h)) {
    return false;
  }
  Mat3 Hs;
  Hs << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0;
  // Undo the scaling: H = Hs · diag(k, k, 1).
  for (int r = 0; r < 3; ++r) {
    Hs(r, 0) *= kScale;
    Hs(r, 1) *= kScale;
  }
  *H = Hs;
  return true;
}

PnpResult refine_pnp(const PlanarPoints& pts, const CameraPoseCT& start, int max_iter) {
  PnpResult res;
  Mat3 R = start.R_CT;
  Vec3 t = start.t_CT;
  for (int it = 0; it < max_iter; ++it) {
    std::array<std::array<double, 6>, 6> jtj{};
    std::array<double, 6> jtr{};
    bool in_front = true;
    for (int i = 0; i < pts.count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const Vec3 q = mulv(R, Vec3(pts.target_m[k].x(), pts.target_m[k].y(), 0.0));
      const Vec3 p = q + t;
      if (!(p.z() > 1e-6)) {
        in_front = false;
        break;
      }
      const double iz = 1.0 / p.z();
      const double mx = p.x() * iz, my = p.y() * iz;
      // dm/dp rows, then dp/dw = -[q]×, dp/dt = I.
      const Vec3 gx{iz, 0, -mx * iz}, gy{0, iz, -my * iz};
      const Vec3 wx = cross3(q, gx), wy = cross3(q, gy);  // gᵀ(-[q]×) = (q × g)ᵀ
      accumulate_normal<6>({wx.x(), wx.y(), wx.z(), gx.x(), gx.y(), gx.z()},
                           pts.image_n[k].x() - mx, jtj, jtr);
      accumulate_normal<6>({wy.x(), wy.y(), wy.z(), gy.x(), gy.y(), gy.z()},
                           pts.image_n[k].y() - my, jtj, jtr);
    }
    if (!in_front) {
      return res;
    }
    // A whisper of damping keeps 4-point (exactly determined) systems solvable.
    for (int a = 0; a < 6; ++a) {
      jtj[static_cast<std::size_t>(a)][static_cast<std::size_t>(a)] *= 1.0 + 1e-10;
    }
    std::array<double, 6> d{};
    if (!solve_linear<6>(jtj, jtr, &d)) {
      return res;
    }
    R = orthonormalize(mul3(rotation_exp(Vec3(d[0], d[1], d[2])), R));
    t += Vec3(d[3], d[4], d[5]);
    res.iterations = it + 1;
    const double step = det_abs(d[0]) + det_abs(d[1]) + det_abs(d[2]) +
                        (det_abs(d[3]) + det_abs(d[4]) + det_abs(d[5])) / (det_abs(t.z()) + 1e-9);
    if (step < 1e-13) {
      break;
    }
  }
  res.pose.R_CT = R;
  res.pose.t_CT = t;
  res.rms_residual_n = reprojection_rms(pts, R, t);
  res.ok = res.rms_residual_n < 1e8;
  return res;
}

bool level_pose_from_points(const PlanarPoints& pts, CameraPoseCT* pose) {
  if (pts.count < 2) {
    return false;
  }
  // (u, v) = [a -b; b a](x, y) + (tu, tv): a = cos(α)/h, b = sin(α)/h.
  Vec2 mt = Vec2::Zero(), mi = Vec2::Zero();
  for (int i = 0; i < pts.count; ++i) {
    mt += pts.target_m[static_cast<std::size_t>(i)];
    mi += pts.image_n[static_cast<std::size_t>(i)];
  }
  mt *= 1.0 / pts.count;
  mi *= 1.0 / pts.count;
  double sxx = 0, a_num = 0, b_num = 0;
  for (int i = 0; i < pts.count; ++i) {
    const Vec2 t = pts.target_m[static_cast<std::size_t>(i)] - mt;
    const Vec2 n = pts.image_n[static_cast<std::size_t>(i)] - mi;
    sxx += t.x() * t.x() + t.y() * t.y();
    a_num += t.x() * n.x() + t.y() * n.y();
    b_num += t.x() * n.y() - t.y() * n.x();
  }
  if (!(sxx > 0)) {
    return false;
  }
  const double a = a_num / sxx, b = b_num / sxx;
  const double scale = det_sqrt(a * a + b * b);
  if (!(scale > 0)) {
    return false;
  }
  const double h = 1.0 / scale, ca = a / scale, sa = b / scale;
  Mat3 R;
  R << ca, -sa, 0,  //
      sa, ca, 0,    //
      0, 0, 1;
  // p_C = R (p_T − c) with c = (cx, cy, −h): the image of the layout's mean fixes c.
  const Vec2 tt = mi - Vec2(a * mt.x() - b * mt.y(), b * mt.x() + a * mt.y());
  const Vec3 c_rot(-tt.x() * h, -tt.y() * h, -h);  // R·c
  pose->R_CT = R;
  pose->t_CT = -c_rot;
  return true;
}

namespace {

// For four points with a collinear triple: order = {end, end, middle, off-line point}.
bool has_collinear_triple(const PlanarPoints& pts, std::array<int, 4>* order) {
  if (pts.count != 4) {
    return false;
  }
  for (int off = 0; off < 4; ++off) {
    int idx[3], n = 0;
    for (int k = 0; k < 4; ++k) {
      if (k != off) {
        idx[n++] = k;
      }
    }
    const Vec2 p = pts.target_m[static_cast<std::size_t>(idx[0])];
    const Vec2 a = pts.target_m[static_cast<std::size_t>(idx[1])] - p;
    const Vec2 b = pts.target_m[static_cast<std::size_t>(idx[2])] - p;
    const double cross = a.x() * b.y() - a.y() * b.x();
    if (det_abs(cross) < 1e-3 * (a.squaredNorm() + b.squaredNorm())) {
      // The middle point is the one between the other two.
      for (int m = 0; m < 3; ++m) {
        const Vec2 pm = pts.target_m[static_cast<std::size_t>(idx[m])];
        const Vec2 e1 = pts.target_m[static_cast<std::size_t>(idx[(m + 1) % 3])];
        const Vec2 e2 = pts.target_m[static_cast<std::size_t>(idx[(m + 2) % 3])];
        if ((pm - e1).dot(pm - e2) < 0) {
          *order = {idx[(m + 1) % 3], idx[(m + 2) % 3], idx[m], off};
          return true;
        }
      }
    }
  }
  return false;
}

bool same_pose(const CameraPoseCT& a, const CameraPoseCT& b) {
  const Vec3 d = a.camera_in_target() - b.camera_in_target();
  double rd = 0;
  for (int i = 0; i < 9; ++i) {
    rd += det_abs(a.R_CT.data()[i] - b.R_CT.data()[i]);
  }
  return dot3(d, d) < 25e-6 && rd < 0.05;
}

// Four points, three on a line (A, B, C and one corner), in closed form: the three collinear
// rays and their known spacing fix the line in the camera frame (a 1-D camera); the fourth
// point lies on the sphere of its known distance around its foot on that line; each of the two
// ray–sphere crossings starts a refinement. When both refine to good fits of different poses
// (near-fronto-parallel views make the pair almost indistinguishable) the view is ambiguous.
PnpResult solve_four_with_line(const PlanarPoints& pts, const std::array<int, 4>& order) {
  PnpResult best;
  const auto T = [&](int k) {
    return pts.target_m[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
  };
  const auto ray = [&](int k) {
    const Vec2 n = pts.image_n[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
    return Vec3(n.x(), n.y(), 1.0);
  };
  // order: end 1, end 2, middle, off-line point.
  const Vec2 d2 = T(1) - T(0);
  const double L = det_sqrt(d2.squaredNorm());
  const Vec2 dh = d2 * (1.0 / L), dp(-dh.y(), dh.x());
  const double alpha = (T(2) - T(0)).dot(dh) / L;
  const Vec3 r1 = ray(0), r2 = ray(1), rm = ray(2), rd = ray(3);
  const Vec3 u = cross3(r1, rm), v = cross3(r2, rm);
  if (!(dot3(u, u) > 0) || !(alpha > 0 && alpha < 1)) {
    return best;
  }
  const double ratio = -alpha * dot3(v, u) / ((1.0 - alpha) * dot3(u, u));  // λ1 / λ2
  const Vec3 span = r2 - r1 * ratio;
  const double lambda2 = L / norm3(span);
  const Vec3 P1 = r1 * (ratio * lambda2), P2 = r2 * lambda2;
  if (!(P1.z() > 0 && P2.z() > 0)) {
    return best;
  }
  const Vec3 el = (P2 - P1) * (1.0 / L);
  const Vec2 rel = T(3) - T(0);
  const double along = rel.dot(dh), perp = rel.dot(dp);
  const Vec3 Q = P1 + el * along;
  // |μ r − Q|² = perp²  →  μ²|r|² − 2μ r·Q + |Q|² − perp² = 0.
  const double a = dot3(rd, rd), b = -2.0 * dot3(rd, Q), c = dot3(Q, Q) - perp * perp;
  const double disc = b * b - 4.0 * a * c;
  std::array<PnpResult, 2> sol{};
  const double root = det_sqrt(disc > 0 ? disc : 0.0);
  for (int s = 0; s < 2; ++s) {
    const double mu = (-b + (s == 0 ? root : -root)) / (2.0 * a);
    if (!(mu > 0)) {
      continue;
    }
    Vec3 ep = rd * mu - Q;
    ep = ep - el * dot3(ep, el);
    const double len = norm3(ep);
    if (!(len > 0)) {
      continue;
    }
    ep = ep * ((perp < 0 ? -1.0 : 1.0) / len);
    Mat3 C, Tm;
    C.col(0) = el;
    C.col(1) = ep;
    C.col(2) = cross3(el, ep);
    Tm << dh.x(), dp.x(), 0, dh.y(), dp.y(), 0, 0, 0, 1;
    CameraPoseCT start;
    start.R_CT = orthonormalize(mul3(C, transpose3(Tm)));
    start.t_CT = P1 - mulv(start.R_CT, Vec3(T(0).x(), T(0).y(), 0.0));
    sol[static_cast<std::size_t>(s)] = refine_pnp(pts, start, 25);
    sol[static_cast<std::size_t>(s)].init = PnpInit::kLevel;
  }
  const int bi = !sol[1].ok   ? 0
                 : !sol[0].ok ? 1
                              : (sol[0].rms_residual_n <= sol[1].rms_residual_n ? 0 : 1);
  if (!sol[static_cast<std::size_t>(bi)].ok) {
    return best;
  }
  best = sol[static_cast<std::size_t>(bi)];
  const PnpResult& other = sol[static_cast<std::size_t>(1 - bi)];
  if (other.ok && other.rms_residual_n < 3.0 * best.rms_residual_n + 3e-4 &&
      !same_pose(other.pose, best.pose)) {
    best.ambiguous = true;
    best.alternative = other.pose;
  }
  return best;
}

}  // namespace

PnpResult solve_planar_pnp(const PlanarPoints& pts) {
  PnpResult best;
  std::array<int, 4> line_order{};
  if (has_collinear_triple(pts, &line_order)) {
    return solve_four_with_line(pts, line_order);
  }
  Mat3 H;
  if (!fit_homography(pts, &H)) {
    return best;
  }
  Vec3 h1 = H.col(0), h2 = H.col(1), h3 = H.col(2);
  double lambda = 2.0 / (norm3(h1) + norm3(h2));
  if (h3.z() * lambda < 0) {
    lambda = -lambda;  // the target is in front of the camera
  }
  const Vec3 r1 = h1 * lambda, r2 = h2 * lambda;
  Mat3 R0;
  R0.col(0) = r1;
  R0.col(1) = r2;
  R0.col(2) = cross3(r1, r2);
  CameraPoseCT start;
  start.R_CT = orthonormalize(R0);
  start.t_CT = h3 * lambda;
  best = refine_pnp(pts, start);
  if (!best.ok) {
    return best;
  }
  // Planar ambiguity: the other minimum has its normal mirrored about the line of sight.
  const Vec3 n = best.pose.R_CT.col(2);
  const Vec3 v = best.pose.t_CT * (1.0 / norm3(best.pose.t_CT));
  const Vec3 n2 = v * (2.0 * dot3(n, v)) - n;
  if (norm3(n2 - n) > 1e-9) {
    CameraPoseCT mirror;
    mirror.R_CT = orthonormalize(mul3(rotation_between(n, n2 * (1.0 / norm3(n2))), best.pose.R_CT));
    mirror.t_CT = best.pose.t_CT;
    PnpResult alt = refine_pnp(pts, mirror);
    // Four points fit a homography exactly: both minima fit, and the residual cannot decide.
    const bool both_fit = pts.count == 4 && alt.ok && !same_pose(alt.pose, best.pose) &&
                          alt.rms_residual_n < 3.0 * best.rms_residual_n + 3e-4 &&
                          best.rms_residual_n < 3.0 * alt.rms_residual_n + 3e-4;
    const CameraPoseCT first = best.pose;
    if (alt.ok && alt.rms_residual_n < best.rms_residual_n * (1.0 - 1e-9)) {
      alt.used_mirror = true;
      best = alt;
    }
    if (both_fit) {
      best.ambiguous = true;
      best.alternative = best.used_mirror ? first : alt.pose;
    }
  }
  return best;
}

PnpResult refine_with_fixed_axis(const PlanarPoints& pts, const CameraPoseCT& start, int max_iter) {
  PnpResult res;
  Mat3 R = start.R_CT;
  Vec3 c = start.camera_in_target();
  for (int it = 0; it < max_iter; ++it) {
    std::array<std::array<double, 4>, 4> jtj{};
    std::array<double, 4> jtr{};
    for (int i = 0; i < pts.count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const Vec3 L(pts.target_m[k].x(), pts.target_m[k].y(), 0.0);
      const Vec3 p = mulv(R, L - c);
      if (!(p.z() > 1e-6)) {
        return res;
      }
      const double iz = 1.0 / p.z();
      const double mx = p.x() * iz, my = p.y() * iz;
      const Vec3 gx{iz, 0, -mx * iz}, gy{0, iz, -my * iz};
      // dp/dα = (p_y, -p_x, 0) for R ← exp(-α[e_z]×)R; dp/dc = -R.
      const Vec3 dpa{p.y(), -p.x(), 0};
      const Vec3 cx = -mulv_t(R, gx), cy = -mulv_t(R, gy);
      accumulate_normal<4>({dot3(gx, dpa), cx.x(), cx.y(), cx.z()}, pts.image_n[k].x() - mx, jtj,
                           jtr);
      accumulate_normal<4>({dot3(gy, dpa), cy.x(), cy.y(), cy.z()}, pts.image_n[k].y() - my, jtj,
                           jtr);
    }
    std::array<double, 4> d{};
    if (!solve_linear<4>(jtj, jtr, &d)) {
      return res;
    }
    R = orthonormalize(mul3(rotation_exp(Vec3(0, 0, -d[0])), R));
    c += Vec3(d[1], d[2], d[3]);
    res.iterations = it + 1;
    if (det_abs(d[0]) + (det_abs(d[1]) + det_abs(d[2]) + det_abs(d[3])) < 1e-13) {
      break;
    }
  }
  res.pose.R_CT = R;
  res.pose.t_CT = -mulv(R, c);
  res.rms_residual_n = reprojection_rms(pts, R, res.pose.t_CT);
  res.ok = res.rms_residual_n < 1e8;
  return res;
}

double altitude_similar_triangles(const PlanarPoints& pts, const std::array<int, 8>& e,
                                  int edge_count) {
  double sum = 0;
  int n = 0;
  for (int k = 0; k < edge_count; ++k) {
    const auto i = static_cast<std::size_t>(e[static_cast<std::size_t>(2 * k)]);
    const auto j = static_cast<std::size_t>(e[static_cast<std::size_t>(2 * k + 1)]);
    const Vec2 ds = pts.target_m[i] - pts.target_m[j];
    const Vec2 dr = pts.image_n[i] - pts.image_n[j];
    const double r = det_sqrt(dr.x() * dr.x() + dr.y() * dr.y());
    if (r > 0) {
      sum += det_sqrt(ds.x() * ds.x() + ds.y() * ds.y()) / r;  // h = s·f / r, f = 1
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace deckhand::moire
