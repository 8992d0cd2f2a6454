#include "seapkm/algorithm/platform_motion.hpp"

#include "seapkm/algorithm/twist_derivatives.hpp"

namespace seapkm {

void platform_motion(const PkmModel& model, PkmData& data, const TaskDerivatives& x) noexcept {
  const ChainModel& chain = model.task_chain;
  forward_kinematics(chain, data.task, x.col(0));
  twist_derivatives(chain, data.task, x.col(1), x.col(2), x.col(3), x.col(4), 3, false);
  const int n = chain.n - 1;
  data.C_p = data.task.C[n];
  data.V_p = data.task.V[n];
  data.dV_p = data.task.dV[n];
  data.d2V_p = data.task.d2V[n];
  data.d3V_p = data.task.d3V[n];
}

}  // namespace seapkm
