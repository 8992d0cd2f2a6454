#include "seapkm/algorithm/actuator_forces.hpp"

namespace seapkm {

void sea_feedforward(const PkmModel& model, PkmData& data) noexcept {
  const ActuatorVector compliance = model.stiffness.cwiseInverse();
  data.deflection = compliance.cwiseProduct(data.u);
  data.qm = data.theta + data.deflection;
  data.dqm = data.dtheta + compliance.cwiseProduct(data.du);
  data.d2qm = data.d2theta + compliance.cwiseProduct(data.d2u);
  data.tau = model.motor_inertia.cwiseProduct(data.d2qm) + model.motor_damping.cwiseProduct(data.dqm) + data.u;
}

}  // namespace seapkm
