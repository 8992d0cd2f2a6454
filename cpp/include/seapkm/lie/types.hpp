// Fixed-size Eigen types shared by the whole library.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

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

}  // namespace seapkm
