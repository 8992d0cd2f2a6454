// Plain-text formats for C++ programs: streams of task samples (the C++ library evaluates no
// trajectory files) and an older model format (the model file itself is read by
// io/model_yaml.hpp). The files are written from Python by examples/cpp/export_text.py
// (write_task_samples, write_model_text); the model text holds exactly the numbers of the
// validated model, so a C++ program and the Python package solve the same PKM.
//
// Model file (version 2): whitespace-separated tokens, '#' starts a comment, in this order
//   seapkm_model 2
//   gravity gx gy gz
//   platform_home R00 R01 R02 R10 .. R22 rx ry rz          (pose of the platform frame, world)
//   platform_body mass cx cy cz I00 I01 .. I22            (com in the platform frame, inertia about it)
//   task D i_1 .. i_D                                      (task coordinates, indices into x y z a b c)
//   limbs L
//   L times:  limb NAME N_ACTUATED k_1 .. k_N_ACTUATED N_JOINTS ATTACH(0|1) [ax ay az]
//             N_JOINTS times: joint revolute|prismatic ex ey ez px py pz lower upper
//             N_JOINTS times: body mass cx cy cz I00 .. I22  (world, at home; inertia about the com)
//   actuators N_A, then N_A times: actuator stiffness motor_inertia motor_damping
//   redundancy none | redundancy minimum-norm N_W w_1 .. w_N_W   (N_W = 0: all weights 1)
// Version 1 (six coordinates, one actuator per limb) has no task, actuators or redundancy lines
// and "limb NAME ACTUATED_INDEX N_JOINTS ..."; it is still read.
// Numbers are anything std::strtod reads (including inf, -inf).
//
// Task-sample file: "seapkm_task_samples 2", N, D, then N rows of 1 + 5 D numbers:
//   t, x (D), dx (D), d2x (D), d3x (D), d4x (D)    the model's task coordinates in its order
// (version 1: no D, always the six coordinates x, y, z, a, b, c).
//
// These readers allocate and throw std::runtime_error naming the file and token: call them before
// the control loop, never inside it. A message shows a token as printable ASCII (other bytes as
// \xNN, at most 40 characters); limb names must be UTF-8. They are fuzzed (tests/fuzz).
#pragma once

#include <istream>
#include <string>
#include <vector>

#include "seapkm/algorithm/platform_motion.hpp"
#include "seapkm/model/pkm_model.hpp"
#include "seapkm/model/pkm_spec.hpp"

namespace seapkm {

// Samples of task coordinates and their first four derivatives.
struct TaskSamples {
  int task_dof = 6;                  // D, rows of each x used
  std::vector<double> t;             // [N] s
  std::vector<TaskDerivatives> x;    // [N] column k = k-th time derivative of the task coordinates
};

PkmSpec read_model_text(const std::string& path);
TaskSamples read_task_samples_text(const std::string& path);
// The same from a stream (e.g. a std::istringstream of text received otherwise); name is used in
// the error messages in place of the file's path.
PkmSpec read_model_text(std::istream& in, const std::string& name);
TaskSamples read_task_samples_text(std::istream& in, const std::string& name);

}  // namespace seapkm
