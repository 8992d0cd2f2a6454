#include "seapkm/algorithm/platform_motion.hpp"

#include <cmath>

#include "seapkm/algorithm/jacobian_derivatives.hpp"
#include "seapkm/algorithm/twist_derivatives.hpp"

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
  forward_kinematics(model.task_chain, data.task, data.x_full.col(0));
  data.C_p = data.task.C[model.task_chain.n - 1];
}

void platform_motion(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept {
  const ChainModel& chain = model.task_chain;
  expand_task(model, data, x);
  forward_kinematics(chain, data.task, data.x_full.col(0));
  twist_derivatives(chain, data.task, data.x_full.col(1), data.x_full.col(2), data.x_full.col(3),
                    data.x_full.col(4), 3, false);
  const int n = chain.n - 1;
  data.C_p = data.task.C[n];
  data.V_p = data.task.V[n];
  data.dV_p = data.task.dV[n];
  data.d2V_p = data.task.d2V[n];
  data.d3V_p = data.task.d3V[n];
  if (!model.twist_space_square) task_screws(model, data);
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
