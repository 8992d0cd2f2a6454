#include "seapkm/algorithm/task_forward_dynamics.hpp"

#include <algorithm>
#include <cmath>

namespace seapkm {

TaskDynamicsData::TaskDynamicsData(const PkmModel& model) : pkm(model) {
  const int nt = model.task_dof, na = model.n_actuators;
  X.setZero();
  M = TaskActuatorMatrix::Identity(nt, nt);
  J_T = TaskActuatorMatrix::Zero(nt, na);
  U = ActuatorTaskMatrix::Zero(na, nt);
  H = TaskMatrix::Zero(6, nt);
  u0 = ActuatorVector::Zero(na);
  theta = ActuatorVector::Zero(na);
  dtheta = ActuatorVector::Zero(na);
  M6.setIdentity();
  M_llt.compute(M6);
  rhs = TaskVector::Zero(nt);
}

void task_screws_at(const PkmModel& model, const PkmData& data, TaskMatrix& H) noexcept {
  const Matrix3& R = data.C_p.R;
  const double b = data.x_full(4, 0), c = data.x_full(5, 0);
  const double cb = std::cos(b), sb = std::sin(b), cc = std::cos(c), sc = std::sin(c);
  for (int i = 0; i < model.task_dof; ++i) {
    const int k = model.task_axes[i];
    Vector6 col = Vector6::Zero();
    if (k < 3) {
      col.tail<3>() = R.row(k).transpose();  // R^T e_k
    } else if (k == 3) {
      // Rz^T Ry^T e_x = Rz^T (cb, 0, sb)
      col.head<3>() = Vector3(cc * cb, -sc * cb, sb);
    } else if (k == 4) {
      col.head<3>() = Vector3(sc, cc, 0.0);  // Rz^T e_y
    } else {
      col.head<3>() = Vector3::UnitZ();
    }
    H.col(i) = col;
  }
}

void task_mass_composite(const PkmModel& model, TaskDynamicsData& data) noexcept {
  const PkmData& pd = data.pkm;
  Matrix6& M6 = data.M6;
  M6 = model.platform_inertia.matrix();
  const Pose Cp_inv = pd.C_p.inverse();
  for (int l = 0; l < model.L; ++l) {
    const ChainModel& chain = model.limbs[l];
    const ChainData& cd = pd.limb[l];
    const int nb = model.limb_dynamic_bodies[l];
    if (nb == 0) continue;
    // joint screws Y_j and composite inertias Ic_j (bodies j..nb-1), both in the platform frame
    Vector6 Y[kMaxLimbJoints];
    Vector6 IY[kMaxLimbJoints];  // Ic_j Y_j
    double m = 0.0;
    Vector3 h = Vector3::Zero();
    Matrix3 Theta = Matrix3::Zero();
    for (int j = 0; j < nb; ++j) Y[j] = Ad_apply(Cp_inv * cd.C[j], chain.X[j]);
    for (int j = nb - 1; j >= 0; --j) {
      if (!chain.massless(j)) {
        const SpatialInertia I = chain.M[j].expressed_in_parent(Cp_inv * cd.C[j]);
        m += I.mass;
        h += I.mass * I.com;
        Theta += I.Theta;
      }
      const Vector3 w = Y[j].head<3>(), v = Y[j].tail<3>();
      IY[j].head<3>() = Theta * w + h.cross(v);
      IY[j].tail<3>() = m * v - h.cross(w);
    }
    // limb mass matrix M_l(i, j) = Y_i . Ic_max(i,j) Y_j (joints >= nb carry nothing)
    Matrix6 Ml = Matrix6::Zero();
    for (int j = 0; j < nb; ++j)
      for (int i = 0; i <= j; ++i) Ml(i, j) = Ml(j, i) = Y[i].dot(IY[j]);
    const Matrix6& Ji = pd.limb_J_inv[l];  // dq = J^+ V_p, rows >= n zero
    M6.noalias() += Ji.transpose() * (Ml * Ji);
  }
  const int nt = model.task_dof;
  data.M.resize(nt, nt);
  data.M.noalias() = data.H.transpose() * (M6 * data.H);
  data.M = 0.5 * (data.M + data.M.transpose()).eval();
}

PkmStatus task_dynamics_terms(const PkmModel& model, TaskDynamicsData& data, const TaskVector& x,
                              const TaskVector& dx, const PkmOptions& options, TaskMassRoute route) noexcept {
  const int nt = model.task_dof;
  PkmData& pd = data.pkm;
  data.X.setZero();
  data.X.col(0).head(nt) = x;
  data.X.col(1).head(nt) = dx;
  PkmStatus s = solve_task_sample_u(model, pd, data.X, options);
  if (s != PkmStatus::ok) return s;
  data.u0 = pd.u;
  data.theta = pd.theta;
  data.dtheta = pd.dtheta;
  if (model.twist_space_square) {
    task_screws_at(model, pd, data.H);
    data.J_T.noalias() = data.H.transpose() * pd.A;
  } else {
    data.H = pd.H;
    data.J_T = pd.JIK_T;
  }
  if (route == TaskMassRoute::composite) {
    task_mass_composite(model, data);
  } else {
    for (int k = 0; k < nt; ++k) {
      data.X(k, 2) = 1.0;
      s = solve_task_sample_u(model, pd, data.X, options);
      data.X(k, 2) = 0.0;
      if (s != PkmStatus::ok) return s;
      data.U.col(k) = pd.u - data.u0;
    }
    data.M.resize(nt, nt);
    data.M.noalias() = data.J_T * data.U;
  }
  data.M6.setIdentity();
  data.M6.topLeftCorner(nt, nt) = data.M;
  data.M_llt.compute(data.M6);
  if (data.M_llt.info() != Eigen::Success) {
    pd.status = PkmStatus::task_singular;
    pd.failed_value = 0.0;
    return pd.status;
  }
  return PkmStatus::ok;
}

void task_mass_solve(const TaskDynamicsData& data, const TaskVector& r, TaskVector& out) noexcept {
  const int nt = static_cast<int>(r.size());
  Vector6 b = Vector6::Zero();
  b.head(nt) = r;
  data.M_llt.solveInPlace(b);
  out = b.head(nt);
}

void task_acceleration(const TaskDynamicsData& data, const ActuatorVector& u, TaskVector& d2x) noexcept {
  const int nt = static_cast<int>(data.J_T.rows());
  Vector6 b = Vector6::Zero();
  b.head(nt).noalias() = data.J_T * (u - data.u0);
  data.M_llt.solveInPlace(b);
  d2x = b.head(nt);
}

}  // namespace seapkm
