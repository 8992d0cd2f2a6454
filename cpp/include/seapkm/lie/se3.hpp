// SE(3) poses, exp and log of SO(3) and SE(3), exponentials of joint screws.
//
// A pose C = (R, r) maps body coordinates to world coordinates: p_world = R p_body + r.
// Screw coordinates X = (xi; eta), angular part first; hat(X) = [[skew(xi), eta], [0, 0]].
#pragma once

#include <algorithm>
#include <cmath>

#include "seapkm/lie/types.hpp"

namespace seapkm {

struct Pose {
  Matrix3 R = Matrix3::Identity();  // orientation
  Vector3 r = Vector3::Zero();      // position of the frame origin

  Pose() = default;
  Pose(const Matrix3& R_, const Vector3& r_) : R(R_), r(r_) {}

  static Pose Identity() noexcept { return Pose(); }

  Pose operator*(const Pose& other) const noexcept { return Pose(R * other.R, R * other.r + r); }

  Pose inverse() const noexcept {
    Pose inv;
    inv.R = R.transpose();
    inv.r = -(inv.R * r);
    return inv;
  }

  // Transform a point given in this frame to the parent frame.
  Vector3 act(const Vector3& p) const noexcept { return R * p + r; }

  Matrix4 matrix() const noexcept {
    Matrix4 T = Matrix4::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = r;
    return T;
  }
};

// Below this angle the Rodrigues coefficients switch to their Taylor series (error ~ theta^8).
inline constexpr double kSmallAngle = 1e-4;

// 1 - cos(theta) without cancellation: 2 sin^2(theta / 2).
inline double one_minus_cos(double theta) noexcept {
  const double s = std::sin(0.5 * theta);
  return 2.0 * s * s;
}

// exp: so(3) -> SO(3), Rodrigues' formula.
inline Matrix3 exp_so3(const Vector3& w) noexcept {
  const double theta2 = w.squaredNorm();
  const double theta = std::sqrt(theta2);
  double a, b;  // R = I + a skew(w) + b skew(w)^2
  if (theta < kSmallAngle) {
    a = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
  } else {
    a = std::sin(theta) / theta;
    b = one_minus_cos(theta) / theta2;
  }
  const Matrix3 W = skew(w);
  return Matrix3::Identity() + a * W + b * W * W;
}

// log: SO(3) -> so(3), rotation vector with angle in [0, pi].
inline Vector3 log_so3(const Matrix3& R) noexcept {
  const Vector3 axis_sin = unskew(R);  // = sin(theta) * axis
  const double sin_theta = axis_sin.norm();
  const double cos_theta = (R.trace() - 1.0) * 0.5;
  // atan2 keeps theta accurate at every angle (acos loses digits near 0 and pi)
  const double theta = std::atan2(sin_theta, cos_theta);
  if (theta < kSmallAngle) {
    // theta / sin(theta) ~ 1 + theta^2 / 6
    return axis_sin * (1.0 + theta * theta / 6.0);
  }
  if (M_PI - theta < 1e-3) {
    // near pi, sin(theta) -> 0: read the axis from the symmetric part R + R^T = 2 cos I + 2 (1 - cos) a a^T
    const Matrix3 B = (R + R.transpose()) * 0.5 - cos_theta * Matrix3::Identity();
    int k;
    B.diagonal().maxCoeff(&k);
    Vector3 axis = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
    axis.normalize();
    // fix the sign with the (small) skew part
    if (axis.dot(axis_sin) < 0.0) axis = -axis;
    return axis * theta;
  }
  // the unit axis times the angle: dividing by the measured |sin| (not sin(theta)) keeps the
  // angle's rounding error from being amplified by 1 / sin^2 near pi
  return axis_sin * (theta / sin_theta);
}

// Left Jacobian of SO(3): r = Jl(xi) eta in exp_se3.
inline Matrix3 left_jacobian_so3(const Vector3& w) noexcept {
  const double theta2 = w.squaredNorm();
  const double theta = std::sqrt(theta2);
  double b, c;  // Jl = I + b skew(w) + c skew(w)^2
  if (theta < kSmallAngle) {
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
    c = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
  } else {
    b = one_minus_cos(theta) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Matrix3 W = skew(w);
  return Matrix3::Identity() + b * W + c * W * W;
}

inline Matrix3 left_jacobian_inverse_so3(const Vector3& w) noexcept {
  const double theta2 = w.squaredNorm();
  const double theta = std::sqrt(theta2);
  double c;  // Jl^-1 = I - 1/2 skew(w) + c skew(w)^2
  if (theta < kSmallAngle) {
    c = 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0;
  } else {
    // theta sin(theta) / (2 (1 - cos(theta))) = (theta / 2) cot(theta / 2), free of cancellation
    const double half = 0.5 * theta;
    c = (1.0 - half * std::cos(half) / std::sin(half)) / theta2;
  }
  const Matrix3 W = skew(w);
  return Matrix3::Identity() - 0.5 * W + c * W * W;
}

// exp: se(3) -> SE(3) for X = (xi; eta).
inline Pose exp_se3(const Vector6& X) noexcept {
  const Vector3 xi = X.head<3>();
  return Pose(exp_so3(xi), left_jacobian_so3(xi) * X.tail<3>());
}

// log: SE(3) -> se(3), the inverse of exp_se3 for rotation angles below pi.
inline Vector6 log_se3(const Pose& C) noexcept {
  Vector6 X;
  X.head<3>() = log_so3(C.R);
  X.tail<3>() = left_jacobian_inverse_so3(X.head<3>()) * C.r;
  return X;
}

// Rotation by q about the unit axis e:
// R = cos q I + sin q E + (1 - cos q) e e^T (= I + sin q E + (1 - cos q) E^2, written out).
SEAPKM_HOT_INLINE Matrix3 axis_rotation(const Vector3& e, double q) noexcept {
  const double s = std::sin(q), c = std::cos(q), t = 1.0 - c;
  const double x = e.x(), y = e.y(), z = e.z();
  Matrix3 R;
  R << c + t * x * x, t * x * y - s * z, t * x * z + s * y,  //
      t * x * y + s * z, c + t * y * y, t * y * z - s * x,   //
      t * x * z - s * y, t * y * z + s * x, c + t * z * z;
  return R;
}

// exp(hat(X) q) of a revolute joint screw X = (e; eta) with unit axis e:
// R = axis_rotation(e, q), r = (I - R) (e x eta) + e (e . eta) q.
inline Pose exp_revolute(const Vector6& X, double q) noexcept {
  const Vector3 e = X.head<3>();
  const Vector3 eta = X.tail<3>();
  const Matrix3 R = axis_rotation(e, q);
  const Vector3 n = e.cross(eta);
  const Vector3 r = n - R * n + e * (e.dot(eta) * q);
  return Pose(R, r);
}

// exp(hat(X) q) of a prismatic joint screw X = (0; e).
inline Pose exp_prismatic(const Vector6& X, double q) noexcept {
  return Pose(Matrix3::Identity(), X.tail<3>() * q);
}

// Elementary rotations, used for roll-pitch-yaw R = Rx(r) Ry(p) Rz(y).
inline Matrix3 rot_x(double a) noexcept {
  Matrix3 R;
  const double c = std::cos(a), s = std::sin(a);
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
inline Matrix3 rot_y(double a) noexcept {
  Matrix3 R;
  const double c = std::cos(a), s = std::sin(a);
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
inline Matrix3 rot_z(double a) noexcept {
  Matrix3 R;
  const double c = std::cos(a), s = std::sin(a);
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
inline Matrix3 rpy_to_matrix(const Vector3& rpy) noexcept {
  return rot_x(rpy.x()) * rot_y(rpy.y()) * rot_z(rpy.z());
}

}  // namespace seapkm
