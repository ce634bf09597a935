#include "vision/moire/pose_covariance.h"

#include "vision/moire/det_linalg.h"

namespace deckhand::moire {

namespace {

void add_row(const std::array<double, 6>& j, double weight, Mat6* m) {
  for (std::size_t a = 0; a < 6; ++a) {
    for (std::size_t b = 0; b < 6; ++b) {
      (*m)[a][b] += weight * j[a] * j[b];
    }
  }
}

// x, y, z, roll, pitch, yaw of the body for the camera pose perturbed by ξ.
std::array<double, 6> body_params(const CameraPoseCT& pose, const Pose& camera_from_body,
                                  const std::array<double, 6>& xi) {
  const Mat3 R = mul3(rotation_exp(Vec3(xi[0], xi[1], xi[2])), pose.R_TC());
  const Vec3 c = pose.camera_in_target() + Vec3(xi[3], xi[4], xi[5]);
  const Pose T_B = compose(Pose{R, c}, camera_from_body);
  const EulerZyx e = det_euler_from_rotation(T_B.R);
  return {T_B.p.x(), T_B.p.y(), T_B.p.z(), e.roll_rad, e.pitch_rad, e.yaw_rad};
}

}  // namespace

LightInformation light_information(const PlanarPoints& pts, const CameraPoseCT& pose) {
  LightInformation out;
  const Vec3 c = pose.camera_in_target();
  for (int i = 0; i < pts.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3 q = Vec3(pts.target_m[k].x(), pts.target_m[k].y(), 0.0) - c;
    const Vec3 p = mulv(pose.R_CT, q);
    if (!(p.z() > 1e-6)) {
      continue;
    }
    const double iz = 1.0 / p.z();
    const double mx = p.x() * iz, my = p.y() * iz;
    const Vec3 gx{iz, 0, -mx * iz}, gy{0, iz, -my * iz};
    const Vec3 ax = mulv_t(pose.R_CT, gx), ay = mulv_t(pose.R_CT, gy);
    const Vec3 wx = cross3(ax, q), wy = cross3(ay, q);
    add_row({wx.x(), wx.y(), wx.z(), -ax.x(), -ax.y(), -ax.z()}, 1.0, &out.jtj);
    add_row({wy.x(), wy.y(), wy.z(), -ay.x(), -ay.y(), -ay.z()}, 1.0, &out.jtj);
    const double ex = pts.image_n[k].x() - mx, ey = pts.image_n[k].y() - my;
    out.rss += ex * ex + ey * ey;
    out.rows += 2;
  }
  return out;
}

double pooled_variance(double rss, int dof, double sigma0, double prior_dof) {
  const double d = dof > 0 ? static_cast<double>(dof) : 0.0;
  return (prior_dof * sigma0 * sigma0 + (dof > 0 ? rss : 0.0)) / (prior_dof + d);
}

void add_fringe_information(const WindowOptics& optics, const ModelPoints& points,
                            const CameraPoseCT& pose, double sigma_rad, Mat6* info) {
  if (!(sigma_rad > 0) || points.count <= 0) {
    return;
  }
  const Mat3 R = pose.R_TC();
  const int step = points.count > 8 ? points.count / 8 : 1;
  Vec3 row = Vec3::Zero();
  int n = 0;
  for (int i = 0; i < points.count; i += step) {
    const Vec3 v = mulv(R, points.ray_C[static_cast<std::size_t>(i)]);
    const Eigen::Matrix<double, 1, 3> g = optics.phase_gradient(v);
    row += cross3(v, Vec3(g(0, 0), g(0, 1), g(0, 2)));
    ++n;
  }
  row *= 1.0 / n;
  add_row({row.x(), row.y(), row.z(), 0, 0, 0}, 1.0 / (sigma_rad * sigma_rad), info);
}

bool invert6(const Mat6& a, Mat6* inv) {
  for (std::size_t col = 0; col < 6; ++col) {
    std::array<double, 6> e{};
    e[col] = 1.0;
    std::array<double, 6> x{};
    if (!solve_linear<6>(a, e, &x)) {
      return false;
    }
    for (std::size_t r = 0; r < 6; ++r) {
      (*inv)[r][col] = x[r];
    }
  }
  // Symmetrise (the two triangles differ in the last bits).
  for (std::size_t r = 0; r < 6; ++r) {
    for (std::size_t c = r + 1; c < 6; ++c) {
      const double m = 0.5 * ((*inv)[r][c] + (*inv)[c][r]);
      (*inv)[r][c] = (*inv)[c][r] = m;
    }
  }
  return true;
}

Mat6 body_covariance(const Mat6& cov_xi, const CameraPoseCT& pose, const Pose& camera_from_body) {
  // G = dy/dξ by central differences (the map is smooth and cheap).
  Mat6 G{};
  constexpr double kStep = 1e-6;
  for (std::size_t j = 0; j < 6; ++j) {
    std::array<double, 6> xp{}, xm{};
    xp[j] = kStep;
    xm[j] = -kStep;
    const auto yp = body_params(pose, camera_from_body, xp);
    const auto ym = body_params(pose, camera_from_body, xm);
    for (std::size_t i = 0; i < 6; ++i) {
      G[i][j] = det_wrap_pi(yp[i] - ym[i]) / (2.0 * kStep);
    }
  }
  Mat6 GP{};
  for (std::size_t i = 0; i < 6; ++i) {
    for (std::size_t j = 0; j < 6; ++j) {
      double s = 0;
      for (std::size_t k = 0; k < 6; ++k) {
        s += G[i][k] * cov_xi[k][j];
      }
      GP[i][j] = s;
    }
  }
  Mat6 out{};
  for (std::size_t i = 0; i < 6; ++i) {
    for (std::size_t j = 0; j < 6; ++j) {
      double s = 0;
      for (std::size_t k = 0; k < 6; ++k) {
        s += GP[i][k] * G[j][k];
      }
      out[i][j] = s;
    }
  }
  return out;
}

CrossCheck cross_check(const Pose& a, const Mat6& cov_a, const Pose& b, const Mat6& cov_b,
                       double k_sigma) {
  CrossCheck r;
  const EulerZyx ea = det_euler_from_rotation(a.R), eb = det_euler_from_rotation(b.R);
  const std::array<double, 6> diff{a.p.x() - b.p.x(),
                                   a.p.y() - b.p.y(),
                                   a.p.z() - b.p.z(),
                                   det_wrap_pi(ea.roll_rad - eb.roll_rad),
                                   det_wrap_pi(ea.pitch_rad - eb.pitch_rad),
                                   det_wrap_pi(ea.yaw_rad - eb.yaw_rad)};
  for (std::size_t i = 0; i < 6; ++i) {
    const double var = cov_a[i][i] + cov_b[i][i];
    const double ratio = var > 0 ? det_abs(diff[i]) / det_sqrt(var) : 0.0;
    if (ratio > r.worst_ratio || r.worst_axis < 0) {
      r.worst_ratio = ratio;
      r.worst_axis = static_cast<int>(i);
    }
  }
  r.agree = r.worst_ratio <= k_sigma;
  return r;
}

}  // namespace deckhand::moire
