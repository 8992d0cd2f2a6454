// Actuator forces u, du, d2u of a PKM along a platform motion by the recursive algorithm
// (docs/theory.md sections 5-7; Mueller, Kumar, Kordik, RA-L 2023): per limb the fourth-order
// inverse kinematics and the inverse dynamics with its derivatives, the platform's Newton-Euler
// wrench, and one LU of the actuator matrix A = [J_l^-T e_a]:
//   A u = b,  A du = db - dA u,  A d2u = d2b - 2 dA du - d2A u,   b = W_p + sum_l J_l^-T Q_l.
// Then the SEA feed-forward (section 8). All calls are noexcept and allocation free.
//
// Control loop: build one PkmModel (read-only, may be shared by any number of threads) and one
// PkmData per thread (or per independent trajectory), both before the loop. Each tick calls
// solve_task_sample or solve_pose_sample with that thread's Data: no heap allocation, no locks,
// no I/O; the limb inverse kinematics starts from the previous tick's joint values in data.q
// (the branch nearest to them is kept). On a status other than ok the outputs of that tick are not
// valid and data.failed_limb / failed_joint / failed_value say why.
#pragma once

#include "seapkm/algorithm/platform_motion.hpp"

namespace seapkm {

// Platform wrench W_p = M_p (dV_p + G_p) - ad_{V_p}^T M_p V_p and its derivatives, from data.C_p, V_p..
void platform_wrench(const PkmModel& model, PkmData& data) noexcept;

// Everything after the platform motion: IK of every limb, dynamics, u, du, d2u, SEA outputs.
PkmStatus actuator_forces(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept;

// u only (no du, d2u, SEA outputs; theta, dtheta, d2theta, q..d2q are set): the inverse
// kinematics to second order, the inverse dynamics without derivatives. Same contract as
// actuator_forces.
PkmStatus actuator_forces_u(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept;

// One sample from task coordinates and their first four time derivatives: fills u, du, d2u,
// theta, dtheta, d2theta, qm, dqm, d2qm, deflection, tau, the limb joint values q..d4q, the
// condition numbers and the platform motion C_p, V_p..d3V_p.
PkmStatus solve_task_sample(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                            const PkmOptions& options = PkmOptions()) noexcept;

// One sample from the platform pose and body-twist derivatives V_p, dV_p, d2V_p, d3V_p.
PkmStatus solve_pose_sample(const PkmModel& model, PkmData& data, const Pose& C_p, const Vector6& V_p,
                            const Vector6& dV_p, const Vector6& d2V_p, const Vector6& d3V_p,
                            const PkmOptions& options = PkmOptions()) noexcept;

// solve_task_sample for u only (see actuator_forces_u).
PkmStatus solve_task_sample_u(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                              const PkmOptions& options = PkmOptions()) noexcept;

// The position-level part of solve_task_sample alone: the platform pose and every limb's position
// IK, warm-started from data.q. It leaves in data.q exactly (bit for bit) what solve_task_sample
// would, since the IK's warm start depends on nothing else: a batch split over threads runs it
// over the samples before each thread's first one, so every thread starts where the
// single-threaded run would have been.
PkmStatus track_limb_positions(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                               const PkmOptions& options = PkmOptions()) noexcept;

// SEA: q_m = theta + K^-1 u (and derivatives), tau = M_m d2q_m + D_m dq_m + u.
void sea_feedforward(const PkmModel& model, PkmData& data) noexcept;

}  // namespace seapkm
