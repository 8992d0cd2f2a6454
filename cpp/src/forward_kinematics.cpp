#include "seapkm/algorithm/forward_kinematics.hpp"

namespace seapkm {

Pose joint_motion(const ChainModel& model, int k, double q) noexcept {
  return model.type[k] == JointType::revolute ? exp_revolute(model.X[k], q) : exp_prismatic(model.X[k], q);
}

void forward_kinematics(const ChainModel& model, ChainData& data, const ConstVectorRef& q) noexcept {
  for (int k = 0; k < model.n; ++k) {
    // B_k is a pure translation except for the tip frame (body frames have world orientation)
    const Pose M = joint_motion(model, k, q[k]);
    if (model.B_is_translation[k])
      data.C_rel[k] = Pose(M.R, M.r + model.B[k].r);
    else
      data.C_rel[k] = model.B[k] * M;
    data.C[k] = k == 0 ? data.C_rel[k] : data.C[k - 1] * data.C_rel[k];
  }
}

}  // namespace seapkm
