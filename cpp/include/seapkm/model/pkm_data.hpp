// Preallocated results and scratch of the PKM algorithms; one per thread, built once per model.
// One PkmModel may be shared read-only by many threads, each with its own PkmData: the per-sample
// calls write only their Data (no globals, no locks, no allocation). Per-actuator and per-task
// vectors have dynamic sizes with fixed inline capacity (kMaxActuators, 6), so they never allocate.
#pragma once

#include <Eigen/LU>
#include <vector>

#include "seapkm/model/chain_data.hpp"
#include "seapkm/model/pkm_model.hpp"

namespace seapkm {

// Outcome of one sample. Anything but ok means the outputs of that sample are not valid.
enum class PkmStatus {
  ok = 0,
  non_finite_input,     // NaN or Inf in the platform motion
  unreachable,          // the pose is outside a limb's workspace
  ik_not_converged,     // Newton on a general limb did not converge
  joint_limit,          // a joint (e.g. a stroke) limit is exceeded
  limb_singular,        // a limb Jacobian's condition number is above the threshold
  actuation_singular,   // the actuation matrix's condition number is above the threshold
  inconsistent_motion,  // a limb cannot follow the commanded platform motion (a right-hand side of
                        // the limb's rate equations outside the range of its Jacobian), or a given
                        // platform motion leaves the model's task coordinates
  task_singular,        // the task coordinates are singular at this pose (b = +-90 deg), pose route
  invalid_pose,         // a given platform orientation is not a rotation (orthonormal, det +1)
  non_finite_output,    // a result overflowed (failed_joint = actuator, failed_order = 0 u, 1 du,
                        // 2 d2u, 3 the SEA outputs): inputs far outside any physical range
};

const char* to_string(PkmStatus status) noexcept;

struct PkmOptions {
  double max_condition = 1e8;   // threshold on 1-norm condition numbers (limb J and actuation matrix)
  int newton_max_iterations = 50;
  double newton_tolerance = 1e-12;  // on the pose error norm (rad, m)
  bool check_joint_limits = true;
  // a limb with fewer than 6 joints: the residual r = rhs - J J^+ rhs of each rate equation must
  // satisfy |r|_inf <= consistency_tolerance * (|rhs|_inf + 1e-3): ~1e-15 relative on a valid motion
  double consistency_tolerance = 1e-8;
};

using TaskMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>;  // 6 x delta
using TaskActuatorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, kMaxActuators>;
using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
using ActuatorMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxActuators>;  // 6 x n_a

// Jacobian of a limb with fewer than 6 joints, its derivatives and its joint forces, zero-padded
// to 6 rows, so the projections use the same fixed-size code as a 6-joint limb.
struct PaddedJacobians {
  Matrix6 J = Matrix6::Zero(), dJ = Matrix6::Zero(), d2J = Matrix6::Zero(), d3J = Matrix6::Zero();
  Vector6 Q = Vector6::Zero(), dQ = Vector6::Zero(), d2Q = Vector6::Zero();
};

struct PkmData {
  explicit PkmData(const PkmModel& model);

  // platform motion
  Pose C_p;                          // platform pose, world
  Vector6 V_p, dV_p, d2V_p, d3V_p;   // platform body twist and time derivatives (no gravity)
  Vector6 W_p, dW_p, d2W_p;          // platform Newton-Euler wrench (incl. gravity) and derivatives
  ChainData task;                    // scratch of the task-coordinate chain
  Eigen::Matrix<double, 6, 5> x_full;  // all six task-chain coordinates (locked ones 0) and 4 derivatives
  TaskMatrix H, dH, d2H;             // [6 x delta] task screws V_p = H dx and their time derivatives
                                     //   (set unless model.twist_space_square)

  // limbs, column l = limb l (rows = joints; rows >= n_l are zero)
  Matrix6X q, dq, d2q, d3q, d4q;     // [6 x L] limb joint values and time derivatives
  std::vector<ChainData> limb;       // [L] per-limb chain results (Q, dQ, d2Q, J, dJ, ...)
  std::vector<Eigen::PartialPivLU<Matrix6>> limb_lu;  // [L] LU of the limb Jacobian of the last Newton
                                                      //     step (6-joint limbs without a closed form)
  std::vector<Matrix6> limb_J_inv;   // [L] inverse (6 joints) or left inverse J^+ = (J^T J)^-1 J^T
                                     //     (fewer; rows >= n_l zero) of each limb Jacobian at the
                                     //     solution: used for dq..d4q and the projections J^+T Q, J^+T e_a
  std::vector<PaddedJacobians> limb_padded;  // [L] for limbs of fewer than 6 joints
  Eigen::VectorXd limb_condition;    // [L] 1-norm condition number of each limb Jacobian, |J|_1 |J^+|_1

  // assembly in platform-twist space, columns a_i = J_l^+T e_k of actuator i (joint k of limb l)
  ActuatorMatrix A, dA, d2A;         // [6 x n_a]
  Vector6 b, db, d2b;                // W_p + sum_l J_l^+T Q_l and derivatives
  Eigen::PartialPivLU<Matrix6> A_lu; // twist_space_square models
  // task space (all other models): J_IK^T u = H^T b, J_IK^T = H^T A
  TaskActuatorMatrix JIK_T, dJIK_T, d2JIK_T;  // [delta x n_a]
  TaskVector b_task, db_task, d2b_task;       // [delta]
  TaskVector lambda, dlambda, d2lambda;       // [delta] multipliers of the minimum-norm rule
  double actuation_condition = 0.0;  // 1-norm condition number of the matrix solved for u (A, J_IK^T,
                                     // or J_IK^T W^-1 J_IK when redundant)

  // actuators (index i = actuator i)
  ActuatorVector u, du, d2u;                // actuator forces on the distal body and derivatives
  ActuatorVector theta, dtheta, d2theta;    // actuated joint coordinates and derivatives
  ActuatorVector qm, dqm, d2qm;             // SEA motor coordinates (joint side) and derivatives
  ActuatorVector tau;                       // feed-forward motor force
  ActuatorVector deflection;                // spring deflection q_m - theta

  // diagnostics of the last failure
  PkmStatus status = PkmStatus::ok;
  int failed_limb = -1;     // limb index, or -1
  int failed_joint = -1;    // joint index (or task coordinate index for a task-coordinate failure), or -1
  int failed_order = -1;    // time-derivative order of a rate equation (inconsistent_motion), or -1
  double failed_value = 0;  // offending value (joint value, condition number, residual)
  bool warm = false;        // q holds a previous solution to start Newton from
};

inline PkmData::PkmData(const PkmModel& model) : task(model.task_chain) {
  const int L = model.L, na = model.n_actuators, nt = model.task_dof;
  limb.reserve(L);
  for (int l = 0; l < L; ++l) limb.emplace_back(model.limbs[l]);
  limb_lu.assign(L, Eigen::PartialPivLU<Matrix6>(Matrix6::Identity()));
  limb_J_inv.assign(L, Matrix6::Identity());
  limb_padded.assign(L, PaddedJacobians());
  limb_condition = Eigen::VectorXd::Zero(L);
  x_full.setZero();
  H = dH = d2H = TaskMatrix::Zero(6, nt);
  for (Matrix6X* m : {&q, &dq, &d2q, &d3q, &d4q}) *m = Matrix6X::Zero(6, L);
  for (ActuatorMatrix* m : {&A, &dA, &d2A}) *m = ActuatorMatrix::Zero(6, na);
  for (TaskActuatorMatrix* m : {&JIK_T, &dJIK_T, &d2JIK_T}) *m = TaskActuatorMatrix::Zero(nt, na);
  for (TaskVector* v : {&b_task, &db_task, &d2b_task, &lambda, &dlambda, &d2lambda}) *v = TaskVector::Zero(nt);
  for (ActuatorVector* v : {&u, &du, &d2u, &theta, &dtheta, &d2theta, &qm, &dqm, &d2qm, &tau, &deflection})
    *v = ActuatorVector::Zero(na);
  b.setZero();
  db.setZero();
  d2b.setZero();
}

}  // namespace seapkm
