// Platform pose and body-twist derivatives from task coordinates x = (x, y, z, a, b, c):
// position = home position + (x, y, z), R = R_home Rx(a) Ry(b) Rz(c). Exact: the forward twist
// recursion of a virtual massless P P P R R R chain with joint values x(t) (algorithm.md section 4).
#pragma once

#include "seapkm/model/pkm_data.hpp"

namespace seapkm {

// Column k of x_derivatives is the k-th time derivative of x (k = 0..4).
using TaskDerivatives = Eigen::Matrix<double, 6, 5>;

void platform_motion(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept;

}  // namespace seapkm
