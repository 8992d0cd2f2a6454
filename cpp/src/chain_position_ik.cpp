// The position IK of a limb for the general-limb lanes (chain_lanes.cpp). Fewer than six joints:
// the scalar route's Gauss-Newton (limb_inverse_kinematics.cpp), with each step from the n x n
// normal equations J^T J step = J^T e by a Cholesky factor instead of the left inverse through a
// 6 x 6 inverse of the identity-padded J^T J, which was the largest single cost of the general
// route (docs/performance.md, general models). Same iterations, stopping rule, step limit and
// acceptance test; any failure returns false and the scalar route redoes the sample.
#include "chain_position_ik.hpp"

#include <algorithm>
#include <cmath>

#include "seapkm/algorithm/jacobian_derivatives.hpp"
#include "seapkm/algorithm/limb_inverse_kinematics.hpp"

namespace seapkm {

namespace {

// step = (J^T J)^-1 J^T e for the n columns of J (n <= 5); false if J^T J is not positive definite
bool normal_equations_step(const Matrix6X& J, int n, const Vector6& e, double* step) noexcept {
  double L[5][5], y[5];
  for (int j = 0; j < n; ++j) {
    double d = J.col(j).squaredNorm();
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if (!(d > 0.0)) return false;
    L[j][j] = std::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      double v = J.col(i).dot(J.col(j));
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
      L[i][j] = v / L[j][j];
    }
  }
  for (int k = 0; k < n; ++k) {
    double v = J.col(k).dot(e);
    for (int m = 0; m < k; ++m) v -= L[k][m] * y[m];
    y[k] = v / L[k][k];
  }
  for (int k = n - 1; k >= 0; --k) {
    double v = y[k];
    for (int m = k + 1; m < n; ++m) v -= L[m][k] * step[m];
    step[k] = v / L[k][k];
  }
  return true;
}

}  // namespace

bool chain_lanes_position_ik(const PkmModel& model, PkmData& data, int l, const PkmOptions& options) noexcept {
  const ChainModel& chain = model.limbs[l];
  ChainData& cd = data.limb[l];
  const int n = chain.n;
  // six joints (J square: Newton by its LU) and U-P-S limbs (closed form): the scalar route's own
  // position IK, so that both routes start from the same q; its diagnostics are left for the
  // scalar route, which redoes the sample on failure
  if (n == kPlatformDof || model.ups[l].valid) return limb_position_ik(model, data, l, options) == PkmStatus::ok;
  Vector6 q = data.q.col(l);
  double residual = INFINITY;
  for (int it = 0; it <= options.newton_max_iterations; ++it) {
    forward_kinematics(chain, cd, q);
    const Pose& C_n = cd.C[n - 1];
    Vector6 e;
    e.head<3>() = log_so3(C_n.R.transpose() * data.C_p.R);
    e.tail<3>() = C_n.R.transpose() * (data.C_p.r - C_n.r);
    residual = e.norm();
    if (!std::isfinite(residual)) break;
    if (residual <= options.newton_tolerance || it == options.newton_max_iterations) break;
    terminal_jacobian(chain, cd);
    double step[5];
    if (!normal_equations_step(cd.J, n, e, step)) break;
    double largest = 0.0;
    for (int k = 0; k < n; ++k) largest = std::max(largest, std::abs(step[k]));
    if (!std::isfinite(largest)) break;
    // limit the step so a far-off guess does not jump branches
    const double scale = std::min(1.0, 0.5 / std::max(largest, 1e-300));
    for (int k = 0; k < n; ++k) q[k] += scale * step[k];
  }
  if (!(residual <= std::max(options.newton_tolerance, 1e-9) * 100.0)) return false;
  if (options.check_joint_limits)
    for (int k = 0; k < n; ++k)
      if (q[k] < chain.lower[k] || q[k] > chain.upper[k]) return false;
  data.q.col(l) = q;
  terminal_jacobian(chain, cd);
  return true;
}

}  // namespace seapkm
