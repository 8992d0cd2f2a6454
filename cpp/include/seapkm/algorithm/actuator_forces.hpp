// Actuator forces u, du, d2u of a PKM along a platform motion by the recursive algorithm
// (algorithm.md sections 5-7; Mueller, Kumar, Kordik, RA-L 2023): per limb the fourth-order
// inverse kinematics and the inverse dynamics with its derivatives, the platform's Newton-Euler
// wrench, and one LU of the actuator matrix A = [J_l^-T e_a]:
//   A u = b,  A du = db - dA u,  A d2u = d2b - 2 dA du - d2A u,   b = W_p + sum_l J_l^-T Q_l.
// Then the SEA feed-forward (section 8). All calls are noexcept and allocation free.
#pragma once

#include "seapkm/algorithm/platform_motion.hpp"

namespace seapkm {

// Platform wrench W_p = M_p (dV_p + G_p) - ad_{V_p}^T M_p V_p and its derivatives, from data.C_p, V_p..
void platform_wrench(const PkmModel& model, PkmData& data) noexcept;

// Everything after the platform motion: IK of every limb, dynamics, u, du, d2u, SEA outputs.
PkmStatus actuator_forces(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept;

// One sample from task coordinates and their first four time derivatives.
PkmStatus solve_task_sample(const PkmModel& model, PkmData& data, const TaskDerivatives& x,
                            const PkmOptions& options = PkmOptions()) noexcept;

// One sample from the platform pose and body-twist derivatives V_p, dV_p, d2V_p, d3V_p.
PkmStatus solve_pose_sample(const PkmModel& model, PkmData& data, const Pose& C_p, const Vector6& V_p,
                            const Vector6& dV_p, const Vector6& d2V_p, const Vector6& d3V_p,
                            const PkmOptions& options = PkmOptions()) noexcept;

// SEA: q_m = theta + K^-1 u (and derivatives), tau = M_m d2q_m + D_m dq_m + u.
void sea_feedforward(const PkmModel& model, PkmData& data) noexcept;

}  // namespace seapkm
