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
SEAPKM_HOT_INLINE Vector6 Ad_apply(const Pose& C, const Vector6& X) noexcept {
  Vector6 Y;
  const Vector3 w = C.R * X.head<3>();
  Y.head<3>() = w;
  Y.tail<3>() = C.r.cross(w) + C.R * X.tail<3>();
  return Y;
}

// Ad_C^-1 X
SEAPKM_HOT_INLINE Vector6 Ad_inv_apply(const Pose& C, const Vector6& X) noexcept {
  Vector6 Y;
  Y.head<3>() = C.R.transpose() * X.head<3>();
  Y.tail<3>() = C.R.transpose() * (X.tail<3>() - C.r.cross(X.head<3>()));
  return Y;
}

// Ad_C^T W: a wrench given in the parent frame, expressed in frame C.
SEAPKM_HOT_INLINE Vector6 Ad_transpose_apply(const Pose& C, const Vector6& W) noexcept {
  Vector6 Y;
  Y.head<3>() = C.R.transpose() * (W.head<3>() - C.r.cross(W.tail<3>()));
  Y.tail<3>() = C.R.transpose() * W.tail<3>();
  return Y;
}

// Ad_C^-T W: a wrench given in frame C, expressed in the parent frame.
SEAPKM_HOT_INLINE Vector6 Ad_inv_transpose_apply(const Pose& C, const Vector6& W) noexcept {
  Vector6 Y;
  const Vector3 f = C.R * W.tail<3>();
  Y.head<3>() = C.R * W.head<3>() + C.r.cross(f);
  Y.tail<3>() = f;
  return Y;
}

// ad_X Y (Lie bracket of twists)
SEAPKM_HOT_INLINE Vector6 ad_apply(const Vector6& X, const Vector6& Y) noexcept {
  Vector6 Z;
  Z.head<3>() = X.head<3>().cross(Y.head<3>());
  Z.tail<3>() = X.tail<3>().cross(Y.head<3>()) + X.head<3>().cross(Y.tail<3>());
  return Z;
}

// ad_X^T W (dual action on a wrench)
SEAPKM_HOT_INLINE Vector6 ad_dual_apply(const Vector6& X, const Vector6& W) noexcept {
  Vector6 Z;
  Z.head<3>() = -X.head<3>().cross(W.head<3>()) - X.tail<3>().cross(W.tail<3>());
  Z.tail<3>() = -X.head<3>().cross(W.tail<3>());
  return Z;
}

// Sparse screws. The model's body frames are world-aligned at home with the origin on the joint
// axis, so a revolute joint's body-fixed screw is X = (e; 0) and a prismatic joint's X = (0; e)
// (only a tip frame off the axis gives a general X). The recursions dispatch on the kind and
// skip the zero half: ad_X Y = (e x w; e x v) or (0; e x w), ad*_X W = (-e x t; -e x f) or
// (-e x f; 0) -- the same values as the general forms (whose extra terms are exact zeros).
enum class ScrewKind : char { general, rotation, translation };

template <ScrewKind K>
SEAPKM_HOT_INLINE Vector6 ad_screw(const Vector6& X, const Vector6& Y) noexcept {
  if constexpr (K == ScrewKind::rotation) {
    Vector6 Z;
    Z.head<3>() = X.head<3>().cross(Y.head<3>());
    Z.tail<3>() = X.head<3>().cross(Y.tail<3>());
    return Z;
  } else if constexpr (K == ScrewKind::translation) {
    Vector6 Z;
    Z.head<3>().setZero();
    Z.tail<3>() = X.tail<3>().cross(Y.head<3>());
    return Z;
  } else {
    return ad_apply(X, Y);
  }
}

template <ScrewKind K>
SEAPKM_HOT_INLINE Vector6 ad_dual_screw(const Vector6& X, const Vector6& W) noexcept {
  if constexpr (K == ScrewKind::rotation) {
    Vector6 Z;
    Z.head<3>() = W.head<3>().cross(X.head<3>());
    Z.tail<3>() = W.tail<3>().cross(X.head<3>());
    return Z;
  } else if constexpr (K == ScrewKind::translation) {
    Vector6 Z;
    Z.head<3>() = W.tail<3>().cross(X.tail<3>());
    Z.tail<3>().setZero();
    return Z;
  } else {
    return ad_dual_apply(X, W);
  }
}

// X . W (the joint force of a wrench)
template <ScrewKind K>
SEAPKM_HOT_INLINE double screw_dot(const Vector6& X, const Vector6& W) noexcept {
  if constexpr (K == ScrewKind::rotation) return X.head<3>().dot(W.head<3>());
  else if constexpr (K == ScrewKind::translation) return X.tail<3>().dot(W.tail<3>());
  else return X.dot(W);
}

// V += X q
template <ScrewKind K>
SEAPKM_HOT_INLINE void add_screw(Vector6& V, const Vector6& X, double q) noexcept {
  if constexpr (K == ScrewKind::rotation) V.head<3>() += X.head<3>() * q;
  else if constexpr (K == ScrewKind::translation) V.tail<3>() += X.tail<3>() * q;
  else V += X * q;
}

}  // namespace seapkm
