#pragma once
// Small fixed-size linear algebra with a fixed order of operations.
//
// Why not Eigen's products: Eigen's vectorised kernels use fused multiply-add intrinsics on
// aarch64 (vfmaq_f64) but separate multiply and add on x86-64/i686, and their summation order
// depends on the packet size, so the same filter would give different last bits on different
// flavours. The estimator's output reaches the replay CSV, which must be byte-identical on every
// architecture. These loops are plain scalar code (the build uses -ffp-contract=off and GCC never
// reassociates floating-point sums), so every flavour computes exactly the same numbers. Eigen
// types are still used as storage, and for element-wise operations, which are exact per lane.
//
// Everything here is a pure function or a value type: reentrant, no allocation.
#include <Eigen/Core>
#include <cmath>

#include "geometry/pose.h"

namespace deckhand::est {

template <int R, int C>
using Mat = Eigen::Matrix<double, R, C>;
template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

// A · B, each coefficient summed in k order.
template <int R, int K, int C>
Mat<R, C> mul(const Mat<R, K>& a, const Mat<K, C>& b) {
  Mat<R, C> out;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      double s = 0.0;
      for (int k = 0; k < K; ++k) {
        s += a(i, k) * b(k, j);
      }
      out(i, j) = s;
    }
  }
  return out;
}

// A · Bᵀ.
template <int R, int K, int C>
Mat<R, C> mul_bt(const Mat<R, K>& a, const Mat<C, K>& b) {
  Mat<R, C> out;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      double s = 0.0;
      for (int k = 0; k < K; ++k) {
        s += a(i, k) * b(j, k);
      }
      out(i, j) = s;
    }
  }
  return out;
}

// A · B for a sparse A (a Jacobian): zero entries of A are skipped. Skipping a term 0·x only
// differs from adding it when x is not finite, which the filters never let into a covariance.
template <int R, int K, int C>
Mat<R, C> mul_sparse_a(const Mat<R, K>& a, const Mat<K, C>& b) {
  Mat<R, C> out;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      double s = 0.0;
      for (int k = 0; k < K; ++k) {
        if (a(i, k) != 0.0) {
          s += a(i, k) * b(k, j);
        }
      }
      out(i, j) = s;
    }
  }
  return out;
}

// A · Bᵀ for a sparse B.
template <int R, int K, int C>
Mat<R, C> mul_bt_sparse_b(const Mat<R, K>& a, const Mat<C, K>& b) {
  Mat<R, C> out;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      double s = 0.0;
      for (int k = 0; k < K; ++k) {
        if (b(j, k) != 0.0) {
          s += a(i, k) * b(j, k);
        }
      }
      out(i, j) = s;
    }
  }
  return out;
}

template <int N>
double dot(const Vec<N>& a, const Vec<N>& b) {
  double s = 0.0;
  for (int i = 0; i < N; ++i) {
    s += a(i) * b(i);
  }
  return s;
}

inline Vec3 mat_vec(const Mat3& m, const Vec3& v) {
  return Vec3(m(0, 0) * v(0) + m(0, 1) * v(1) + m(0, 2) * v(2),
              m(1, 0) * v(0) + m(1, 1) * v(1) + m(1, 2) * v(2),
              m(2, 0) * v(0) + m(2, 1) * v(1) + m(2, 2) * v(2));
}
// mᵀ · v.
inline Vec3 mat_t_vec(const Mat3& m, const Vec3& v) {
  return Vec3(m(0, 0) * v(0) + m(1, 0) * v(1) + m(2, 0) * v(2),
              m(0, 1) * v(0) + m(1, 1) * v(1) + m(2, 1) * v(2),
              m(0, 2) * v(0) + m(1, 2) * v(1) + m(2, 2) * v(2));
}
inline Mat3 mat_mul(const Mat3& a, const Mat3& b) {
  return mul<3, 3, 3>(a, b);
}
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
}
inline double norm(const Vec3& v) {
  return std::sqrt(v(0) * v(0) + v(1) * v(1) + v(2) * v(2));
}
inline Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v(2), v(1),  //
      v(2), 0.0, -v(0),   //
      -v(1), v(0), 0.0;
  return m;
}

// In-place symmetrisation, keeping rounding from breaking the covariance's symmetry.
template <int N>
void symmetrise(Mat<N, N>& p) {
  for (int i = 0; i < N; ++i) {
    for (int j = i + 1; j < N; ++j) {
      const double m = 0.5 * (p(i, j) + p(j, i));
      p(i, j) = m;
      p(j, i) = m;
    }
  }
}

// Inverse of a symmetric positive-definite matrix through Cholesky (N ≤ 6 in practice).
// Returns false, leaving `out` unspecified, when S is not positive definite or not finite.
template <int N>
bool invert_spd(const Mat<N, N>& s, Mat<N, N>& out) {
  Mat<N, N> l = Mat<N, N>::Zero();
  for (int j = 0; j < N; ++j) {
    double d = s(j, j);
    for (int k = 0; k < j; ++k) {
      d -= l(j, k) * l(j, k);
    }
    if (!(d > 0.0) || !std::isfinite(d)) {
      return false;
    }
    l(j, j) = std::sqrt(d);
    for (int i = j + 1; i < N; ++i) {
      double v = s(i, j);
      for (int k = 0; k < j; ++k) {
        v -= l(i, k) * l(j, k);
      }
      l(i, j) = v / l(j, j);
    }
  }
  // inv(L) by forward substitution, then inv(S) = inv(L)ᵀ inv(L).
  Mat<N, N> li = Mat<N, N>::Zero();
  for (int j = 0; j < N; ++j) {
    li(j, j) = 1.0 / l(j, j);
    for (int i = j + 1; i < N; ++i) {
      double v = 0.0;
      for (int k = j; k < i; ++k) {
        v -= l(i, k) * li(k, j);
      }
      li(i, j) = v / l(i, i);
    }
  }
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j) {
      double v = 0.0;
      for (int k = i; k < N; ++k) {
        v += li(k, i) * li(k, j);
      }
      out(i, j) = v;
      out(j, i) = v;
    }
  }
  return true;
}

// Unit quaternion for R_AB (Hamilton convention, w first). Value type; reentrant.
struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;

  Quat operator*(const Quat& o) const {
    return {w * o.w - x * o.x - y * o.y - z * o.z, w * o.x + x * o.w + y * o.z - z * o.y,
            w * o.y - x * o.z + y * o.w + z * o.x, w * o.z + x * o.y - y * o.x + z * o.w};
  }
  Quat conjugate() const { return {w, -x, -y, -z}; }
  Quat normalized() const {
    const double n = std::sqrt(w * w + x * x + y * y + z * z);
    // Keep w ≥ 0 so the same rotation always has the same coefficients.
    const double s = (w < 0.0 ? -1.0 : 1.0) / n;
    return {w * s, x * s, y * s, z * s};
  }
  Mat3 rotation() const {
    Mat3 r;
    r << 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),  //
        2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),   //
        2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y);
    return r;
  }
  // Exp map of a rotation vector [rad]; a series below 1e-4 rad keeps small steps exact.
  static Quat from_rotation_vector(const Vec3& v) {
    const double a2 = v(0) * v(0) + v(1) * v(1) + v(2) * v(2);
    double c, k;  // cos(|v|/2) and sin(|v|/2)/|v|
    if (a2 < 1e-8) {
      c = 1.0 - a2 / 8.0;
      k = 0.5 - a2 / 48.0;
    } else {
      const double a = std::sqrt(a2);
      c = std::cos(0.5 * a);
      k = std::sin(0.5 * a) / a;
    }
    return Quat{c, k * v(0), k * v(1), k * v(2)}.normalized();
  }
  // Shepperd's method: numerically safe for every rotation.
  static Quat from_rotation(const Mat3& r) {
    const double tr = r(0, 0) + r(1, 1) + r(2, 2);
    Quat q;
    if (tr > 0.0) {
      const double s = 2.0 * std::sqrt(1.0 + tr);
      q = {0.25 * s, (r(2, 1) - r(1, 2)) / s, (r(0, 2) - r(2, 0)) / s, (r(1, 0) - r(0, 1)) / s};
    } else if (r(0, 0) > r(1, 1) && r(0, 0) > r(2, 2)) {
      const double s = 2.0 * std::sqrt(1.0 + r(0, 0) - r(1, 1) - r(2, 2));
      q = {(r(2, 1) - r(1, 2)) / s, 0.25 * s, (r(0, 1) + r(1, 0)) / s, (r(0, 2) + r(2, 0)) / s};
    } else if (r(1, 1) > r(2, 2)) {
      const double s = 2.0 * std::sqrt(1.0 + r(1, 1) - r(0, 0) - r(2, 2));
      q = {(r(0, 2) - r(2, 0)) / s, (r(0, 1) + r(1, 0)) / s, 0.25 * s, (r(1, 2) + r(2, 1)) / s};
    } else {
      const double s = 2.0 * std::sqrt(1.0 + r(2, 2) - r(0, 0) - r(1, 1));
      q = {(r(1, 0) - r(0, 1)) / s, (r(0, 2) + r(2, 0)) / s, (r(1, 2) + r(2, 1)) / s, 0.25 * s};
    }
    return q.normalized();
  }
  // Log map: the rotation vector of this rotation, |v| ≤ π.
  Vec3 rotation_vector() const {
    const Quat q = normalized();
    const double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    if (s < 1e-12) {
      return Vec3(2.0 * q.x, 2.0 * q.y, 2.0 * q.z);
    }
    const double angle = 2.0 * std::atan2(s, q.w);
    return Vec3(q.x, q.y, q.z) * (angle / s);
  }
};

// Jacobian of (roll, pitch, yaw) of R·Exp(δθ) with respect to the body-frame rotation error δθ,
// at δθ = 0. Rows roll, pitch, yaw. Singular at pitch = ±90°, far outside the envelope.
inline Mat3 euler_jacobian_body(const Mat3& r) {
  Mat3 j;
  const double den_roll = r(2, 1) * r(2, 1) + r(2, 2) * r(2, 2);
  const double cp = std::sqrt(den_roll);
  j(0, 0) = 1.0;
  j(0, 1) = -r(2, 1) * r(2, 0) / den_roll;
  j(0, 2) = -r(2, 2) * r(2, 0) / den_roll;
  j(1, 0) = 0.0;
  j(1, 1) = r(2, 2) / cp;
  j(1, 2) = -r(2, 1) / cp;
  const double a = r(1, 0), b = r(0, 0);
  const double den_yaw = a * a + b * b;
  j(2, 0) = 0.0;
  j(2, 1) = -(b * r(1, 2) - a * r(0, 2)) / den_yaw;
  j(2, 2) = (b * r(1, 1) - a * r(0, 1)) / den_yaw;
  return j;
}

}  // namespace deckhand::est
