#include "vision/hmarker/planar_pnp.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace deckhand::hmarker {

namespace {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Mat3 exp_so3(const Vec3& w) {
  const double th = w.norm();
  if (th < 1e-12) {
    return Mat3::Identity() + skew(w);
  }
  return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

// Similarity that moves points to zero mean and √2 mean distance (Hartley).
Mat3 normaliser(std::span<const Vec2> pts) {
  Vec2 c = Vec2::Zero();
  for (const Vec2& p : pts) {
    c += p;
  }
  c /= double(pts.size());
  double d = 0;
  for (const Vec2& p : pts) {
    d += (p - c).norm();
  }
  d /= double(pts.size());
  const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
  Mat3 T;
  T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return T;
}

Vec2 apply_h(const Mat3& H, const Vec2& p) {
  const Vec3 q = H * Vec3(p.x(), p.y(), 1.0);
  return {q.x() / q.z(), q.y() / q.z()};
}

// Least-squares translation for a fixed rotation (IPPE's linear step).
std::optional<Vec3> translation_for(const Mat3& R, std::span<const Vec2> model,
                                    std::span<const Vec2> image) {
  Mat3 A = Mat3::Zero();
  Vec3 b = Vec3::Zero();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Vec3 r = R * Vec3(model[i].x(), model[i].y(), 0.0);
    const double u = image[i].x(), v = image[i].y();
    const Vec3 a1(1, 0, -u), a2(0, 1, -v);
    const double b1 = u * r.z() - r.x(), b2 = v * r.z() - r.y();
    A += a1 * a1.transpose() + a2 * a2.transpose();
    b += a1 * b1 + a2 * b2;
  }
  Eigen::FullPivLU<Mat3> lu(A);
  if (!lu.isInvertible()) {
    return std::nullopt;
  }
  return lu.solve(b);
}

}  // namespace

PlanarPose perturbed(const PlanarPose& p, const Vec6& d) {
  PlanarPose q = p;
  const Mat3 E = exp_so3(d.head<3>());
  q.R_CT = E * p.R_CT;
  q.t_CT = p.t_CT + d.tail<3>();
  return q;
}

std::optional<Mat3> homography_dlt(std::span<const Vec2> model, std::span<const Vec2> image) {
  if (model.size() < 4 || model.size() != image.size()) {
    return std::nullopt;
  }
  const Mat3 Tm = normaliser(model), Ti = normaliser(image);
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Vec2 m = apply_h(Tm, model[i]);
    const Vec2 q = apply_h(Ti, image[i]);
    Eigen::Matrix<double, 9, 1> r1, r2;
    r1 << m.x(), m.y(), 1, 0, 0, 0, -q.x() * m.x(), -q.x() * m.y(), -q.x();
    r2 << 0, 0, 0, m.x(), m.y(), 1, -q.y() * m.x(), -q.y() * m.y(), -q.y();
    AtA += r1 * r1.transpose() + r2 * r2.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(AtA);
  if (es.info() != Eigen::Success) {
    return std::nullopt;
  }
  const Eigen::Matrix<double, 9, 1> h = es.eigenvectors().col(0);
  Mat3 Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Mat3 H = Ti.inverse() * Hn * Tm;
  if (std::abs(H(2, 2)) < 1e-300) {
    return std::nullopt;
  }
  H /= H(2, 2);
  return H;
}

std::optional<IppeSolutions> ippe_from_homography(const Mat3& H_in, std::span<const Vec2> model,
                                                  std::span<const Vec2> image) {
  if (model.size() < 4) {
    return std::nullopt;
  }
  // Work with the model centred on its centroid: the Jacobian is taken there.
  Vec2 c = Vec2::Zero();
  for (const Vec2& m : model) {
    c += m;
  }
  c /= double(model.size());
  Mat3 shift;
  shift << 1, 0, c.x(), 0, 1, c.y(), 0, 0, 1;
  Mat3 H = H_in * shift;
  H /= H(2, 2);
  const Vec2 v{H(0, 2), H(1, 2)};
  Eigen::Matrix2d J;
  J << H(0, 0) - H(2, 0) * v.x(), H(0, 1) - H(2, 1) * v.x(), H(1, 0) - H(2, 0) * v.y(),
      H(1, 1) - H(2, 1) * v.y();
  // Rotation taking the optical axis onto the ray through v.
  Mat3 Rv = Mat3::Identity();
  const double t = v.norm();
  if (t > 1e-15) {
    const double s = std::sqrt(t * t + 1.0);
    const double costh = 1.0 / s, sinth = std::sqrt(1.0 - 1.0 / (s * s));
    Mat3 K;
    K << 0, 0, v.x() / t, 0, 0, v.y() / t, -v.x() / t, -v.y() / t, 0;
    Rv = Mat3::Identity() + sinth * K + (1.0 - costh) * K * K;
  }
  Eigen::Matrix<double, 2, 3> P;
  P << 1, 0, -v.x(), 0, 1, -v.y();
  const Eigen::Matrix2d B = P * Rv.leftCols<2>();
  const double det = B.determinant();
  if (std::abs(det) < 1e-300) {
    return std::nullopt;
  }
  const Eigen::Matrix2d A = B.inverse() * J;
  const Eigen::Matrix2d AAT = A * A.transpose();
  const double gamma = std::sqrt(
      0.5 *
      (AAT(0, 0) + AAT(1, 1) +
       std::sqrt((AAT(0, 0) - AAT(1, 1)) * (AAT(0, 0) - AAT(1, 1)) + 4.0 * AAT(0, 1) * AAT(0, 1))));
  if (!(gamma > 0)) {
    return std::nullopt;
  }
  const Eigen::Matrix2d R22 = A / gamma;
  const Eigen::Matrix2d h = Eigen::Matrix2d::Identity() - R22.transpose() * R22;
  Eigen::Vector2d b{std::sqrt(std::max(h(0, 0), 0.0)), std::sqrt(std::max(h(1, 1), 0.0))};
  if (h(0, 1) < 0) {
    b.y() = -b.y();
  }
  const Vec3 d = Vec3(R22(0, 0), R22(1, 0), b.x()).cross(Vec3(R22(0, 1), R22(1, 1), b.y()));
  Mat3 R1, R2;
  R1 << R22(0, 0), R22(0, 1), d.x(), R22(1, 0), R22(1, 1), d.y(), b.x(), b.y(), d.z();
  R2 << R22(0, 0), R22(0, 1), -d.x(), R22(1, 0), R22(1, 1), -d.y(), -b.x(), -b.y(), d.z();
  R1 = Rv * R1;
  R2 = Rv * R2;
  IppeSolutions out;
  const Mat3* Rs[2] = {&R1, &R2};
  PlanarPose* outs[2] = {&out.first, &out.second};
  for (int k = 0; k < 2; ++k) {
    // Orthonormalise (numerical safety) and solve the translation on the original model.
    Eigen::JacobiSVD<Mat3> svd(*Rs[k], Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3 R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) {
      R = -R;
    }
    const auto tr = translation_for(R, model, image);
    if (!tr) {
      return std::nullopt;
    }
    outs[k]->R_CT = R;
    outs[k]->t_CT = *tr;
    outs[k]->rms = reprojection_rms(*outs[k], model, image);
  }
  return out;
}

double reprojection_rms(const PlanarPose& pose, std::span<const Vec2> model,
                        std::span<const Vec2> image) {
  double s = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Vec3 X = pose.R_CT * Vec3(model[i].x(), model[i].y(), 0.0) + pose.t_CT;
    if (!(X.z() > 0)) {
      return 1e9;
    }
    s += (Vec2(X.x() / X.z(), X.y() / X.z()) - image[i]).squaredNorm();
  }
  return std::sqrt(s / double(std::max<std::size_t>(model.size(), 1)));
}

namespace {

// Cost, JᵀWJ and JᵀWr of the reprojection error at `pose`.
double normal_equations(const PlanarPose& pose, std::span<const Vec2> model,
                        std::span<const Vec2> image, double huber_k, Mat6& JtJ, Vec6& Jtr) {
  JtJ.setZero();
  Jtr.setZero();
  double cost = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Vec3 RX = pose.R_CT * Vec3(model[i].x(), model[i].y(), 0.0);
    const Vec3 X = RX + pose.t_CT;
    if (!(X.z() > 1e-9)) {
      return 1e300;
    }
    const double iz = 1.0 / X.z();
    const Vec2 r{X.x() * iz - image[i].x(), X.y() * iz - image[i].y()};
    Eigen::Matrix<double, 2, 3> dp;
    dp << iz, 0, -X.x() * iz * iz, 0, iz, -X.y() * iz * iz;
    Eigen::Matrix<double, 3, 6> dX;
    dX.leftCols<3>() = -skew(RX);
    dX.rightCols<3>() = Mat3::Identity();
    const Eigen::Matrix<double, 2, 6> Ji = dp * dX;
    double w = 1.0;
    const double rn = r.norm();
    if (huber_k > 0 && rn > huber_k) {
      w = huber_k / rn;
      cost += 2 * huber_k * rn - huber_k * huber_k;
    } else {
      cost += rn * rn;
    }
    JtJ += w * Ji.transpose() * Ji;
    Jtr += w * Ji.transpose() * r;
  }
  return cost;
}

}  // namespace

bool refine_pose_lm(PlanarPose& pose, std::span<const Vec2> model, std::span<const Vec2> image,
                    const LmOptions& options, Mat6* information) {
  Mat6 JtJ;
  Vec6 Jtr;
  double cost = normal_equations(pose, model, image, options.huber_k, JtJ, Jtr);
  if (!(cost < 1e299)) {
    return false;
  }
  double lambda = 1e-3;
  for (int it = 0; it < options.max_iterations; ++it) {
    Mat6 A = JtJ;
    for (int k = 0; k < 6; ++k) {
      A(k, k) += lambda * std::max(JtJ(k, k), 1e-12);
    }
    const Vec6 delta = A.ldlt().solve(-Jtr);
    if (!delta.allFinite()) {
      return false;
    }
    const PlanarPose trial = perturbed(pose, delta);
    Mat6 JtJ2;
    Vec6 Jtr2;
    const double cost2 = normal_equations(trial, model, image, options.huber_k, JtJ2, Jtr2);
    if (cost2 < cost) {
      const bool converged = cost - cost2 < 1e-14 * cost + 1e-30 || delta.norm() < 1e-13;
      pose = trial;
      cost = cost2;
      JtJ = JtJ2;
      Jtr = Jtr2;
      lambda = std::max(lambda * 0.1, 1e-9);
      if (converged) {
        break;
      }
    } else {
      lambda *= 10;
      if (lambda > 1e8) {
        break;
      }
    }
  }
  pose.rms = reprojection_rms(pose, model, image);
  if (information) {
    *information = JtJ;
  }
  return true;
}

PnpResult solve_planar_pnp(std::span<const Vec2> model, std::span<const Vec2> image,
                           const PnpPriors& priors, const LmOptions& lm) {
  PnpResult res;
  const auto H = homography_dlt(model, image);
  if (!H) {
    return res;
  }
  const auto sols = ippe_from_homography(*H, model, image);
  if (!sols) {
    return res;
  }
  PlanarPose a = sols->first, b = sols->second;
  Mat6 ia = Mat6::Zero(), ib = Mat6::Zero();
  const bool oka = refine_pose_lm(a, model, image, lm, &ia);
  const bool okb = refine_pose_lm(b, model, image, lm, &ib);
  if (!oka && !okb) {
    return res;
  }
  if (!okb || (oka && a.rms <= b.rms)) {
    res.pose = a;
    res.alternative = b;
    res.information = ia;
  } else {
    res.pose = b;
    res.alternative = a;
    res.information = ib;
    std::swap(ia, ib);
  }
  res.ok = true;
  res.choice = PnpChoice::kReprojection;
  // Nearly equal errors: the two are the plane's mirror ambiguity, decide by the priors.
  const bool ambiguous = oka && okb && res.alternative.rms < priors.ambiguity_ratio * res.pose.rms;
  if (ambiguous) {
    res.choice = PnpChoice::kUnresolved;
    auto swap_if = [&](bool alternative_better) {
      if (alternative_better) {
        std::swap(res.pose, res.alternative);
        std::swap(res.information, ib);
      }
    };
    // By the plane normal z_T in C: the same for either labelling of a symmetric target.
    const Vec3 za = res.pose.R_CT.col(2), zb = res.alternative.R_CT.col(2);
    const double separation = std::acos(std::clamp(za.dot(zb), -1.0, 1.0));
    if (priors.previous_R_CT && separation > 2 * priors.previous_max_rotation_rad) {
      const double ca = priors.previous_R_CT->col(2).dot(za);
      const double cb = priors.previous_R_CT->col(2).dot(zb);
      swap_if(cb > ca);
      res.choice = PnpChoice::kContinuity;
    } else if (priors.expected_z_T_in_C) {
      const double da = res.pose.R_CT.col(2).dot(*priors.expected_z_T_in_C);
      const double db = res.alternative.R_CT.col(2).dot(*priors.expected_z_T_in_C);
      swap_if(db > da);
      res.choice = PnpChoice::kGravity;
    }
  }
  return res;
}

}  // namespace deckhand::hmarker
