// Forward kinematics by the product of exponentials: C_k = C_{k-1} B_k exp(X_k q_k).
#pragma once

#include "seapkm/model/chain_data.hpp"

namespace seapkm {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;

// Fills data.C and data.C_rel from joint values q [n].
void forward_kinematics(const ChainModel& model, ChainData& data, const ConstVectorRef& q) noexcept;

// exp(hat(X_k) q) of joint k in its body frame.
Pose joint_motion(const ChainModel& model, int k, double q) noexcept;

}  // namespace seapkm
