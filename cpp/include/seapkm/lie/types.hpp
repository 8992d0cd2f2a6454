// Fixed-size Eigen types shared by the whole library.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <utility>
#include <Eigen/Geometry>

// Small hot helpers (a few cross products or 3x3 products) that GCC would otherwise call out of
// line: forced inline, so the recursions keep their operands in registers.
#if defined(__GNUC__) || defined(__clang__)
#define SEAPKM_HOT_INLINE inline __attribute__((always_inline))
#else
#define SEAPKM_HOT_INLINE inline
#endif

namespace seapkm {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Matrix4 = Eigen::Matrix4d;
// A twist (omega; v) or a wrench (moment; force): angular part first.
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// Skew-symmetric matrix of a: skew(a) * b == a.cross(b).
inline Matrix3 skew(const Vector3& a) noexcept {
  Matrix3 S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

inline Vector3 unskew(const Matrix3& S) noexcept {
  return Vector3(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1)) * 0.5;
}

// Inverse of a 6 x 6 matrix by Gauss-Jordan elimination with partial pivoting, fixed size and
// allocation free (about 400 multiply-adds, a fraction of a PartialPivLU plus its inverse).
// Returns false (Ainv unspecified) if a pivot is zero or not finite.
inline bool inverse6(const Matrix6& A, Matrix6& Ainv) noexcept {
  // row-major working copies: rows are what Gauss-Jordan combines
  double m[6][6], v[6][6];
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) {
      m[r][c] = A(r, c);
      v[r][c] = r == c ? 1.0 : 0.0;
    }
  for (int c = 0; c < 6; ++c) {
    int p = c;
    double best = std::abs(m[c][c]);
    for (int r = c + 1; r < 6; ++r)
      if (std::abs(m[r][c]) > best) {
        best = std::abs(m[r][c]);
        p = r;
      }
    if (!(best > 0.0) || !std::isfinite(best)) return false;
    if (p != c)
      for (int j = 0; j < 6; ++j) {
        std::swap(m[p][j], m[c][j]);
        std::swap(v[p][j], v[c][j]);
      }
    const double inv_pivot = 1.0 / m[c][c];
    for (int j = 0; j < 6; ++j) {
      m[c][j] *= inv_pivot;
      v[c][j] *= inv_pivot;
    }
    for (int r = 0; r < 6; ++r) {
      if (r == c) continue;
      const double f = m[r][c];
      for (int j = 0; j < 6; ++j) {
        m[r][j] -= f * m[c][j];
        v[r][j] -= f * v[c][j];
      }
    }
  }
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) Ainv(r, c) = v[r][c];
  return true;
}

}  // namespace seapkm
