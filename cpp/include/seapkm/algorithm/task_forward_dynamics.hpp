// Task-space forward dynamics of a PKM (docs/simulation.md, "C++ integrator"):
//
//   M_t(x) d2x + c_t(x, dx) + g_t(x) = J_IK(x)^T u,        u any actuator forces (n_a; all of them
//                                                           act, for a redundant model too)
//
// from one u-only inverse-dynamics sample at (x, dx, d2x = 0), which gives J_IK^T and the forces
// u0 with J_IK^T u0 = c_t + g_t (the solver's unique or weighted minimum-norm forces), and the task
// mass matrix M_t by one of two routes:
//   composite:   M_t = H^T (M_p + sum_l J_l^+T M_l(q_l) J_l^+) H, M_l the joint-space mass matrix
//                of limb l from its bodies' composite inertias (M_l(i, j) = Y_i . Ic_max(i,j) Y_j),
//                J_l^+ the limb's (left) inverse Jacobian (dq_l = J_l^+ V_p) and H the task screws
//                (V_p = H dx): one sample and a few hundred flops per limb;
//   differences: b = J_IK^T u is affine in d2x, so M_t = J_IK^T [u(e_k) - u0] over delta more
//                u-only samples at the unit task accelerations e_k (the Python route).
// Then d2x = M_t^-1 J_IK^T (u - u0) by a Cholesky factor of M_t. All calls are noexcept and
// allocation free once the data is built.
#pragma once

#include <Eigen/Cholesky>

#include "seapkm/algorithm/actuator_forces.hpp"

namespace seapkm {

enum class TaskMassRoute { composite = 0, differences = 1 };

using ActuatorTaskMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxActuators, 6>;  // n_a x delta

// Results and scratch of the task-space dynamics of one model; one per thread.
struct TaskDynamicsData {
  explicit TaskDynamicsData(const PkmModel& model);

  PkmData pkm;                // the inverse dynamics' data (its IK warm start persists)
  TaskDerivatives X;          // the last sample's input
  TaskActuatorMatrix M;       // [delta x delta] task mass matrix M_t (platform and limbs)
  TaskActuatorMatrix J_T;     // [delta x n_a] J_IK^T
  ActuatorTaskMatrix U;       // [n_a x delta] du/d(d2x) of the solver's forces (differences route only)
  TaskMatrix H;               // [6 x delta] task screws V_p = H dx
  ActuatorVector u0;          // solver forces at (x, dx, d2x = 0): J_IK^T u0 = c_t + g_t
  ActuatorVector theta;       // actuated joint coordinates theta_a(x)
  ActuatorVector dtheta;      // and rates J_IK dx
  Eigen::LLT<Matrix6> M_llt;  // Cholesky of M_t padded to 6 x 6 with the identity
  Matrix6 M6;                 // scratch: M_p + sum_l J_l^+T M_l J_l^+ (platform frame)
  TaskVector rhs;             // scratch
};

// M_t, J_IK^T, u0, theta, dtheta, H and the factor of M_t at task coordinates x and rates dx
// (delta each). On a status other than ok the outputs are not valid (data.pkm says why).
PkmStatus task_dynamics_terms(const PkmModel& model, TaskDynamicsData& data, const TaskVector& x,
                              const TaskVector& dx, const PkmOptions& options = PkmOptions(),
                              TaskMassRoute route = TaskMassRoute::composite) noexcept;

// d2x = M_t^-1 J_IK^T (u - u0) after task_dynamics_terms: the rigid mechanism under the forces u.
void task_acceleration(const TaskDynamicsData& data, const ActuatorVector& u, TaskVector& d2x) noexcept;

// M_t^-1 r (delta) with the factor of the last task_dynamics_terms call.
void task_mass_solve(const TaskDynamicsData& data, const TaskVector& r, TaskVector& out) noexcept;

// Task screws H (6 x delta, platform frame) of the platform pose in data.C_p and the task
// coordinates in data.x_full (as set by platform_motion): v = R^T d(x, y, z), omega = E d(a, b, c).
void task_screws_at(const PkmModel& model, const PkmData& data, TaskMatrix& H) noexcept;

// The task mass matrix by the composite route from an inverse-dynamics sample already in
// data.pkm (limb poses, limb inverse Jacobians) and H; writes data.M.
void task_mass_composite(const PkmModel& model, TaskDynamicsData& data) noexcept;

}  // namespace seapkm
