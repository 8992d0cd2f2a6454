// A plain-text model and trajectory format for C++ programs that cannot read the YAML model files
// (the C++ library has no YAML parser). The files are written from Python by
// examples/cpp/export_text.py (write_model_text, write_task_samples) and hold exactly the numbers
// of the validated model, so a C++ program and the Python package solve the same PKM.
//
// Model file: whitespace-separated tokens, '#' starts a comment, in this order
//   seapkm_model 1
//   gravity gx gy gz
//   platform_home R00 R01 R02 R10 .. R22 rx ry rz          (pose of the platform frame, world)
//   platform_body mass cx cy cz I00 I01 .. I22            (com in the platform frame, inertia about it)
//   limbs L
//   L times:  limb NAME ACTUATED_INDEX N_JOINTS ATTACH(0|1) [ax ay az]
//             N_JOINTS times: joint revolute|prismatic ex ey ez px py pz lower upper
//             N_JOINTS times: body mass cx cy cz I00 .. I22  (world, at home; inertia about the com)
//   L times:  actuator stiffness motor_inertia motor_damping
// Numbers are anything std::strtod reads (including inf, -inf).
//
// Task-sample file: "seapkm_task_samples 1", N, then N rows of 31 numbers:
//   t, x (6), dx (6), d2x (6), d3x (6), d4x (6)      task coordinates (x, y, z, a, b, c)
//
// These readers allocate and throw std::runtime_error naming the file and token: call them before
// the control loop, never inside it.
#pragma once

#include <string>
#include <vector>

#include "seapkm/algorithm/platform_motion.hpp"
#include "seapkm/model/pkm_model.hpp"

namespace seapkm {

// Everything needed to build a PkmModel.
struct PkmSpec {
  std::vector<LimbSpec> limbs;
  PlatformSpec platform;
  std::vector<ActuatorSpec> actuators;
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);

  PkmModel build() const { return PkmModel(limbs, platform, actuators, gravity); }
};

// Samples of task coordinates and their first four derivatives.
struct TaskSamples {
  std::vector<double> t;             // [N] s
  std::vector<TaskDerivatives> x;    // [N] column k = k-th time derivative of (x, y, z, a, b, c)
};

PkmSpec read_model_text(const std::string& path);
TaskSamples read_task_samples_text(const std::string& path);

}  // namespace seapkm
