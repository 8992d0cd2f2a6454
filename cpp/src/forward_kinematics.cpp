#include "seapkm/algorithm/forward_kinematics.hpp"

namespace seapkm {

Pose joint_motion(const ChainModel& model, int k, double q) noexcept {
  return model.type[k] == JointType::revolute ? exp_revolute(model.X[k], q) : exp_prismatic(model.X[k], q);
}

void forward_kinematics(const ChainModel& model, ChainData& data, const ConstVectorRef& q) noexcept {
  for (int k = 0; k < model.n; ++k) {
    Pose& C_rel = data.C_rel[k];
    // B_k is a pure translation except for the tip frame (body frames have world orientation);
    // a screw through the body origin, X = (e; 0), is a pure rotation
    if (model.B_is_translation[k] && model.screw_kind[k] == ScrewKind::rotation) {
      C_rel.R = axis_rotation(model.X[k].head<3>(), q[k]);
      C_rel.r = model.B[k].r;
    } else if (model.B_is_translation[k] && model.screw_kind[k] == ScrewKind::translation) {
      C_rel.R.setIdentity();
      C_rel.r = model.X[k].tail<3>() * q[k] + model.B[k].r;
    } else {
      const Pose M = joint_motion(model, k, q[k]);
      if (model.B_is_translation[k])
        C_rel = Pose(M.R, M.r + model.B[k].r);
      else
        C_rel = model.B[k] * M;
    }
    if (k == 0) {
      data.C[k] = C_rel;
    } else {
      const Pose& P = data.C[k - 1];
      data.C[k].R.noalias() = P.R * C_rel.R;
      data.C[k].r.noalias() = P.R * C_rel.r;
      data.C[k].r += P.r;
    }
  }
}

}  // namespace seapkm
