// Adjoint operators of SE(3) and se(3), as 6x6 matrices and as matrix-free applications.
//
// Twists X = (xi; eta) and wrenches W = (t; f), angular part first.
//   Ad_C   = [[R, 0], [skew(r) R, R]]        C hat(X) C^-1 = hat(Ad_C X)
//   ad_X   = [[skew(xi), 0], [skew(eta), skew(xi)]]   [hat(X), hat(Y)] = hat(ad_X Y)
//   ad*_X  = ad_X^T (acts on wrenches)
// The matrix-free forms are what the recursions use: no 6x6 matrix is formed there.
#pragma once

#include "seapkm/lie/se3.hpp"

namespace seapkm {

inline Matrix6 Ad(const Pose& C) noexcept {
  Matrix6 M;
  M.topLeftCorner<3, 3>() = C.R;
  M.topRightCorner<3, 3>().setZero();
  M.bottomLeftCorner<3, 3>() = skew(C.r) * C.R;
  M.bottomRightCorner<3, 3>() = C.R;
  return M;
}

inline Matrix6 Ad_inv(const Pose& C) noexcept {
  Matrix6 M;
  M.topLeftCorner<3, 3>() = C.R.transpose();
  M.topRightCorner<3, 3>().setZero();
  M.bottomLeftCorner<3, 3>() = -C.R.transpose() * skew(C.r);
  M.bottomRightCorner<3, 3>() = C.R.transpose();
  return M;
}

inline Matrix6 ad(const Vector6& X) noexcept {
  Matrix6 M;
  M.topLeftCorner<3, 3>() = skew(X.head<3>());
  M.topRightCorner<3, 3>().setZero();
  M.bottomLeftCorner<3, 3>() = skew(X.tail<3>());
  M.bottomRightCorner<3, 3>() = skew(X.head<3>());
  return M;
}

inline Matrix6 ad_dual(const Vector6& X) noexcept { return ad(X).transpose(); }

// Ad_C X
inline Vector6 Ad_apply(const Pose& C, const Vector6& X) noexcept {
  Vector6 Y;
  const Vector3 w = C.R * X.head<3>();
  Y.head<3>() = w;
  Y.tail<3>() = C.r.cross(w) + C.R * X.tail<3>();
  return Y;
}

// Ad_C^-1 X
inline Vector6 Ad_inv_apply(const Pose& C, const Vector6& X) noexcept {
  Vector6 Y;
  Y.head<3>() = C.R.transpose() * X.head<3>();
  Y.tail<3>() = C.R.transpose() * (X.tail<3>() - C.r.cross(X.head<3>()));
  return Y;
}

// Ad_C^T W: a wrench given in the parent frame, expressed in frame C.
inline Vector6 Ad_transpose_apply(const Pose& C, const Vector6& W) noexcept {
  Vector6 Y;
  Y.head<3>() = C.R.transpose() * (W.head<3>() - C.r.cross(W.tail<3>()));
  Y.tail<3>() = C.R.transpose() * W.tail<3>();
  return Y;
}

// Ad_C^-T W: a wrench given in frame C, expressed in the parent frame.
inline Vector6 Ad_inv_transpose_apply(const Pose& C, const Vector6& W) noexcept {
  Vector6 Y;
  const Vector3 f = C.R * W.tail<3>();
  Y.head<3>() = C.R * W.head<3>() + C.r.cross(f);
  Y.tail<3>() = f;
  return Y;
}

// ad_X Y (Lie bracket of twists)
inline Vector6 ad_apply(const Vector6& X, const Vector6& Y) noexcept {
  Vector6 Z;
  Z.head<3>() = X.head<3>().cross(Y.head<3>());
  Z.tail<3>() = X.tail<3>().cross(Y.head<3>()) + X.head<3>().cross(Y.tail<3>());
  return Z;
}

// ad_X^T W (dual action on a wrench)
inline Vector6 ad_dual_apply(const Vector6& X, const Vector6& W) noexcept {
  Vector6 Z;
  Z.head<3>() = -X.head<3>().cross(W.head<3>()) - X.tail<3>().cross(W.tail<3>());
  Z.tail<3>() = -X.head<3>().cross(W.tail<3>());
  return Z;
}

}  // namespace seapkm
