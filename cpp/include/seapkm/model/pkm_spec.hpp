// Everything needed to build a PkmModel, as read from a model file (io/model_yaml.hpp) or the
// plain-text format (io/text_format.hpp).
#pragma once

#include <vector>

#include "seapkm/model/pkm_model.hpp"

namespace seapkm {

struct PkmSpec {
  std::vector<LimbSpec> limbs;
  PlatformSpec platform;
  std::vector<ActuatorSpec> actuators;
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);
  RedundancySpec redundancy;

  PkmModel build() const { return PkmModel(limbs, platform, actuators, gravity, redundancy); }
};

}  // namespace seapkm
