// Preallocated results and scratch of the PKM algorithms; one per thread, built once per model.
// One PkmModel may be shared read-only by many threads, each with its own PkmData: the per-sample
// calls write only their Data (no globals, no locks, no allocation).
#pragma once

#include <Eigen/LU>
#include <vector>

#include "seapkm/model/chain_data.hpp"
#include "seapkm/model/pkm_model.hpp"

namespace seapkm {

// Outcome of one sample. Anything but ok means the outputs of that sample are not valid.
enum class PkmStatus {
  ok = 0,
  non_finite_input,    // NaN or Inf in the platform motion
  unreachable,         // the pose is outside a limb's workspace
  ik_not_converged,    // Newton on a general limb did not converge
  joint_limit,         // a joint (e.g. a stroke) limit is exceeded
  limb_singular,       // a limb Jacobian's condition number is above the threshold
  actuation_singular,  // the actuator matrix's condition number is above the threshold
};

const char* to_string(PkmStatus status) noexcept;

struct PkmOptions {
  double max_condition = 1e8;   // threshold on 1-norm condition numbers (limb J and actuator matrix)
  int newton_max_iterations = 50;
  double newton_tolerance = 1e-12;  // on the pose error norm (rad, m)
  bool check_joint_limits = true;
};

struct PkmData {
  explicit PkmData(const PkmModel& model);

  // platform motion
  Pose C_p;                          // platform pose, world
  Vector6 V_p, dV_p, d2V_p, d3V_p;   // platform body twist and time derivatives (no gravity)
  Vector6 W_p, dW_p, d2W_p;          // platform Newton-Euler wrench (incl. gravity) and derivatives
  ChainData task;                    // scratch of the task-coordinate chain

  // limbs, column l = limb l (rows = joints)
  Matrix6 q, dq, d2q, d3q, d4q;      // limb joint values and time derivatives
  std::vector<ChainData> limb;       // [L] per-limb chain results (Q, dQ, d2Q, J, dJ, ...)
  std::vector<Eigen::PartialPivLU<Matrix6>> limb_lu;  // [L] LU of the limb Jacobian of the last Newton
                                                      //     step (limbs without a closed-form IK)
  std::vector<Matrix6> limb_J_inv;   // [L] inverse of each limb Jacobian at the solution (inverse6):
                                     //     used for dq..d4q and the projections J^-T Q, J^-T e_a
  Vector6 limb_condition;            // [L] 1-norm condition number of each limb Jacobian (exact:
                                     //     |J|_1 |J^-1|_1 from the inverse above)

  // assembly A u = b, columns a_l = J_l^-T e_a
  Matrix6 A, dA, d2A;
  Vector6 b, db, d2b;
  Eigen::PartialPivLU<Matrix6> A_lu;
  double actuation_condition = 0.0;  // 1-norm condition number estimate of A

  // actuators (index l = limb l)
  Vector6 u, du, d2u;                       // actuator forces on the distal body and derivatives
  Vector6 theta, dtheta, d2theta;           // actuated joint coordinates and derivatives
  Vector6 qm, dqm, d2qm;                    // SEA motor coordinates (joint side) and derivatives
  Vector6 tau;                              // feed-forward motor force
  Vector6 deflection;                       // spring deflection q_m - theta

  // diagnostics of the last failure
  PkmStatus status = PkmStatus::ok;
  int failed_limb = -1;     // limb index, or -1
  int failed_joint = -1;    // joint index, or -1
  double failed_value = 0;  // offending value (joint value, condition number, residual)
  bool warm = false;        // q holds a previous solution to start Newton from
};

inline PkmData::PkmData(const PkmModel& model) : task(model.task_chain) {
  limb.reserve(model.L);
  for (int l = 0; l < model.L; ++l) limb.emplace_back(model.limbs[l]);
  limb_lu.assign(model.L, Eigen::PartialPivLU<Matrix6>(Matrix6::Identity()));
  limb_J_inv.assign(model.L, Matrix6::Identity());
  limb_condition.setZero();
  q.setZero();
  dq.setZero();
  d2q.setZero();
  d3q.setZero();
  d4q.setZero();
}

}  // namespace seapkm
