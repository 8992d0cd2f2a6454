// PKM model construction and the solver: one sample (control loop) or a batch over a trajectory.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "common.hpp"
#include "seapkm/algorithm/actuator_forces.hpp"

namespace nb = nanobind;
using namespace seapkm;
using seapkm_py::InArray;
using seapkm_py::new_array;
using seapkm_py::OutArray;

namespace {

// A model, its data and options: one per thread of use.
struct Solver {
  explicit Solver(const PkmModel& m) : model(m), data(m) {}
  const PkmModel& model;
  PkmData data;
  PkmOptions options;
};

std::string describe_failure(const PkmModel& model, const PkmData& d) {
  std::string s;
  if (d.failed_limb >= 0) s += "limb " + model.limb_names[d.failed_limb] + ": ";
  s += to_string(d.status);
  char buf[160];
  switch (d.status) {
    case PkmStatus::joint_limit: {
      const ChainModel& c = model.limbs[d.failed_limb];
      std::snprintf(buf, sizeof buf, " (joint %d = %.6g outside [%.6g, %.6g])", d.failed_joint, d.failed_value,
                    c.lower[d.failed_joint], c.upper[d.failed_joint]);
      s += buf;
      break;
    }
    case PkmStatus::limb_singular:
    case PkmStatus::actuation_singular:
      std::snprintf(buf, sizeof buf, " (condition number %.3g)", d.failed_value);
      s += buf;
      break;
    case PkmStatus::ik_not_converged:
    case PkmStatus::unreachable:
      if (d.failed_value > 0) {
        std::snprintf(buf, sizeof buf, " (pose residual %.3g)", d.failed_value);
        s += buf;
      }
      break;
    default:
      break;
  }
  return s;
}

// A new numpy float64 array owning uninitialised memory (every element is written by the caller).
OutArray new_array_uninit(std::initializer_list<size_t> shape) {
  size_t size = 1;
  for (size_t n : shape) size *= n;
  double* buf = new double[size == 0 ? 1 : size];
  nb::capsule owner(buf, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return OutArray(buf, shape.size(), shape.begin(), owner);
}

// per-sample output arrays, (N, L) unless noted: allocated once per batch, then each sample is
// written straight into them through raw pointers (no per-sample lookups or allocations)
struct BatchOutput {
  // (N, L) arrays, in the key order of the returned dict
  enum Vec { d2qm, d2theta, d2u, deflection, dqm, dtheta, du, limb_condition, qm, tau, theta, u, kVec };
  static constexpr const char* kVecNames[kVec] = {"d2qm", "d2theta", "d2u", "deflection", "dqm", "dtheta",
                                                  "du", "limb_condition", "qm", "tau", "theta", "u"};
  // (N, L, 6) arrays
  enum Joint { d2q, d3q, d4q, dq, q, kJoint };
  static constexpr const char* kJointNames[kJoint] = {"d2q", "d3q", "d4q", "dq", "q"};

  explicit BatchOutput(size_t N) : N(N) {
    for (int k = 0; k < kVec; ++k) {
      vec[k] = new_array_uninit({N, 6});
      vec_ptr[k] = vec[k].data();
    }
    for (int k = 0; k < kJoint; ++k) {
      joint[k] = new_array_uninit({N, 6, 6});
      joint_ptr[k] = joint[k].data();
    }
    actuation_condition = new_array_uninit({N});
    platform_pose = new_array_uninit({N, 4, 4});
    platform_twist = new_array_uninit({N, 4, 6});
    actuation_condition_ptr = actuation_condition.data();
    platform_pose_ptr = platform_pose.data();
    platform_twist_ptr = platform_twist.data();
  }

  void write(size_t i, const PkmData& d) noexcept {
    const Vector6* v[kVec] = {&d.d2qm, &d.d2theta, &d.d2u,  &d.deflection,     &d.dqm, &d.dtheta,
                              &d.du,   &d.limb_condition, &d.qm, &d.tau, &d.theta, &d.u};
    for (int k = 0; k < kVec; ++k) std::memcpy(vec_ptr[k] + 6 * i, v[k]->data(), 6 * sizeof(double));
    actuation_condition_ptr[i] = d.actuation_condition;
    // (limb, joint) layout: the row-major (6, 6) block is the column-major column-per-limb matrix
    // read as is, so a plain copy
    const Matrix6* j[kJoint] = {&d.d2q, &d.d3q, &d.d4q, &d.dq, &d.q};
    for (int k = 0; k < kJoint; ++k) std::memcpy(joint_ptr[k] + 36 * i, j[k]->data(), 36 * sizeof(double));
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> T(platform_pose_ptr + 16 * i);
    T.topLeftCorner<3, 3>() = d.C_p.R;
    T.topRightCorner<3, 1>() = d.C_p.r;
    T.row(3) << 0.0, 0.0, 0.0, 1.0;
    double* tw = platform_twist_ptr + 24 * i;
    std::memcpy(tw + 0, d.V_p.data(), 6 * sizeof(double));
    std::memcpy(tw + 6, d.dV_p.data(), 6 * sizeof(double));
    std::memcpy(tw + 12, d.d2V_p.data(), 6 * sizeof(double));
    std::memcpy(tw + 18, d.d3V_p.data(), 6 * sizeof(double));
  }

  // zero the samples from `first` on (not solved: the batch stopped at a failure)
  void zero_from(size_t first) noexcept {
    if (first >= N) return;
    const size_t n = N - first;
    for (int k = 0; k < kVec; ++k) std::memset(vec_ptr[k] + 6 * first, 0, 6 * n * sizeof(double));
    for (int k = 0; k < kJoint; ++k) std::memset(joint_ptr[k] + 36 * first, 0, 36 * n * sizeof(double));
    std::memset(actuation_condition_ptr + first, 0, n * sizeof(double));
    std::memset(platform_pose_ptr + 16 * first, 0, 16 * n * sizeof(double));
    std::memset(platform_twist_ptr + 24 * first, 0, 24 * n * sizeof(double));
  }

  nb::dict to_dict(long failed_index, const std::string& message) {
    if (failed_index >= 0) zero_from(size_t(failed_index));
    nb::dict out;
    for (int k = 0; k < kVec; ++k) out[kVecNames[k]] = vec[k];
    for (int k = 0; k < kJoint; ++k) out[kJointNames[k]] = joint[k];
    out["actuation_condition"] = actuation_condition;
    out["platform_pose"] = platform_pose;
    out["platform_twist"] = platform_twist;
    out["failed_index"] = failed_index;
    out["message"] = message;
    return out;
  }

  size_t N;
  OutArray vec[kVec], joint[kJoint];
  double* vec_ptr[kVec];
  double* joint_ptr[kJoint];
  OutArray actuation_condition, platform_pose, platform_twist;
  double* actuation_condition_ptr;
  double* platform_pose_ptr;
  double* platform_twist_ptr;
};

}  // namespace

void bind_pkm(nb::module_& m) {
  nb::class_<LimbSpec>(m, "LimbSpec")
      .def(nb::init<>())
      .def_rw("name", &LimbSpec::name)
      .def_rw("joints", &LimbSpec::joints)
      .def_rw("bodies", &LimbSpec::bodies)
      .def_rw("actuated", &LimbSpec::actuated)
      .def_rw("attach", &LimbSpec::attach);

  nb::class_<PlatformSpec>(m, "PlatformSpec")
      .def(nb::init<>())
      .def_prop_rw(
          "home", [](const PlatformSpec& p) { return p.home.matrix(); },
          [](PlatformSpec& p, const Matrix4& T) { p.home = Pose(T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>()); })
      .def_rw("mass", &PlatformSpec::mass)
      .def_rw("com", &PlatformSpec::com)
      .def_rw("inertia", &PlatformSpec::inertia);

  nb::class_<ActuatorSpec>(m, "ActuatorSpec")
      .def(nb::init<>())
      .def_rw("stiffness", &ActuatorSpec::stiffness)
      .def_rw("motor_inertia", &ActuatorSpec::motor_inertia)
      .def_rw("motor_damping", &ActuatorSpec::motor_damping);

  nb::class_<PkmModel>(m, "PkmModel")
      .def(nb::init<const std::vector<LimbSpec>&, const PlatformSpec&, const std::vector<ActuatorSpec>&,
                    const Vector3&>(),
           nb::arg("limbs"), nb::arg("platform"), nb::arg("actuators"), nb::arg("gravity"))
      .def_ro("L", &PkmModel::L)
      .def_ro("limb_names", &PkmModel::limb_names)
      .def_ro("actuated", &PkmModel::actuated)
      .def_ro("stiffness", &PkmModel::stiffness)
      .def_ro("motor_inertia", &PkmModel::motor_inertia)
      .def_ro("motor_damping", &PkmModel::motor_damping)
      .def_ro("gravity", &PkmModel::gravity)
      .def_prop_ro("platform_home", [](const PkmModel& p) { return p.platform_home.matrix(); })
      .def_prop_ro("limb_is_ups", [](const PkmModel& p) {
        std::vector<bool> v;
        for (const auto& g : p.ups) v.push_back(g.valid);
        return v;
      })
      .def("limb", [](const PkmModel& p, int l) -> const ChainModel& { return p.limbs.at(l); },
           nb::rv_policy::reference_internal);

  nb::class_<PkmOptions>(m, "PkmOptions")
      .def(nb::init<>())
      .def_rw("max_condition", &PkmOptions::max_condition)
      .def_rw("newton_max_iterations", &PkmOptions::newton_max_iterations)
      .def_rw("newton_tolerance", &PkmOptions::newton_tolerance)
      .def_rw("check_joint_limits", &PkmOptions::check_joint_limits);

  nb::class_<Solver>(m, "Solver")
      .def(nb::init<const PkmModel&>(), nb::keep_alive<1, 2>())
      .def_rw("options", &Solver::options)
      .def("reset", [](Solver& s) {
        s.data.q.setZero();
        s.data.warm = false;
      })
      // x: (N, 5, 6) task coordinates and derivatives; returns a dict of arrays, stops at the first
      // failing sample (failed_index >= 0, message says why)
      .def("solve_task_batch", [](Solver& s, InArray x) {
        const size_t N = x.shape(0);
        BatchOutput out(N);
        TaskDerivatives xd;
        long failed = -1;
        std::string message;
        {
          nb::gil_scoped_release release;
          for (size_t i = 0; i < N; ++i) {
            // input row-major (5, 6): order k, coordinate j -> column k
            // (the column-major 6 x 5 matrix has the same memory layout: a plain copy)
            std::memcpy(xd.data(), x.data() + 30 * i, 30 * sizeof(double));
            if (solve_task_sample(s.model, s.data, xd, s.options) != PkmStatus::ok) {
              failed = long(i);
              message = describe_failure(s.model, s.data);
              break;
            }
            out.write(i, s.data);
          }
        }
        return out.to_dict(failed, message);
      })
      // poses (N, 4, 4), twists (N, 4, 6) = V_p, dV_p, d2V_p, d3V_p (platform frame)
      .def("solve_pose_batch", [](Solver& s, InArray poses, InArray twists) {
        const size_t N = poses.shape(0);
        BatchOutput out(N);
        long failed = -1;
        std::string message;
        {
          nb::gil_scoped_release release;
          for (size_t i = 0; i < N; ++i) {
            const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> T(poses.data() + 16 * i);
            const double* tw = twists.data() + 24 * i;
            const Pose C(T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>());
            if (solve_pose_sample(s.model, s.data, C, Eigen::Map<const Vector6>(tw), Eigen::Map<const Vector6>(tw + 6),
                                  Eigen::Map<const Vector6>(tw + 12), Eigen::Map<const Vector6>(tw + 18),
                                  s.options) != PkmStatus::ok) {
              failed = long(i);
              message = describe_failure(s.model, s.data);
              break;
            }
            out.write(i, s.data);
          }
        }
        return out.to_dict(failed, message);
      })
      // limb body poses at the last solved sample: (L, 6, 4, 4)
      .def("limb_body_poses", [](const Solver& s) {
        OutArray out = new_array({size_t(s.model.L), 6, 4, 4});
        for (int l = 0; l < s.model.L; ++l)
          for (int k = 0; k < 6; ++k)
            Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(out.data() + (l * 6 + k) * 16) =
                s.data.limb[l].C[k].matrix();
        return out;
      })
      .def("limb_wrenches", [](const Solver& s) {
        // Q, dQ, d2Q of every limb at the last sample: (3, L, 6)
        OutArray out = new_array({3, size_t(s.model.L), 6});
        for (int l = 0; l < s.model.L; ++l) {
          Eigen::Map<Vector6>(out.data() + l * 6) = s.data.limb[l].Q;
          Eigen::Map<Vector6>(out.data() + 36 + l * 6) = s.data.limb[l].dQ;
          Eigen::Map<Vector6>(out.data() + 72 + l * 6) = s.data.limb[l].d2Q;
        }
        return out;
      })
      .def("actuator_matrix", [](const Solver& s) { return nb::make_tuple(s.data.A, s.data.dA, s.data.d2A); });
}
