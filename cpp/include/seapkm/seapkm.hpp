// seapkm: inverse dynamics with time derivatives and the SEA feed-forward of parallel kinematic
// manipulators. Including this header gives the whole C++ API.
//
// Use in a control loop (docs/performance.md):
//   const seapkm::PkmModel model = seapkm::read_model_yaml("model.yaml").model;  // once
//   seapkm::PkmData data(model);                 // once per thread, before the loop
//   // every tick, with x the task coordinates and 4 derivatives (rows 0..task_dof-1 of a 6 x 5):
//   if (seapkm::solve_task_sample(model, data, x) == seapkm::PkmStatus::ok) use(data.tau);
// One Model shared (never written by an algorithm), one Data per thread. The per-tick calls are
// noexcept and do not allocate, lock or do I/O; model construction and the file readers do.
#pragma once

#include "seapkm/lie/adjoint.hpp"
#include "seapkm/lie/inertia.hpp"
#include "seapkm/lie/se3.hpp"
#include "seapkm/lie/types.hpp"
#include "seapkm/model/chain_data.hpp"
#include "seapkm/model/chain_model.hpp"
#include "seapkm/model/pkm_data.hpp"
#include "seapkm/model/pkm_model.hpp"
#include "seapkm/model/pkm_topology.hpp"
#include "seapkm/algorithm/forward_kinematics.hpp"
#include "seapkm/algorithm/twist_derivatives.hpp"
#include "seapkm/algorithm/jacobian_derivatives.hpp"
#include "seapkm/algorithm/inverse_dynamics_dt.hpp"
#include "seapkm/algorithm/limb_inverse_kinematics.hpp"
#include "seapkm/algorithm/platform_motion.hpp"
#include "seapkm/algorithm/actuator_forces.hpp"
#include "seapkm/algorithm/task_forward_dynamics.hpp"
#include "seapkm/algorithm/sea_simulator.hpp"
#include "seapkm/io/model_yaml.hpp"
#include "seapkm/io/text_format.hpp"

namespace seapkm {

// Library version (major, minor, patch), as in the CMake package.
inline constexpr int kVersionMajor = 0;
inline constexpr int kVersionMinor = 1;
inline constexpr int kVersionPatch = 0;

}  // namespace seapkm
