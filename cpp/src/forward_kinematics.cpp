#include "seapkm/algorithm/forward_kinematics.hpp"

namespace seapkm {

Pose joint_motion(const ChainModel& model, int k, double q) noexcept {
  return model.type[k] == JointType::revolute ? exp_revolute(model.X[k], q) : exp_prismatic(model.X[k], q);
}

void forward_kinematics(const ChainModel& model, ChainData& data, const ConstVectorRef& q) noexcept {
  for (int k = 0; k < model.n; ++k) {
    data.C_rel[k] = model.B[k] * joint_motion(model, k, q[k]);
    data.C[k] = k == 0 ? data.C_rel[k] : data.C[k - 1] * data.C_rel[k];
  }
}

}  // namespace seapkm
