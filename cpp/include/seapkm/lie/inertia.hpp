// Spatial inertia of a rigid body in a body-fixed frame.
//
//   M = [[Theta, m skew(d)], [-m skew(d), m I]],  Theta = Theta_c + m skew(d)^T skew(d)
// with d the centre of mass and Theta_c the inertia about the centre of mass, both in the frame.
#pragma once

#include "seapkm/lie/se3.hpp"

namespace seapkm {

struct SpatialInertia {
  double mass = 0.0;                   // kg
  Vector3 com = Vector3::Zero();       // centre of mass in the body frame, m
  Matrix3 Theta = Matrix3::Zero();     // rotational inertia about the frame origin, kg m^2

  // From mass, centre of mass and inertia about the centre of mass (parallel-axis shift applied).
  static SpatialInertia from_com(double mass, const Vector3& com, const Matrix3& inertia_com) noexcept {
    SpatialInertia I;
    I.mass = mass;
    I.com = com;
    const Matrix3 D = skew(com);
    I.Theta = inertia_com + mass * D.transpose() * D;
    return I;
  }

  // Re-express a body given in frame B (pose of B in frame F = C_FB) in frame F.
  SpatialInertia expressed_in_parent(const Pose& C_FB) const noexcept {
    const Vector3 com_F = C_FB.act(com);
    const Matrix3 D = skew(com);
    const Matrix3 Theta_c = Theta - mass * D.transpose() * D;
    return from_com(mass, com_F, C_FB.R * Theta_c * C_FB.R.transpose());
  }

  bool is_zero() const noexcept { return mass == 0.0 && Theta.isZero(0.0); }

  Matrix6 matrix() const noexcept {
    Matrix6 M;
    const Matrix3 D = skew(com);
    M.topLeftCorner<3, 3>() = Theta;
    M.topRightCorner<3, 3>() = mass * D;
    M.bottomLeftCorner<3, 3>() = -mass * D;
    M.bottomRightCorner<3, 3>() = mass * Matrix3::Identity();
    return M;
  }

  // M V without forming the matrix: (Theta w + m d x v; m (v - d x w)).
  SEAPKM_HOT_INLINE Vector6 apply(const Vector6& V) const noexcept {
    Vector6 W;
    const Vector3 w = V.head<3>();
    const Vector3 v = V.tail<3>();
    W.head<3>() = Theta * w + mass * com.cross(v);
    W.tail<3>() = mass * (v - com.cross(w));
    return W;
  }

  // Kinetic energy 1/2 V^T M V.
  double kinetic_energy(const Vector6& V) const noexcept { return 0.5 * V.dot(apply(V)); }
};

}  // namespace seapkm
