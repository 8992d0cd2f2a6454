#include "seapkm/algorithm/actuator_forces.hpp"

#include <cmath>

#include "seapkm/algorithm/inverse_dynamics_dt.hpp"
#include "seapkm/algorithm/limb_inverse_kinematics.hpp"

namespace seapkm {

const char* to_string(PkmStatus status) noexcept {
  switch (status) {
    case PkmStatus::ok: return "ok";
    case PkmStatus::non_finite_input: return "non-finite platform motion";
    case PkmStatus::unreachable: return "pose out of reach";
    case PkmStatus::ik_not_converged: return "inverse kinematics did not converge";
    case PkmStatus::joint_limit: return "joint limit exceeded";
    case PkmStatus::limb_singular: return "limb Jacobian near singular";
    case PkmStatus::actuation_singular: return "actuator matrix near singular (actuation singularity)";
  }
  return "unknown";
}

void platform_wrench(const PkmModel& model, PkmData& data) noexcept {
  const SpatialInertia& M = model.platform_inertia;
  // apparent gravity in the platform frame and its derivatives: dG = -ad_V G
  Vector6 G = Vector6::Zero();
  G.tail<3>() = -(data.C_p.R.transpose() * model.gravity);
  const Vector6 dG = -ad_apply(data.V_p, G);
  const Vector6 d2G = -ad_apply(data.dV_p, G) - ad_apply(data.V_p, dG);
  const Vector6 MV = M.apply(data.V_p);
  const Vector6 MdV = M.apply(data.dV_p);
  const Vector6 Md2V = M.apply(data.d2V_p);
  data.W_p = M.apply(data.dV_p + G) - ad_dual_apply(data.V_p, MV);
  data.dW_p = M.apply(data.d2V_p + dG) - ad_dual_apply(data.V_p, MdV) - ad_dual_apply(data.dV_p, MV);
  data.d2W_p = M.apply(data.d3V_p + d2G) - ad_dual_apply(data.V_p, Md2V) - 2.0 * ad_dual_apply(data.dV_p, MdV) -
               ad_dual_apply(data.d2V_p, MV);
}

namespace {

// Order 2: u, du, d2u and the SEA outputs; order 0: u only (kinematics to accelerations).
template <int Order>
PkmStatus actuator_forces_impl(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept {
  data.status = PkmStatus::ok;
  data.failed_limb = data.failed_joint = -1;
  data.failed_value = 0.0;
  if (!data.C_p.R.allFinite() || !data.C_p.r.allFinite() || !data.V_p.allFinite() || !data.dV_p.allFinite() ||
      !data.d2V_p.allFinite() || !data.d3V_p.allFinite()) {
    data.status = PkmStatus::non_finite_input;
    return data.status;
  }
  platform_wrench(model, data);
  data.b = data.W_p;
  data.db = data.dW_p;
  data.d2b = data.d2W_p;

  for (int l = 0; l < model.L; ++l) {
    // kinematics: position, then velocity .. snap
    PkmStatus s = limb_position_ik(model, data, l, options);
    if (s != PkmStatus::ok) return s;
    s = limb_derivative_ik(model, data, l, options, Order >= 2 ? 4 : 2);
    if (s != PkmStatus::ok) return s;

    // limb inverse dynamics and its derivatives (the platform is a separate body: no tip wrench);
    // the outer massless bodies carry nothing and are skipped
    const ChainModel& chain = model.limbs[l];
    ChainData& cd = data.limb[l];
    const int n_full = model.limb_dynamic_bodies[l];
    twist_derivatives_partial(chain, cd, data.dq.col(l), data.d2q.col(l), data.d3q.col(l), data.d4q.col(l),
                              Order + 1, true, n_full);
    inverse_dynamics_backward_free_tip(chain, cd, data.dq.col(l), data.d2q.col(l), TipWrench(), Order, n_full);

    // w = J^-T Q and a = J^-T e_a with their derivatives, by the one inverse of J
    const Eigen::Map<const Matrix6> dJ(cd.dJ.data()), d2J(cd.d2J.data());
    const auto J_invT = data.limb_J_inv[l].transpose();
    const Eigen::Map<const Vector6> Q(cd.Q.data()), dQ(cd.dQ.data()), d2Q(cd.d2Q.data());
    const Vector6 w = J_invT * Q;
    const Vector6 a = data.limb_J_inv[l].row(model.actuated[l]).transpose();  // J^-T e_a
    data.A.col(l) = a;
    data.b += w;
    if (Order >= 2) {
      const Vector6 dw = J_invT * (dQ - dJ.transpose() * w);
      const Vector6 d2w = J_invT * (d2Q - 2.0 * (dJ.transpose() * dw) - d2J.transpose() * w);
      const Vector6 da = -(J_invT * (dJ.transpose() * a));
      const Vector6 d2a = -(J_invT * (2.0 * (dJ.transpose() * da) + d2J.transpose() * a));
      data.dA.col(l) = da;
      data.d2A.col(l) = d2a;
      data.db += dw;
      data.d2b += d2w;
    }

    const int k = model.actuated[l];
    data.theta[l] = data.q(k, l);
    data.dtheta[l] = data.dq(k, l);
    data.d2theta[l] = data.d2q(k, l);
  }

  data.A_lu.compute(data.A);
  data.actuation_condition = 1.0 / data.A_lu.rcond();
  if (!(data.actuation_condition <= options.max_condition)) {
    data.status = PkmStatus::actuation_singular;
    data.failed_value = data.actuation_condition;
    return data.status;
  }
  data.u = data.A_lu.solve(data.b);
  if (Order >= 2) {
    data.du = data.A_lu.solve(data.db - data.dA * data.u);
    data.d2u = data.A_lu.solve(data.d2b - 2.0 * data.dA * data.du - data.d2A * data.u);
    sea_feedforward(model, data);
  }
  data.warm = true;
  return PkmStatus::ok;
}

}  // namespace

PkmStatus actuator_forces(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept {
  return actuator_forces_impl<2>(model, data, options);
}

PkmStatus actuator_forces_u(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept {
  return actuator_forces_impl<0>(model, data, options);
}

namespace {

// platform motion from task coordinates, then the actuator forces to the given order
template <int Order>
PkmStatus solve_task_impl(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                          const PkmOptions& options) noexcept {
  if (!x.allFinite()) {
    data.status = PkmStatus::non_finite_input;
    return data.status;
  }
  platform_motion(model, data, x);
  return actuator_forces_impl<Order>(model, data, options);
}

}  // namespace

PkmStatus solve_task_sample(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                            const PkmOptions& options) noexcept {
  return solve_task_impl<2>(model, data, x, options);
}

PkmStatus solve_task_sample_u(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                              const PkmOptions& options) noexcept {
  return solve_task_impl<0>(model, data, x, options);
}

PkmStatus solve_pose_sample(const PkmModel& model, PkmData& data, const Pose& C_p, const Vector6& V_p,
                            const Vector6& dV_p, const Vector6& d2V_p, const Vector6& d3V_p,
                            const PkmOptions& options) noexcept {
  data.C_p = C_p;
  data.V_p = V_p;
  data.dV_p = dV_p;
  data.d2V_p = d2V_p;
  data.d3V_p = d3V_p;
  return actuator_forces(model, data, options);
}

}  // namespace seapkm
