// Limb inverse kinematics: joint values of one limb that put its terminal frame at the platform
// pose (closed form for U-P-S limbs, warm-started Newton otherwise), then the joint velocities,
// accelerations, jerks and snaps from the platform twist derivatives (docs/theory.md section 4):
//   dq  = J^-1 V_p,                 d2q = J^-1 (dV_p - dJ dq),
//   d3q = J^-1 (d2V_p - 2 dJ d2q - d2J dq),
//   d4q = J^-1 (d3V_p - 3 dJ d3q - 3 d2J d2q - d3J dq)      with one LU of J for all orders.
#pragma once

#include "seapkm/model/pkm_data.hpp"

namespace seapkm {

// Position level for limb l at platform pose data.C_p; the current data.q.col(l) is the warm start
// and selects the closed-form branch. On success data.q.col(l), data.limb[l].C and .J are set.
PkmStatus limb_position_ik(const PkmModel& model, PkmData& data, int l, const PkmOptions& options) noexcept;

// Velocity to snap level for limb l (after limb_position_ik): LU and inverse of J, its condition
// number, dq..d4q, and J's time derivatives in data.limb[l].
PkmStatus limb_higher_order_ik(const PkmModel& model, PkmData& data, int l, const PkmOptions& options) noexcept;

// limb_higher_order_ik up to the derivative max_order of q: 2 gives dq, d2q (and dJ), as needed
// for u alone; 4 is limb_higher_order_ik. Also fills data.limb_J_inv[l].
PkmStatus limb_derivative_ik(const PkmModel& model, PkmData& data, int l, const PkmOptions& options,
                             int max_order) noexcept;

// Closed-form position IK of a U-P-S limb; the branch nearest to q_near is returned.
// Returns false when the pose cannot be reached by the U or S joint.
bool ups_position_ik(const ChainModel& chain, const UpsGeometry& ups, const Pose& platform_home,
                     const Pose& C_p, const Vector6& q_near, Vector6& q) noexcept;

// Sets ups.u_mirror, u_phi, s_mirror, s_phi, s_psi (the second branches without trigonometry)
// from the limb's unit joint axes and ups.home_direction; called once when the model is built.
void set_ups_second_branches(const std::vector<JointSpec>& joints, UpsGeometry& ups) noexcept;

}  // namespace seapkm
