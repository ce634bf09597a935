#include "vision/hmarker/hmarker_integrity.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace deckhand::hmarker {

HistoryValidity history_validity(const CameraModel& camera, const HModel& model,
                                 const MotionBounds& bounds, const PlanarPose& prior, double dt_s,
                                 double max_age_s) {
  HistoryValidity v;
  v.dt_s = dt_s;
  if (!(dt_s >= 0) || dt_s > max_age_s) {
    return v;
  }
  v.have = true;
  v.max_translation_m = bounds.max_translation_m(dt_s) + kPriorSlackM;
  v.max_rotation_rad = bounds.max_rotation_rad(dt_s) + kPriorSlackRad;
  // Largest image displacement of a marker point: lateral translation f·Δ/z, the scale change
  // of its offset from the axis f·r·Δz/z, and a rotation of the camera f·θ·(1 + r²).
  const double f = std::max(camera.intrinsics().fx, camera.intrinsics().fy);
  const double z = prior.t_CT.z();
  const double extent = std::max(model.ring_outer_m, 0.5 * model.length_m);
  const double z_lo = z - v.max_translation_m;
  if (!(z_lo > 0.25 * z) || !(z > 0)) {
    return v;  // it may have come close enough to change everything
  }
  const double r = (std::hypot(prior.t_CT.x(), prior.t_CT.y()) + extent) / z_lo;
  v.displacement_px = f * (v.max_translation_m / z_lo * (1 + r) + v.max_rotation_rad * (1 + r * r));
  // A region grown past a fifth of the frame's size is most of the frame: the full search costs
  // the same and is a first frame's (a failed tracking attempt would run EDLines twice).
  v.track = v.displacement_px <= kMaxTrackShare * std::max(camera.width(), camera.height());
  // The direct fit assigns segments within max(8, 6 % of the H's length) of the prediction first
  // (h_identify.cpp), and neighbouring edges are one stroke apart: inside both, with a margin.
  const double size_px = f * model.length_m / z;
  const double stroke_px = f * model.stroke_m / z;
  v.fit = v.track &&
          v.displacement_px <= 0.8 * std::min(std::max(8.0, 0.06 * size_px), 0.5 * stroke_px);
  v.yaw = v.max_rotation_rad < kYawMarginRad;
  return v;
}

PoseNoise pose_noise(const Mat6& cov_params, const HSigmaModel& model) {
  const auto& a = model.axis_scale;
  const double ka = std::max({a[3], a[4], a[5]}), kp = std::max({a[0], a[1], a[2]});
  PoseNoise n;
  n.rotation_rad = ka * std::sqrt(std::max(cov_params.topLeftCorner<3, 3>().trace(), 0.0));
  n.shift_m = kp * std::sqrt(std::max(cov_params.bottomRightCorner<3, 3>().trace(), 0.0));
  return n;
}

bool consistent_with_prior(const PlanarPose& prior, const PlanarPose& now, const HistoryValidity& v,
                           const PoseNoise& prior_noise, const PoseNoise& now_noise) {
  if (!v.have) {
    return false;
  }
  // The H's labelling is arbitrary up to its half turn (the vertex map has two numberings):
  // compare with the prior and with its twin turned by π about z_T.
  const Mat3 twin = prior.R_CT * Eigen::AngleAxisd(kPi, Vec3::UnitZ()).toRotationMatrix();
  const double rot = std::min(Eigen::AngleAxisd(prior.R_CT.transpose() * now.R_CT).angle(),
                              Eigen::AngleAxisd(twin.transpose() * now.R_CT).angle());
  // The target's position in C moves with the camera's translation and with its rotation about
  // the optical centre (|t|·θ).
  const double shift = (now.t_CT - prior.t_CT).norm();
  const double rot_noise =
      kConsistencySigmas * std::hypot(prior_noise.rotation_rad, now_noise.rotation_rad);
  const double shift_noise =
      kConsistencySigmas * std::hypot(prior_noise.shift_m, now_noise.shift_m);
  return rot <= v.max_rotation_rad + rot_noise &&
         shift <= v.max_translation_m + prior.t_CT.norm() * v.max_rotation_rad + shift_noise;
}

Vec6 output_of(const Pose& T_B) {
  const EulerZyx e = euler_from_rotation(T_B.R);
  Vec6 out;
  out << T_B.p, e.roll_rad, e.pitch_rad, e.yaw_rad;
  return out;
}

Mat6 output_covariance(const PlanarPose& pose_CT, const Mat6& cov_params,
                       const CameraMount& mount) {
  const Vec6 f0 = output_of(body_pose_in_target(pose_CT.target_from_camera(), mount));
  Mat6 J;
  for (int k = 0; k < 6; ++k) {
    constexpr double kStep = 1e-6;
    Vec6 d = Vec6::Zero();
    d(k) = kStep;
    Vec6 df =
        output_of(body_pose_in_target(perturbed(pose_CT, d).target_from_camera(), mount)) - f0;
    for (int a = 3; a < 6; ++a) {
      df(a) = wrap_pi(df(a));
    }
    J.col(k) = df / kStep;
  }
  return J * cov_params * J.transpose();
}

bool h_pose_covariance(const RefineResult& r, const HSigmaModel& m, Mat6& cov_params) {
  const Mat6& info = r.information;
  Eigen::LDLT<Mat6> ldlt(info);
  if (ldlt.info() != Eigen::Success || !(info.diagonal().minCoeff() > 0)) {
    return false;
  }
  // Correlation inflation: N samples over the edges count as Σ n_i / (1 + (n_i − 1) ρ).
  double n_all = 0, n_eff = 0;
  for (int f = 0; f < kFeatureCount; ++f) {
    const double n = r.inliers_by_feature[static_cast<std::size_t>(f)];
    if (n > 0) {
      n_all += n;
      n_eff += n / (1 + (n - 1) * m.edge_correlation);
    }
  }
  const double inflation = n_eff > 0 ? n_all / n_eff : 1.0;
  const double missing =
      r.attempted_h > 0 ? std::clamp(1.0 - double(r.inliers_h) / r.attempted_h, 0.0, 1.0) : 1.0;
  const double s = std::max(r.sigma_px, m.floor_px) * m.scale * (1 + m.missing_gain * missing);
  cov_params = s * s * inflation * ldlt.solve(Mat6::Identity());
  return cov_params.allFinite();
}

Mat6 h_output_covariance(const PlanarPose& pose_CT, const Mat6& cov_params,
                         const CameraMount& mount, const HSigmaModel& model) {
  Mat6 c = output_covariance(pose_CT, cov_params, mount);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      c(i, j) *= model.axis_scale[static_cast<std::size_t>(i)] *
                 model.axis_scale[static_cast<std::size_t>(j)];
    }
  }
  return c;
}

VertexPnp vertex_pnp(std::span<const Vec2> model_vertices, std::span<const Vec2> xn,
                     double floor_normalised, double ratio) {
  VertexPnp out;
  const PnpResult p = solve_planar_pnp(model_vertices, xn);
  if (!p.ok) {
    return out;
  }
  out.ok = true;
  out.best = p.pose;
  out.other = p.alternative;
  out.decisive = p.alternative.rms >= ratio * p.pose.rms;
  const double n = static_cast<double>(xn.size());
  auto cov = [&](const PlanarPose& pose, Mat6& c) {
    Mat6 info;
    PlanarPose q = pose;
    if (!refine_pose_lm(q, model_vertices, xn, LmOptions{0, 0}, &info)) {
      c = Mat6::Identity();
      return;
    }
    // rms² · 2n / (2n − 6): the unbiased residual variance of 2n residuals, 6 parameters.
    const double s2 = std::max(pose.rms * pose.rms * 2 * n / std::max(2 * n - 6, 1.0),
                               floor_normalised * floor_normalised);
    Eigen::LDLT<Mat6> ldlt(info);
    c = ldlt.info() == Eigen::Success ? Mat6(s2 * ldlt.solve(Mat6::Identity()))
                                      : Mat6(Mat6::Identity());
  };
  cov(out.best, out.cov_best);
  cov(out.other, out.cov_other);
  return out;
}

bool outputs_agree(const Vec6& a, const Mat6& cov_a, const Vec6& b, const Mat6& cov_b, double k,
                   double* worst) {
  double w = 0;
  for (int i = 0; i < 6; ++i) {
    double d = a(i) - b(i);
    if (i >= 3) {
      d = wrap_pi(d);
    }
    const double s = std::sqrt(std::max(cov_a(i, i) + cov_b(i, i), 1e-30));
    w = std::max(w, std::abs(d) / s);
  }
  if (worst) {
    *worst = w;
  }
  return w <= k;
}

}  // namespace deckhand::hmarker
