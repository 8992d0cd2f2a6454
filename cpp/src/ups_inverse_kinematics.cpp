// Closed-form inverse kinematics of a U-P-S limb with the Paden-Kahan subproblems:
// the leg length gives the prismatic coordinate, the leg direction the two U angles
// (rotation about two intersecting axes), and the remaining rotation the three S angles.
#include <cmath>

#include "seapkm/algorithm/limb_inverse_kinematics.hpp"

namespace seapkm {

namespace {

double wrap_near(double angle, double near) noexcept {
  // remainder(d, 2 pi) is d itself for |d| < pi (the usual case of a warm start): skip the call
  const double d = angle - near;
  return near + (std::abs(d) < M_PI ? d : std::remainder(d, 2.0 * M_PI));
}

// Subproblem 1: angle about unit axis e that turns p into q (components along e ignored).
double rotation_angle(const Vector3& e, const Vector3& p, const Vector3& q) noexcept {
  const Vector3 pp = p - e * e.dot(p);
  const Vector3 qq = q - e * e.dot(q);
  return std::atan2(e.dot(pp.cross(qq)), pp.dot(qq));
}

// Subproblem 2: exp(e1 t1) exp(e2 t2) p = q for unit p, q and non-parallel unit axes through one
// point. Up to two solutions; returns how many (0 if unreachable). With `mirror` (UpsGeometry's
// u_mirror / s_mirror) the second solution is (t1 + pi, phi - t2), without trigonometry.
int two_axis_rotation(const Vector3& e1, const Vector3& e2, const Vector3& p, const Vector3& q,
                      bool mirror, double phi, double t1[2], double t2[2]) noexcept {
  // c = exp(e2 t2) p = exp(-e1 t1) q, written in the basis (e1, e2, e1 x e2)
  const double c12 = e1.dot(e2);
  const double den = c12 * c12 - 1.0;
  const double alpha = (c12 * e2.dot(p) - e1.dot(q)) / den;
  const double beta = (c12 * e1.dot(q) - e2.dot(p)) / den;
  const Vector3 n = e1.cross(e2);
  double gamma2 = (p.squaredNorm() - alpha * alpha - beta * beta - 2.0 * alpha * beta * c12) / n.squaredNorm();
  if (gamma2 < -1e-10) return 0;
  gamma2 = std::max(gamma2, 0.0);
  const double gamma = std::sqrt(gamma2);
  for (int s = 0; s < (mirror ? 1 : 2); ++s) {
    const Vector3 c = alpha * e1 + beta * e2 + (s == 0 ? gamma : -gamma) * n;
    t2[s] = rotation_angle(e2, p, c);
    t1[s] = rotation_angle(e1, c, q);
  }
  if (mirror) {
    t1[1] = t1[0] + M_PI;
    t2[1] = phi - t2[0];
  }
  return 2;
}

// exp(-e t) v: a vector turned back by t about the unit axis e, without forming the matrix.
Vector3 rotate_back(const Vector3& e, double t, const Vector3& v) noexcept {
  const double s = std::sin(t), c = std::cos(t);
  return c * v - s * e.cross(v) + (1.0 - c) * e.dot(v) * e;
}

}  // namespace

// The relations of docs/theory.md section 4 ("The second branch") hold exactly for exactly
// perpendicular axes; 1e-15 admits the rounding of unit vectors (a few ulp) and keeps the second
// branch's error at that level, any larger deviation solves both branches.
void set_ups_second_branches(const std::vector<JointSpec>& j, UpsGeometry& g) noexcept {
  constexpr double kPerpendicular = 1e-15;
  const auto perpendicular = [](const Vector3& a, const Vector3& b) { return std::abs(a.dot(b)) <= kPerpendicular; };
  const auto turned_by_pi = [](const Vector3& e, const Vector3& v) -> Vector3 { return 2.0 * e.dot(v) * e - v; };
  const Vector3 &e1 = j[0].axis, &e2 = j[1].axis, &p = g.home_direction;
  if (perpendicular(e1, e2) && perpendicular(p, e2)) {
    g.u_mirror = true;
    g.u_phi = rotation_angle(e2, p, turned_by_pi(e1, p));  // exp(e2 phi) p = exp(e1 pi) p
  }
  const Vector3 &e4 = j[3].axis, &e5 = j[4].axis, &e6 = j[5].axis;
  if (perpendicular(e4, e5) && perpendicular(e6, e5)) {
    g.s_mirror = true;
    g.s_phi = rotation_angle(e5, e6, turned_by_pi(e4, e6));
    // exp(e4 pi) exp(e5 phi) keeps e6: a turn about e6 by psi
    const Vector3 v = e6.unitOrthogonal();
    g.s_psi = rotation_angle(e6, v, turned_by_pi(e4, axis_rotation(e5, g.s_phi) * v));
  }
}

bool ups_position_ik(const ChainModel& chain, const UpsGeometry& ups, const Pose& platform_home,
                     const Pose& C_p, const Vector6& q_near, Vector6& q) noexcept {
  const auto& j = chain.joint_specs;
  // prismatic: leg length
  const Vector3 leg = C_p.act(ups.platform_point) - ups.base_center;
  const double length = leg.norm();
  if (!(length > 1e-9)) return false;
  q[2] = ups.prismatic_sign * (length - ups.home_length);

  // universal joint: turn the home leg direction into the current one
  double a1[2], a2[2];
  if (two_axis_rotation(j[0].axis, j[1].axis, ups.home_direction, leg / length, ups.u_mirror, ups.u_phi, a1, a2) == 0)
    return false;
  double best = INFINITY;
  for (int s = 0; s < 2; ++s) {
    const double t1 = wrap_near(a1[s], q_near[0]), t2 = wrap_near(a2[s], q_near[1]);
    const double dist = std::abs(t1 - q_near[0]) + std::abs(t2 - q_near[1]);
    if (dist < best) {
      best = dist;
      q[0] = t1;
      q[1] = t2;
    }
  }
  const Matrix3 R_U = axis_rotation(j[0].axis, q[0]) * axis_rotation(j[1].axis, q[1]);

  // spherical joint: the rest of the platform rotation, R_S = exp(e4 q4) exp(e5 q5) exp(e6 q6)
  const Matrix3 R_S = R_U.transpose() * C_p.R * platform_home.R.transpose();
  const Vector3& e4 = j[3].axis;
  const Vector3& e5 = j[4].axis;
  const Vector3& e6 = j[5].axis;
  if (two_axis_rotation(e4, e5, e6, R_S * e6, ups.s_mirror, ups.s_phi, a1, a2) == 0) return false;
  const Vector3 v = e6.unitOrthogonal();
  const Vector3 R_S_v = R_S * v;
  best = INFINITY;
  double a6_first = 0.0;
  for (int s = 0; s < 2; ++s) {
    const double t4 = wrap_near(a1[s], q_near[3]), t5 = wrap_near(a2[s], q_near[4]);
    // any vector normal to e6 fixes the last angle: exp(e6 t6) v = (R4 R5)^T R_S v
    double a6;
    if (s == 1 && ups.s_mirror) {
      a6 = a6_first + ups.s_psi;
    } else {
      const Vector3 w = rotate_back(e4, t4, R_S_v);
      a6 = a6_first = rotation_angle(e6, v, rotate_back(e5, t5, w));
    }
    const double t6 = wrap_near(a6, q_near[5]);
    const double dist = std::abs(t4 - q_near[3]) + std::abs(t5 - q_near[4]) + std::abs(t6 - q_near[5]);
    if (dist < best) {
      best = dist;
      q[3] = t4;
      q[4] = t5;
      q[5] = t6;
    }
  }
  return true;
}

}  // namespace seapkm
