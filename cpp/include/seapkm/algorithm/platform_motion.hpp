// Platform pose and body-twist derivatives from the model's task coordinates, a subset of
// (x, y, z, a, b, c): position = home position + (x, y, z), R = R_home Rx(a) Ry(b) Rz(c), the
// coordinates not in the task locked at 0. Exact, in closed form (docs/theory.md section 4,
// "The task chain"; the same values as the forward twist recursion of the virtual massless
// P P P R R R chain with joint values x(t), to rounding). For every model but the
// 6-DOF, 6-actuator one, also the task screws H (V_p = H dx) and their time derivatives dH, d2H
// (the task chain's terminal Jacobian and its derivatives, docs/theory.md section 9).
#pragma once

#include "seapkm/model/pkm_data.hpp"

namespace seapkm {

// Row i (i < model.task_dof) is the model's i-th task coordinate, column k its k-th time
// derivative (k = 0..4); rows task_dof..5 are not read. For the hexapod (all six coordinates) row
// i is simply (x, y, z, a, b, c)[i].
using TaskDerivatives = Eigen::Matrix<double, 6, 5>;

void platform_motion(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept;

// The platform pose data.C_p alone (column 0 of x), computed exactly as platform_motion does.
void platform_pose(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept;

// For a platform motion given directly (data.C_p, V_p..d3V_p set): the six task-chain coordinates
// and their derivatives in data.x_full and H, dH, d2H. Status inconsistent_motion (failed_joint =
// the coordinate, failed_order = the derivative) if the motion moves a coordinate outside the
// model's task, task_singular at b = +-90 deg. Only needed when !model.twist_space_square.
PkmStatus task_coordinates_from_pose(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept;

}  // namespace seapkm
