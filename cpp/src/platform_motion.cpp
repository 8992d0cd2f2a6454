#include "seapkm/algorithm/platform_motion.hpp"

#include <cmath>

#include "seapkm/algorithm/jacobian_derivatives.hpp"
#include "seapkm/algorithm/forward_kinematics.hpp"

namespace seapkm {

namespace {

// H, dH, d2H: the task chain's terminal Jacobian columns of the task coordinates (needs the
// task chain's forward kinematics at data.x_full first).
void task_screws(const PkmModel& model, PkmData& data) noexcept {
  const ChainModel& chain = model.task_chain;
  terminal_jacobian(chain, data.task);
  jacobian_derivatives(chain, data.task, data.x_full.col(1), data.x_full.col(2), data.x_full.col(3), 2);
  for (int i = 0; i < model.task_dof; ++i) {
    const int k = model.task_axes[i];
    data.H.col(i) = data.task.J.col(k);
    data.dH.col(i) = data.task.dJ.col(k);
    data.d2H.col(i) = data.task.d2J.col(k);
  }
}

// The value and first three time derivatives of a scalar (a jet), and the rules that carry them:
// the Leibniz product and sin/cos of a function of time.
using Jet = Eigen::Vector4d;

Jet jet_product(const Jet& f, const Jet& g) noexcept {
  return Jet(f[0] * g[0], f[1] * g[0] + f[0] * g[1], f[2] * g[0] + 2.0 * f[1] * g[1] + f[0] * g[2],
             f[3] * g[0] + 3.0 * (f[2] * g[1] + f[1] * g[2]) + f[0] * g[3]);
}

// sin and cos of phi(t) from phi's jet (s = sin phi, c = cos phi at t)
void sin_cos_jets(const Jet& phi, double s, double c, Jet& sin_jet, Jet& cos_jet) noexcept {
  const double p1 = phi[1], p2 = phi[2], p3 = phi[3], p11 = p1 * p1;
  sin_jet = Jet(s, c * p1, c * p2 - s * p11, c * (p3 - p11 * p1) - 3.0 * s * p1 * p2);
  cos_jet = Jet(c, -s * p1, -s * p2 - c * p11, -s * (p3 - p11 * p1) - 3.0 * c * p1 * p2);
}

// Pose and body-twist derivatives of the task parameterisation in closed form (docs/theory.md
// section 4, "The task chain"): R = R_home Rx(a) Ry(b) Rz(c), r = r_home + (x, y, z),
//   omega = da (cb cc, -cb sc, sb) + db (sc, cc, 0) + dc (0, 0, 1),   v = R^T dr,
// omega's derivatives by jets of the products, v's by d/dt (R^T y) = -omega x (R^T y) + R^T dy.
// The same values as the task chain's forward twist recursion, to rounding, at a fraction of
// its cost.
struct TaskAngles {
  double sa, ca, sb, cb, sc, cc;
};

TaskAngles task_angles(const Vector6& x) noexcept {
  TaskAngles t;
  t.sa = std::sin(x[3]), t.ca = std::cos(x[3]);
  t.sb = std::sin(x[4]), t.cb = std::cos(x[4]);
  t.sc = std::sin(x[5]), t.cc = std::cos(x[5]);
  return t;
}

Pose task_pose(const Pose& home, const Vector6& x, const TaskAngles& t) noexcept {
  Matrix3 M;  // Rx(a) Ry(b) Rz(c)
  M << t.cb * t.cc, -t.cb * t.sc, t.sb,                                           //
      t.ca * t.sc + t.sa * t.sb * t.cc, t.ca * t.cc - t.sa * t.sb * t.sc, -t.sa * t.cb,  //
      t.sa * t.sc - t.ca * t.sb * t.cc, t.sa * t.cc + t.ca * t.sb * t.sc, t.ca * t.cb;
  return Pose(home.R * M, home.r + x.head<3>());
}

void task_twists(const Eigen::Matrix<double, 6, 5>& x, const TaskAngles& t, const Matrix3& R, Vector6* V[4]) noexcept {
  Jet sb, cb, sc, cc;
  sin_cos_jets(x.block<1, 4>(4, 0).transpose(), t.sb, t.cb, sb, cb);
  sin_cos_jets(x.block<1, 4>(5, 0).transpose(), t.sc, t.cc, sc, cc);
  const Jet da = x.block<1, 4>(3, 1).transpose(), db = x.block<1, 4>(4, 1).transpose(),
            dc = x.block<1, 4>(5, 1).transpose();
  const Jet cbcc = jet_product(cb, cc), cbsc = jet_product(cb, sc);
  const Jet wx = jet_product(da, cbcc) + jet_product(db, sc);
  const Jet wy = jet_product(db, cc) - jet_product(da, cbsc);
  const Jet wz = jet_product(da, sb) + dc;
  Vector3 w[4];  // omega and its derivatives
  for (int n = 0; n < 4; ++n) w[n] = Vector3(wx[n], wy[n], wz[n]);
  // f[k][n] = n-th derivative of R^T r^(k+1), k + n <= 3
  Vector3 f[4][4];
  for (int k = 0; k < 4; ++k) f[k][0].noalias() = R.transpose() * x.block<3, 1>(0, k + 1);
  static constexpr double kBinomial[3][3] = {{1, 0, 0}, {1, 1, 0}, {1, 2, 1}};
  for (int k = 2; k >= 0; --k)
    for (int n = 1; n + k <= 3; ++n) {
      Vector3 d = f[k + 1][n - 1];
      for (int j = 0; j < n; ++j) d -= kBinomial[n - 1][j] * w[j].cross(f[k][n - 1 - j]);
      f[k][n] = d;
    }
  for (int n = 0; n < 4; ++n) *V[n] << w[n], f[0][n];
}

}  // namespace

namespace {

// all six task-chain coordinates: the model's in their rows, the others locked at 0
void expand_task(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept {
  if (model.task_dof == kPlatformDof) {
    data.x_full = x;
  } else {
    data.x_full.setZero();
    for (int i = 0; i < model.task_dof; ++i) data.x_full.row(model.task_axes[i]) = x.row(i);
  }
}

}  // namespace

void platform_pose(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept {
  expand_task(model, data, x);
  data.C_p = task_pose(model.platform_home, data.x_full.col(0), task_angles(data.x_full.col(0)));
}

void platform_motion(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept {
  expand_task(model, data, x);
  const TaskAngles t = task_angles(data.x_full.col(0));
  data.C_p = task_pose(model.platform_home, data.x_full.col(0), t);
  Vector6* V[4] = {&data.V_p, &data.dV_p, &data.d2V_p, &data.d3V_p};
  task_twists(data.x_full, t, data.C_p.R, V);
  if (!model.twist_space_square) {
    // the task screws are the task chain's Jacobian: its forward kinematics first
    forward_kinematics(model.task_chain, data.task, data.x_full.col(0));
    task_screws(model, data);
  }
}

PkmStatus task_coordinates_from_pose(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept {
  const ChainModel& chain = model.task_chain;
  auto& x = data.x_full;
  // position and R_home^T R = Rx(a) Ry(b) Rz(c)
  x.col(0).head<3>() = data.C_p.r - model.platform_home.r;
  const Matrix3 R = model.platform_home.R.transpose() * data.C_p.R;
  x(3, 0) = std::atan2(-R(1, 2), R(2, 2));
  x(4, 0) = std::atan2(R(0, 2), std::hypot(R(0, 0), R(0, 1)));
  x(5, 0) = std::atan2(-R(0, 1), R(0, 0));
  forward_kinematics(chain, data.task, x.col(0));
  terminal_jacobian(chain, data.task);
  const Eigen::Map<const Matrix6> J(data.task.J.data()), dJ(data.task.dJ.data()), d2J(data.task.d2J.data()),
      d3J(data.task.d3J.data());
  Matrix6 J_inv;
  const double cb = std::cos(x(4, 0));
  if (!(std::abs(cb) > 1e-6) || !inverse6(J, J_inv)) {
    data.status = PkmStatus::task_singular;
    data.failed_value = x(4, 0);
    return data.status;
  }
  // the rates of the task chain, as for a limb (docs/theory.md section 4)
  x.col(1).noalias() = J_inv * data.V_p;
  jacobian_derivative_order(chain, data.task, x.col(1), x.col(2), x.col(3), 1);
  x.col(2).noalias() = J_inv * (data.dV_p - dJ * x.col(1));
  jacobian_derivative_order(chain, data.task, x.col(1), x.col(2), x.col(3), 2);
  x.col(3).noalias() = J_inv * (data.d2V_p - 2.0 * dJ * x.col(2) - d2J * x.col(1));
  jacobian_derivative_order(chain, data.task, x.col(1), x.col(2), x.col(3), 3);
  x.col(4).noalias() = J_inv * (data.d3V_p - 3.0 * dJ * x.col(3) - 3.0 * d2J * x.col(2) - d3J * x.col(1));
  // the coordinates outside the task must stay at 0 (to the consistency tolerance); the lowest
  // derivative order that leaves them is reported
  for (int order = 0; order < 5; ++order) {
    const double scale = x.col(order).cwiseAbs().maxCoeff() + 1e-3;
    for (int k = 0; k < 6; ++k) {
      bool in_task = false;
      for (int i = 0; i < model.task_dof; ++i) in_task |= model.task_axes[i] == k;
      if (in_task || std::abs(x(k, order)) <= options.consistency_tolerance * scale) continue;
      data.status = PkmStatus::inconsistent_motion;
      data.failed_joint = k;
      data.failed_order = order;
      data.failed_value = x(k, order);
      return data.status;
    }
  }
  for (int i = 0; i < model.task_dof; ++i) {
    const int k = model.task_axes[i];
    data.H.col(i) = J.col(k);
    data.dH.col(i) = dJ.col(k);
    data.d2H.col(i) = d2J.col(k);
  }
  return PkmStatus::ok;
}

}  // namespace seapkm
