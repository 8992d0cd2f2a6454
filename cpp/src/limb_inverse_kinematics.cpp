#include "seapkm/algorithm/limb_inverse_kinematics.hpp"

#include <cmath>

#include "seapkm/algorithm/jacobian_derivatives.hpp"

namespace seapkm {

namespace {

// pose error of the terminal frame, in the terminal frame: (log(R_n^T R_p); R_n^T (r_p - r_n))
Vector6 pose_error(const Pose& C_n, const Pose& C_p) noexcept {
  Vector6 e;
  e.head<3>() = log_so3(C_n.R.transpose() * C_p.R);
  e.tail<3>() = C_n.R.transpose() * (C_p.r - C_n.r);
  return e;
}

PkmStatus fail(PkmData& data, PkmStatus status, int l, int joint, double value) noexcept {
  data.status = status;
  data.failed_limb = l;
  data.failed_joint = joint;
  data.failed_value = value;
  return status;
}

// Inverse of a 3 x 3 matrix [c0 c1 c2] by cofactors: rows c1 x c2, c2 x c0, c0 x c1 over det.
bool inverse3(const Matrix3& M, Matrix3& Minv) noexcept {
  const Vector3 r0 = M.col(1).cross(M.col(2)), r1 = M.col(2).cross(M.col(0)), r2 = M.col(0).cross(M.col(1));
  const double det = M.col(0).dot(r0);
  if (!(det != 0.0) || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  Minv.row(0) = r0.transpose() * inv;
  Minv.row(1) = r1.transpose() * inv;
  Minv.row(2) = r2.transpose() * inv;
  return true;
}

// Inverse of a U-P-S limb's terminal Jacobian by its block structure. About the S centre s (the
// moment v' = v - s x w), the three S columns are (w; 0) and the P column (0; d):
//   J' = [[W_U, 0, W_S], [V'_U, d, 0]],  J' = T J with T = [[I, 0], [-skew(s), I]],
// so x_UP = P (y_v - s x y_w) with P = [V'_U d]^-1 and x_S = Q (y_w - W_U x_U) with Q = W_S^-1:
//   J^-1 = [[-P S, P], [Q + K S, -K]],  S = skew(s), K = Q W_U P_{0:2}.
// Two 3 x 3 inverses instead of a 6 x 6 elimination. Returns false (caller falls back to the
// general inverse) if the columns do not have that structure to rounding, or a block is singular.
bool ups_jacobian_inverse(const Matrix6& J, const Vector3& s, Matrix6& J_inv) noexcept {
  const double tol = 1e-12 * (1.0 + s.norm());
  if (J.col(2).head<3>().cwiseAbs().maxCoeff() > tol) return false;
  for (int k = 3; k < 6; ++k) {
    const Vector3 w = J.col(k).head<3>();
    if ((J.col(k).tail<3>() - s.cross(w)).cwiseAbs().maxCoeff() > tol * (1.0 + w.norm())) return false;
  }
  Matrix3 M, W_S, P, Q;
  M.col(0) = J.col(0).tail<3>() - s.cross(J.col(0).head<3>());
  M.col(1) = J.col(1).tail<3>() - s.cross(J.col(1).head<3>());
  M.col(2) = J.col(2).tail<3>();
  W_S = J.block<3, 3>(0, 3);
  if (!inverse3(M, P) || !inverse3(W_S, Q)) return false;
  const Matrix3 K = Q * (J.block<3, 2>(0, 0) * P.topRows<2>());
  const Matrix3 S = skew(s);
  J_inv.topLeftCorner<3, 3>().noalias() = -P * S;
  J_inv.topRightCorner<3, 3>() = P;
  J_inv.bottomLeftCorner<3, 3>() = Q;
  J_inv.bottomLeftCorner<3, 3>().noalias() += K * S;
  J_inv.bottomRightCorner<3, 3>() = -K;
  return J_inv.allFinite();
}

// Left inverse J^+ = (J^T J)^-1 J^T of a 6 x n Jacobian (n < 6) zero-padded to 6 x 6: the unused
// block of J^T J is set to the identity so one fixed-size inverse serves; rows >= n of J^+ are zero.
bool left_inverse(const Matrix6& J_padded, int n, Matrix6& J_plus) noexcept {
  Matrix6 N = J_padded.transpose() * J_padded;
  for (int k = n; k < 6; ++k) N(k, k) = 1.0;
  Matrix6 N_inv;
  if (!inverse6(N, N_inv)) return false;
  J_plus.noalias() = N_inv * J_padded.transpose();
  return J_plus.allFinite();
}

// The same J^+ from J = Q R by modified Gram-Schmidt, J^+ = R^-1 Q^T: its rounding grows with
// cond(J) where the normal equations' grows with cond(J)^2, which A u = b then amplifies
// (docs/performance.md, general models). For the rates and projections; Newton's steps keep
// left_inverse (its converged q does not depend on how the steps were rounded). The general-limb
// lanes (chain_lanes_kernel.inl) compute it by the same algorithm.
bool left_inverse_qr(const Matrix6& J_padded, int n, Matrix6& J_plus) noexcept {
  Vector6 Qc[kPlatformDof];
  double R[kPlatformDof][kPlatformDof], inv_diag[kPlatformDof];
  for (int j = 0; j < n; ++j) {
    Vector6 v = J_padded.col(j);
    for (int i = 0; i < j; ++i) {
      R[i][j] = Qc[i].dot(v);
      v -= R[i][j] * Qc[i];
    }
    const double d = v.squaredNorm();
    if (!(d > 0.0)) return false;
    inv_diag[j] = 1.0 / std::sqrt(d);
    Qc[j] = inv_diag[j] * v;
  }
  J_plus.setZero();
  for (int k = n - 1; k >= 0; --k) {
    Vector6 r = Qc[k];
    for (int m = k + 1; m < n; ++m) r -= R[k][m] * J_plus.row(m).transpose();
    J_plus.row(k) = (inv_diag[k] * r).transpose();
  }
  return J_plus.allFinite();
}

// |rhs - J J^+ rhs|_inf within the consistency tolerance (limbs of fewer than 6 joints)
bool consistent(const Matrix6& J, const Vector6& rhs, const Vector6& solution, double tolerance,
                double* residual) noexcept {
  *residual = (rhs - J * solution).cwiseAbs().maxCoeff();
  return *residual <= tolerance * (rhs.cwiseAbs().maxCoeff() + 1e-3);
}

}  // namespace

PkmStatus limb_position_ik(const PkmModel& model, PkmData& data, int l, const PkmOptions& options) noexcept {
  const ChainModel& chain = model.limbs[l];
  ChainData& cd = data.limb[l];
  Vector6 q = data.q.col(l);
  const int n = chain.n;

  double residual = INFINITY;
  bool converged = false;
  if (model.ups[l].valid) {
    Vector6 q_closed;
    if (!ups_position_ik(chain, model.ups[l], model.platform_home, data.C_p, q, q_closed))
      return fail(data, PkmStatus::unreachable, l, -1, 0.0);
    q = q_closed;
    // the closed form is exact (residuals ~1e-16 measured): accept it after one forward
    // kinematics and a cheap residual, |R_n - R_p|_F / sqrt 2 (= the angle to first order) and the
    // position error; Newton polishes only if that is above half the tolerance
    forward_kinematics(chain, cd, q);
    const Pose& C_n = cd.C[n - 1];
    const double e_rot2 = 0.5 * (C_n.R - data.C_p.R).squaredNorm();
    const double e_pos2 = (C_n.r - data.C_p.r).squaredNorm();
    residual = std::sqrt(e_rot2 + e_pos2);
    converged = residual <= 0.5 * options.newton_tolerance;
  }
  // Newton on the forward kinematics: polishes the closed form if needed, solves general limbs
  for (int it = 0; !converged && it <= options.newton_max_iterations; ++it) {
    forward_kinematics(chain, cd, q);
    const Vector6 e = pose_error(cd.C[n - 1], data.C_p);
    residual = e.norm();
    if (!std::isfinite(residual)) break;
    if (residual <= options.newton_tolerance || it == options.newton_max_iterations) break;
    terminal_jacobian(chain, cd);
    Vector6 step;
    if (n == kPlatformDof) {
      const Eigen::Map<const Matrix6> J(cd.J.data());
      Eigen::PartialPivLU<Matrix6>& lu = data.limb_lu[l];
      lu.compute(J);
      step = lu.solve(e);
    } else {
      // Gauss-Newton by the left inverse: converges to the pose where the limb can reach it; an
      // unreachable pose leaves a residual and fails below
      Matrix6& J_pad = data.limb_padded[l].J;
      J_pad.leftCols(n) = cd.J;
      if (!left_inverse(J_pad, n, data.limb_J_inv[l])) break;
      step = data.limb_J_inv[l] * e;
    }
    if (!step.allFinite()) break;
    // limit the step so a far-off guess does not jump branches
    const double scale = std::min(1.0, 0.5 / std::max(step.cwiseAbs().maxCoeff(), 1e-300));
    q += scale * step;
  }
  // a converged Newton may still have landed on a configuration beyond reach: check the residual
  if (!(residual <= std::max(options.newton_tolerance, 1e-9) * 100.0)) {
    return fail(data, model.ups[l].valid ? PkmStatus::unreachable : PkmStatus::ik_not_converged, l, -1,
                residual);
  }
  if (options.check_joint_limits) {
    for (int k = 0; k < n; ++k)
      if (q[k] < chain.lower[k] || q[k] > chain.upper[k]) return fail(data, PkmStatus::joint_limit, l, k, q[k]);
  }
  data.q.col(l) = q;
  terminal_jacobian(chain, cd);
  return PkmStatus::ok;
}

PkmStatus limb_higher_order_ik(const PkmModel& model, PkmData& data, int l, const PkmOptions& options) noexcept {
  return limb_derivative_ik(model, data, l, options, 4);
}

namespace {

// limb_derivative_ik for a limb of fewer than 6 joints: J^+ instead of J^-1, and every right-hand
// side checked to lie in range(J) (docs/theory.md section 9)
PkmStatus limb_derivative_ik_general(const PkmModel& model, PkmData& data, int l, const PkmOptions& options,
                                     int max_order) noexcept {
  const ChainModel& chain = model.limbs[l];
  ChainData& cd = data.limb[l];
  const int n = chain.n;
  PaddedJacobians& p = data.limb_padded[l];
  p.J.leftCols(n) = cd.J;
  Matrix6& J_plus = data.limb_J_inv[l];
  const bool inverted = left_inverse_qr(p.J, n, J_plus);
  const double cond = inverted ? p.J.cwiseAbs().colwise().sum().maxCoeff() *
                                     J_plus.cwiseAbs().colwise().sum().maxCoeff()
                               : INFINITY;
  data.limb_condition[l] = cond;
  if (!(cond <= options.max_condition)) return fail(data, PkmStatus::limb_singular, l, -1, cond);

  auto dq = data.dq.col(l), d2q = data.d2q.col(l), d3q = data.d3q.col(l), d4q = data.d4q.col(l);
  double residual = 0.0;
  const double tol = options.consistency_tolerance;
  auto check = [&](const Vector6& rhs, const Vector6& sol, int order) {
    if (consistent(p.J, rhs, sol, tol, &residual)) return true;
    fail(data, PkmStatus::inconsistent_motion, l, -1, residual);
    data.failed_order = order;
    return false;
  };
  Vector6 rhs = data.V_p;
  dq.noalias() = J_plus * rhs;
  if (!check(rhs, dq, 1)) return data.status;
  jacobian_derivative_order(chain, cd, dq, d2q, d3q, 1);
  p.dJ.leftCols(n) = cd.dJ;
  rhs = data.dV_p - p.dJ * dq;
  d2q.noalias() = J_plus * rhs;
  if (!check(rhs, d2q, 2)) return data.status;
  if (max_order <= 2) return PkmStatus::ok;
  jacobian_derivative_order(chain, cd, dq, d2q, d3q, 2);
  p.d2J.leftCols(n) = cd.d2J;
  rhs = data.d2V_p - 2.0 * p.dJ * d2q - p.d2J * dq;
  d3q.noalias() = J_plus * rhs;
  if (!check(rhs, d3q, 3)) return data.status;
  jacobian_derivative_order(chain, cd, dq, d2q, d3q, 3);
  p.d3J.leftCols(n) = cd.d3J;
  rhs = data.d3V_p - 3.0 * p.dJ * d3q - 3.0 * p.d2J * d2q - p.d3J * dq;
  d4q.noalias() = J_plus * rhs;
  if (!check(rhs, d4q, 4)) return data.status;
  return PkmStatus::ok;
}

}  // namespace

PkmStatus limb_derivative_ik(const PkmModel& model, PkmData& data, int l, const PkmOptions& options,
                             int max_order) noexcept {
  const ChainModel& chain = model.limbs[l];
  if (chain.n != kPlatformDof) return limb_derivative_ik_general(model, data, l, options, max_order);
  ChainData& cd = data.limb[l];
  // PKM limbs have kPlatformDof joints: the Jacobian and its derivatives are 6 x 6
  const Eigen::Map<const Matrix6> J(cd.J.data()), dJ(cd.dJ.data()), d2J(cd.d2J.data()), d3J(cd.d3J.data());
  // one inverse serves every order here and the wrench projections of the dynamics; it also gives
  // the exact 1-norm condition number (cheaper than an LU's estimate)
  Matrix6& J_inv = data.limb_J_inv[l];
  // U-P-S limbs: by the block structure of J (the general elimination if that does not apply)
  const bool inverted = (model.ups[l].valid && ups_jacobian_inverse(J, model.ups[l].platform_point, J_inv)) ||
                        inverse6(J, J_inv);
  const double cond = inverted ? J.cwiseAbs().colwise().sum().maxCoeff() *
                                     J_inv.cwiseAbs().colwise().sum().maxCoeff()
                               : INFINITY;
  data.limb_condition[l] = cond;
  if (!(cond <= options.max_condition)) return fail(data, PkmStatus::limb_singular, l, -1, cond);

  // each order needs the Jacobian derivatives of the orders below it: interleave
  auto dq = data.dq.col(l), d2q = data.d2q.col(l), d3q = data.d3q.col(l), d4q = data.d4q.col(l);
  dq.noalias() = J_inv * data.V_p;
  jacobian_derivative_order(chain, cd, dq, d2q, d3q, 1);
  d2q.noalias() = J_inv * (data.dV_p - dJ * dq);
  if (max_order <= 2) return PkmStatus::ok;
  jacobian_derivative_order(chain, cd, dq, d2q, d3q, 2);
  d3q.noalias() = J_inv * (data.d2V_p - 2.0 * dJ * d2q - d2J * dq);
  jacobian_derivative_order(chain, cd, dq, d2q, d3q, 3);
  d4q.noalias() = J_inv * (data.d3V_p - 3.0 * dJ * d3q - 3.0 * d2J * d2q - d3J * dq);
  return PkmStatus::ok;
}

}  // namespace seapkm
