#include "seapkm/algorithm/actuator_forces.hpp"

#include <cmath>

#include "seapkm/algorithm/inverse_dynamics_dt.hpp"
#include "seapkm/algorithm/limb_inverse_kinematics.hpp"
#include "chain_lanes_glue.hpp"
#include "ups_lanes_glue.hpp"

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
    case PkmStatus::inconsistent_motion: return "the mechanism cannot follow the commanded platform motion";
    case PkmStatus::task_singular: return "task coordinates singular at this pose (b = +-90 deg)";
    case PkmStatus::invalid_pose: return "platform orientation is not a rotation matrix";
    case PkmStatus::non_finite_output: return "a result is not finite (overflow: inputs far outside a physical range)";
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

// 1-norm condition number of a delta x delta matrix M, and its inverse, by the fixed-size 6 x 6
// inverse of M padded with the identity (block diagonal: the top-left block of the inverse is M^-1).
double small_inverse(const TaskActuatorMatrix& M, Matrix6& M_inv) noexcept {
  const int n = static_cast<int>(M.rows());
  Matrix6 P = Matrix6::Identity();
  P.topLeftCorner(n, n) = M;
  if (!inverse6(P, M_inv)) return INFINITY;
  return M.cwiseAbs().colwise().sum().maxCoeff() *
         M_inv.topLeftCorner(n, n).cwiseAbs().colwise().sum().maxCoeff();
}

// u, du, d2u from the task-space equations J_IK^T u = b (docs/theory.md section 9): the unique
// solution, or the weighted minimum-norm one u = W^-1 J_IK lambda, (J_IK^T W^-1 J_IK) lambda = b,
// with du and d2u the exact time derivatives of that formula.
template <int Order>
PkmStatus task_space_actuator_forces(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept {
  const int nt = model.task_dof;
  // project the twist-space quantities with H and its derivatives (H^T a_i = column i of J_IK^T)
  const auto Ht = data.H.transpose();
  data.JIK_T.noalias() = Ht * data.A;
  data.b_task.noalias() = Ht * data.b;
  if (Order >= 2) {
    const auto dHt = data.dH.transpose(), d2Ht = data.d2H.transpose();
    data.dJIK_T.noalias() = dHt * data.A;
    data.dJIK_T.noalias() += Ht * data.dA;
    data.d2JIK_T.noalias() = d2Ht * data.A;
    data.d2JIK_T.noalias() += 2.0 * (dHt * data.dA);
    data.d2JIK_T.noalias() += Ht * data.d2A;
    data.db_task.noalias() = dHt * data.b;
    data.db_task.noalias() += Ht * data.db;
    data.d2b_task.noalias() = d2Ht * data.b;
    data.d2b_task.noalias() += 2.0 * (dHt * data.db);
    data.d2b_task.noalias() += Ht * data.d2b;
  }
  Matrix6 inv;
  if (!model.redundant) {
    data.actuation_condition = small_inverse(data.JIK_T, inv);
    if (!(data.actuation_condition <= options.max_condition)) return PkmStatus::actuation_singular;
    const auto M_inv = inv.topLeftCorner(nt, nt);
    data.u.noalias() = M_inv * data.b_task;
    if (Order >= 2) {
      TaskVector r = data.db_task;
      r.noalias() -= data.dJIK_T * data.u;
      data.du.noalias() = M_inv * r;
      r = data.d2b_task;
      r.noalias() -= 2.0 * (data.dJIK_T * data.du);
      r.noalias() -= data.d2JIK_T * data.u;
      data.d2u.noalias() = M_inv * r;
    }
    return PkmStatus::ok;
  }
  // redundant: N = B^T W^-1 B with B = J_IK (n_a x delta)
  const ActuatorVector w_inv = model.actuator_weights.cwiseInverse();
  TaskActuatorMatrix BtW = data.JIK_T * w_inv.asDiagonal();  // J_IK^T W^-1
  TaskActuatorMatrix N;
  N.noalias() = BtW * data.JIK_T.transpose();
  data.actuation_condition = small_inverse(N, inv);
  if (!(data.actuation_condition <= options.max_condition)) return PkmStatus::actuation_singular;
  const auto N_inv = inv.topLeftCorner(nt, nt);
  data.lambda.noalias() = N_inv * data.b_task;
  data.u.noalias() = BtW.transpose() * data.lambda;
  if (Order >= 2) {
    const TaskActuatorMatrix dBtW = data.dJIK_T * w_inv.asDiagonal();
    const TaskActuatorMatrix d2BtW = data.d2JIK_T * w_inv.asDiagonal();
    TaskActuatorMatrix dN;
    dN.noalias() = dBtW * data.JIK_T.transpose();
    dN.noalias() += BtW * data.dJIK_T.transpose();
    TaskActuatorMatrix d2N;
    d2N.noalias() = d2BtW * data.JIK_T.transpose();
    d2N.noalias() += 2.0 * (dBtW * data.dJIK_T.transpose());
    d2N.noalias() += BtW * data.d2JIK_T.transpose();
    TaskVector r = data.db_task;
    r.noalias() -= dN * data.lambda;
    data.dlambda.noalias() = N_inv * r;
    data.du.noalias() = dBtW.transpose() * data.lambda;
    data.du.noalias() += BtW.transpose() * data.dlambda;
    r = data.d2b_task;
    r.noalias() -= 2.0 * (dN * data.dlambda);
    r.noalias() -= d2N * data.lambda;
    data.d2lambda.noalias() = N_inv * r;
    data.d2u.noalias() = d2BtW.transpose() * data.lambda;
    data.d2u.noalias() += 2.0 * (dBtW.transpose() * data.dlambda);
    data.d2u.noalias() += BtW.transpose() * data.d2lambda;
  }
  return PkmStatus::ok;
}

// Order 2: u, du, d2u and the SEA outputs; order 0: u only (kinematics to accelerations).
template <int Order>
PkmStatus actuator_forces_impl(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept {
  data.status = PkmStatus::ok;
  data.failed_limb = data.failed_joint = data.failed_order = -1;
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

  // a hexapod of six U-P-S limbs: all limbs at once as SIMD lanes (docs/performance.md "Limbs as
  // SIMD lanes"); any limb the lanes cannot finish sends the sample through the scalar route
  // limbs of fewer than six joints: grouped into lanes after their scalar position IK (docs/performance.md,
  // general models), with the same fallback
  const bool lanes_done =
      solve_limbs_lanes(model, data, options, Order >= 2) || solve_limbs_chain_lanes(model, data, options, Order >= 2);
  for (int l = 0; l < model.L && !lanes_done; ++l) {
    // kinematics: position, then velocity .. snap
    PkmStatus s = limb_position_ik(model, data, l, options);
    if (s != PkmStatus::ok) return s;
    s = limb_derivative_ik(model, data, l, options, Order >= 2 ? 4 : 2);
    if (s != PkmStatus::ok) return s;

    // limb inverse dynamics and its derivatives (the platform is a separate body: no tip wrench);
    // the outer massless bodies carry nothing and are skipped
    const ChainModel& chain = model.limbs[l];
    ChainData& cd = data.limb[l];
    const int n = chain.n;
    const int n_full = model.limb_dynamic_bodies[l];
    twist_derivatives_partial(chain, cd, data.dq.col(l), data.d2q.col(l), data.d3q.col(l), data.d4q.col(l),
                              Order + 1, true, n_full);
    inverse_dynamics_backward_free_tip(chain, cd, data.dq.col(l), data.d2q.col(l), TipWrench(), Order, n_full);

    // w = J^+T Q and a = J^+T e_k with their derivatives, by the one (left) inverse of J; for a
    // limb of fewer than 6 joints only their projections on the task screws are unique, and those
    // are what the same formulas give (docs/theory.md section 9)
    const Matrix6& J_inv = data.limb_J_inv[l];
    const auto J_invT = J_inv.transpose();
    const bool square = n == kPlatformDof;
    // 6-joint limbs are read in place; shorter ones through their zero-padded copies
    PaddedJacobians& pad = data.limb_padded[l];
    const Eigen::Map<const Matrix6> dJ(square ? cd.dJ.data() : pad.dJ.data());
    const Eigen::Map<const Matrix6> d2J(square ? cd.d2J.data() : pad.d2J.data());
    if (!square) {
      pad.Q.head(n) = cd.Q;
      if (Order >= 2) {
        pad.dQ.head(n) = cd.dQ;
        pad.d2Q.head(n) = cd.d2Q;
      }
    }
    const Eigen::Map<const Vector6> Q(square ? cd.Q.data() : pad.Q.data());
    const Eigen::Map<const Vector6> dQ(square ? cd.dQ.data() : pad.dQ.data());
    const Eigen::Map<const Vector6> d2Q(square ? cd.d2Q.data() : pad.d2Q.data());
    const Vector6 w = J_invT * Q;
    data.b += w;
    if (Order >= 2) {
      const Vector6 dw = J_invT * (dQ - dJ.transpose() * w);
      const Vector6 d2w = J_invT * (d2Q - 2.0 * (dJ.transpose() * dw) - d2J.transpose() * w);
      data.db += dw;
      data.d2b += d2w;
    }
    for (int i = model.limb_actuator_begin[l]; i < model.limb_actuator_begin[l + 1]; ++i) {
      const int k = model.actuator_joint[i];
      const Vector6 a = J_inv.row(k).transpose();  // J^+T e_k
      data.A.col(i) = a;
      if (Order >= 2) {
        const Vector6 da = -(J_invT * (dJ.transpose() * a));
        const Vector6 d2a = -(J_invT * (2.0 * (dJ.transpose() * da) + d2J.transpose() * a));
        data.dA.col(i) = da;
        data.d2A.col(i) = d2a;
      }
      data.theta[i] = data.q(k, l);
      data.dtheta[i] = data.dq(k, l);
      data.d2theta[i] = data.d2q(k, l);
    }
  }

  if (model.twist_space_square) {
    // the hexapod: A u = b in platform-twist space (H invertible drops out)
    const Eigen::Map<const Matrix6> A(data.A.data()), dA(data.dA.data()), d2A(data.d2A.data());
    data.A_lu.compute(A);
    // the exact 1-norm condition number, as for the limbs and the task-space models (the LU's
    // rcond() estimate is a lower bound, up to 1.6x low here, and costs more than the inverse)
    Matrix6 A_inv;
    const double cond = inverse6(A, A_inv) ? A.cwiseAbs().colwise().sum().maxCoeff() * A_inv.cwiseAbs().colwise().sum().maxCoeff() : INFINITY;
    data.actuation_condition = std::isnan(cond) ? INFINITY : cond;
    if (!(data.actuation_condition <= options.max_condition)) {
      data.status = PkmStatus::actuation_singular;
      data.failed_value = data.actuation_condition;
      return data.status;
    }
    const Vector6 u = data.A_lu.solve(data.b);
    data.u = u;
    if (Order >= 2) {
      const Vector6 du = data.A_lu.solve(data.db - dA * u);
      data.du = du;
      data.d2u = data.A_lu.solve(data.d2b - 2.0 * dA * du - d2A * u);
    }
  } else if (task_space_actuator_forces<Order>(model, data, options) != PkmStatus::ok) {
    data.status = PkmStatus::actuation_singular;
    data.failed_value = data.actuation_condition;
    return data.status;
  }
  if (Order >= 2) sea_feedforward(model, data);
  // finite or error: overflow anywhere (e.g. a snap of 1e300) surfaces here, never as a result
  for (int i = 0; i < model.n_actuators; ++i) {
    const double checks[4] = {data.u[i], Order >= 2 ? data.du[i] : 0.0, Order >= 2 ? data.d2u[i] : 0.0,
                              Order >= 2 ? data.tau[i] + data.qm[i] + data.dqm[i] + data.d2qm[i] : 0.0};
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(checks[k])) {
        data.status = PkmStatus::non_finite_output;
        data.failed_joint = i;
        data.failed_order = k;
        data.failed_value = checks[k];
        return data.status;
      }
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

// Every entry point starts with clean diagnostics and finite task coordinates.
bool task_input_ok(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept {
  data.failed_limb = data.failed_joint = data.failed_order = -1;
  data.failed_value = 0.0;
  data.status = x.topRows(model.task_dof).allFinite() ? PkmStatus::ok : PkmStatus::non_finite_input;
  return data.status == PkmStatus::ok;
}

// platform motion from task coordinates, then the actuator forces to the given order
template <int Order>
PkmStatus solve_task_impl(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                          const PkmOptions& options) noexcept {
  if (!task_input_ok(model, data, x)) return data.status;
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

PkmStatus track_limb_positions(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                               const PkmOptions& options) noexcept {
  if (!task_input_ok(model, data, x)) return data.status;
  platform_pose(model, data, x);
  if (!data.C_p.R.allFinite() || !data.C_p.r.allFinite()) {
    data.status = PkmStatus::non_finite_input;
    return data.status;
  }
  data.status = PkmStatus::ok;
  // the general-limb lanes' position IK where solving takes it: the same warm states, bitwise
  if (chain_lanes_track_positions(model, data, options)) return PkmStatus::ok;
  for (int l = 0; l < model.L; ++l) {
    const PkmStatus s = limb_position_ik(model, data, l, options);
    if (s != PkmStatus::ok) return s;
  }
  return PkmStatus::ok;
}

PkmStatus solve_pose_sample(const PkmModel& model, PkmData& data, const Pose& C_p, const Vector6& V_p,
                            const Vector6& dV_p, const Vector6& d2V_p, const Vector6& d3V_p,
                            const PkmOptions& options) noexcept {
  data.C_p = C_p;
  data.V_p = V_p;
  data.dV_p = dV_p;
  data.d2V_p = d2V_p;
  data.d3V_p = d3V_p;
  data.failed_limb = data.failed_joint = data.failed_order = -1;
  data.failed_value = 0.0;
  {
    // a rotation to rounding: R^T R = I and det R = +1 (a scaled or reflected R is an input error)
    const double err = (C_p.R.transpose() * C_p.R - Matrix3::Identity()).cwiseAbs().maxCoeff();
    if (C_p.R.allFinite() && (!(err <= 1e-9) || C_p.R.determinant() < 0.0)) {
      data.status = PkmStatus::invalid_pose;
      data.failed_value = err;
      return data.status;
    }
  }
  if (!model.twist_space_square) {
    if (!C_p.R.allFinite() || !C_p.r.allFinite() || !V_p.allFinite() || !dV_p.allFinite() || !d2V_p.allFinite() ||
        !d3V_p.allFinite()) {
      data.status = PkmStatus::non_finite_input;
      return data.status;
    }
    if (task_coordinates_from_pose(model, data, options) != PkmStatus::ok) return data.status;
  }
  return actuator_forces(model, data, options);
}

}  // namespace seapkm
