// PKM model construction and the solver: one sample (control loop) or a batch over a trajectory.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "common.hpp"
#include "seapkm/algorithm/actuator_forces.hpp"
#include "seapkm/io/model_yaml.hpp"

namespace nb = nanobind;
using namespace seapkm;
using seapkm_py::InArray;
using seapkm_py::new_array;
using seapkm_py::OutArray;
using seapkm_py::require_shape;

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
    case PkmStatus::inconsistent_motion:
      if (d.failed_limb < 0 && d.failed_joint >= 0) {
        std::snprintf(buf, sizeof buf, " (the motion moves task-chain coordinate '%s' (derivative %d) to %.3g, "
                      "which is not one of the model's task coordinates)", kTaskNames[d.failed_joint], d.failed_order,
                      d.failed_value);
      } else {
        std::snprintf(buf, sizeof buf, " (residual %.3g outside the range of its Jacobian at derivative order %d)",
                      d.failed_value, d.failed_order);
      }
      s += buf;
      break;
    case PkmStatus::task_singular:
      std::snprintf(buf, sizeof buf, " (b = %.6g rad)", d.failed_value);
      s += buf;
      break;
    case PkmStatus::invalid_pose:
      std::snprintf(buf, sizeof buf, " (|R^T R - I| = %.3g or det R < 0)", d.failed_value);
      s += buf;
      break;
    case PkmStatus::non_finite_output: {
      static const char* what[4] = {"u", "du", "d2u", "the SEA outputs (q_m, tau)"};
      const int k = d.failed_order >= 0 && d.failed_order < 4 ? d.failed_order : 0;
      std::snprintf(buf, sizeof buf, " (%s of actuator %d)", what[k], d.failed_joint + 1);
      s += buf;
      break;
    }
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

// per-sample output arrays: allocated once per batch, then each sample is written straight into
// them through raw pointers (no per-sample lookups or allocations)
struct BatchOutput {
  // (N, n_a) arrays, in the key order of the returned dict
  enum Vec { d2qm, d2theta, d2u, deflection, dqm, dtheta, du, qm, tau, theta, u, kVec };
  static constexpr const char* kVecNames[kVec] = {"d2qm", "d2theta", "d2u", "deflection", "dqm", "dtheta",
                                                  "du", "qm", "tau", "theta", "u"};
  // (N, L, 6) arrays (rows >= n_l of a limb zero)
  enum Joint { d2q, d3q, d4q, dq, q, kJoint };
  static constexpr const char* kJointNames[kJoint] = {"d2q", "d3q", "d4q", "dq", "q"};

  BatchOutput(size_t N, const PkmModel& model) : N(N), na(size_t(model.n_actuators)), L(size_t(model.L)) {
    for (int k = 0; k < kVec; ++k) {
      vec[k] = new_array_uninit({N, na});
      vec_ptr[k] = vec[k].data();
    }
    for (int k = 0; k < kJoint; ++k) {
      joint[k] = new_array_uninit({N, L, 6});
      joint_ptr[k] = joint[k].data();
    }
    limb_condition = new_array_uninit({N, L});
    limb_condition_ptr = limb_condition.data();
    actuation_condition = new_array_uninit({N});
    platform_pose = new_array_uninit({N, 4, 4});
    platform_twist = new_array_uninit({N, 4, 6});
    actuation_condition_ptr = actuation_condition.data();
    platform_pose_ptr = platform_pose.data();
    platform_twist_ptr = platform_twist.data();
  }

  void write(size_t i, const PkmData& d) noexcept {
    const ActuatorVector* v[kVec] = {&d.d2qm, &d.d2theta, &d.d2u, &d.deflection, &d.dqm, &d.dtheta,
                                     &d.du,   &d.qm,      &d.tau, &d.theta,      &d.u};
    for (int k = 0; k < kVec; ++k) std::memcpy(vec_ptr[k] + na * i, v[k]->data(), na * sizeof(double));
    std::memcpy(limb_condition_ptr + L * i, d.limb_condition.data(), L * sizeof(double));
    actuation_condition_ptr[i] = d.actuation_condition;
    // (limb, joint) layout: the row-major (L, 6) block is the column-major column-per-limb matrix
    // read as is, so a plain copy
    const Matrix6X* j[kJoint] = {&d.d2q, &d.d3q, &d.d4q, &d.dq, &d.q};
    for (int k = 0; k < kJoint; ++k) std::memcpy(joint_ptr[k] + 6 * L * i, j[k]->data(), 6 * L * sizeof(double));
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
    for (int k = 0; k < kVec; ++k) std::memset(vec_ptr[k] + na * first, 0, na * n * sizeof(double));
    for (int k = 0; k < kJoint; ++k) std::memset(joint_ptr[k] + 6 * L * first, 0, 6 * L * n * sizeof(double));
    std::memset(limb_condition_ptr + L * first, 0, L * n * sizeof(double));
    std::memset(actuation_condition_ptr + first, 0, n * sizeof(double));
    std::memset(platform_pose_ptr + 16 * first, 0, 16 * n * sizeof(double));
    std::memset(platform_twist_ptr + 24 * first, 0, 24 * n * sizeof(double));
  }

  nb::dict to_dict(long failed_index, const std::string& message) {
    if (failed_index >= 0) zero_from(size_t(failed_index));
    nb::dict out;
    for (int k = 0; k < kVec; ++k) out[kVecNames[k]] = vec[k];
    for (int k = 0; k < kJoint; ++k) out[kJointNames[k]] = joint[k];
    out["limb_condition"] = limb_condition;
    out["actuation_condition"] = actuation_condition;
    out["platform_pose"] = platform_pose;
    out["platform_twist"] = platform_twist;
    out["failed_index"] = failed_index;
    out["message"] = message;
    return out;
  }

  size_t N, na, L;
  OutArray vec[kVec], joint[kJoint];
  double* vec_ptr[kVec];
  double* joint_ptr[kJoint];
  OutArray limb_condition, actuation_condition, platform_pose, platform_twist;
  double* limb_condition_ptr;
  double* actuation_condition_ptr;
  double* platform_pose_ptr;
  double* platform_twist_ptr;
};

Eigen::VectorXd to_vector(const ActuatorVector& v) { return v; }

}  // namespace

void bind_pkm(nb::module_& m) {
  nb::class_<LimbSpec>(m, "LimbSpec")
      .def(nb::init<>())
      .def_rw("name", &LimbSpec::name)
      .def_rw("joints", &LimbSpec::joints)
      .def_rw("bodies", &LimbSpec::bodies)
      .def_rw("actuated", &LimbSpec::actuated)
      .def_rw("actuated_joints", &LimbSpec::actuated_joints)
      .def_rw("attach", &LimbSpec::attach);

  nb::class_<PlatformSpec>(m, "PlatformSpec")
      .def(nb::init<>())
      .def_prop_rw(
          "home", [](const PlatformSpec& p) { return p.home.matrix(); },
          [](PlatformSpec& p, const Matrix4& T) { p.home = Pose(T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>()); })
      .def_rw("mass", &PlatformSpec::mass)
      .def_rw("com", &PlatformSpec::com)
      .def_rw("inertia", &PlatformSpec::inertia)
      .def_rw("task", &PlatformSpec::task);

  nb::class_<RedundancySpec>(m, "RedundancySpec")
      .def(nb::init<>())
      .def_rw("minimum_norm", &RedundancySpec::minimum_norm)
      .def_rw("weights", &RedundancySpec::weights);

  nb::class_<ActuatorSpec>(m, "ActuatorSpec")
      .def(nb::init<>())
      .def_rw("stiffness", &ActuatorSpec::stiffness)
      .def_rw("motor_inertia", &ActuatorSpec::motor_inertia)
      .def_rw("motor_damping", &ActuatorSpec::motor_damping);

  nb::class_<PkmModel>(m, "PkmModel")
      .def(nb::init<const std::vector<LimbSpec>&, const PlatformSpec&, const std::vector<ActuatorSpec>&,
                    const Vector3&, const RedundancySpec&>(),
           nb::arg("limbs"), nb::arg("platform"), nb::arg("actuators"), nb::arg("gravity"),
           nb::arg("redundancy") = RedundancySpec())
      .def_ro("L", &PkmModel::L)
      .def_ro("task_dof", &PkmModel::task_dof)
      .def_ro("n_actuators", &PkmModel::n_actuators)
      .def_ro("task_axes", &PkmModel::task_axes)
      .def_ro("limb_names", &PkmModel::limb_names)
      .def_ro("actuator_limb", &PkmModel::actuator_limb)
      .def_ro("actuator_joint", &PkmModel::actuator_joint)
      .def_ro("redundant", &PkmModel::redundant)
      .def_ro("twist_space_square", &PkmModel::twist_space_square)
      .def_prop_ro("stiffness", [](const PkmModel& p) { return to_vector(p.stiffness); })
      .def_prop_ro("motor_inertia", [](const PkmModel& p) { return to_vector(p.motor_inertia); })
      .def_prop_ro("motor_damping", [](const PkmModel& p) { return to_vector(p.motor_damping); })
      .def_prop_ro("actuator_weights", [](const PkmModel& p) { return to_vector(p.actuator_weights); })
      .def_prop_ro("massless_free_directions", [](const PkmModel& p) { return p.massless_free_directions; })
      .def_prop_ro("limb_joint_counts", [](const PkmModel& p) {
        std::vector<int> n;
        for (const auto& c : p.limbs) n.push_back(c.n);
        return n;
      })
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
      .def_rw("check_joint_limits", &PkmOptions::check_joint_limits)
      .def_rw("consistency_tolerance", &PkmOptions::consistency_tolerance);

  nb::class_<Solver>(m, "Solver")
      .def(nb::init<const PkmModel&>(), nb::keep_alive<1, 2>())
      .def_rw("options", &Solver::options)
      .def("reset", [](Solver& s) {
        s.data.q.setZero();
        s.data.warm = false;
      })
      // x: (N, 5, delta) task coordinates and derivatives; returns a dict of arrays, stops at the
      // first failing sample (failed_index >= 0, message says why). threads > 1 splits the samples
      // into contiguous chunks, one per thread, each started from the warm state the
      // single-threaded run has there (track_limb_positions over the samples before it), so the
      // results are bitwise identical to threads = 1.
      .def("solve_task_batch", [](Solver& s, InArray x, int threads) {
        const long D = s.model.task_dof;
        require_shape(x, "x", {-1, 5, D});
        if (threads < 1) throw nb::value_error("threads: expected a positive number of threads");
        const size_t N = x.shape(0);
        BatchOutput out(N, s.model);
        const size_t min_chunk = 256;  // below this a thread's start-up costs more than it saves
        const size_t T = std::max<size_t>(1, std::min<size_t>(size_t(threads), N / min_chunk));
        std::vector<size_t> begin(T + 1);
        for (size_t c = 0; c <= T; ++c) begin[c] = N * c / T;
        std::vector<std::unique_ptr<PkmData>> extra;
        for (size_t c = 1; c < T; ++c) extra.emplace_back(new PkmData(s.model));
        std::vector<long> failed(T, -1);
        std::vector<std::string> message(T);
        auto load = [&](size_t i, TaskDerivatives& xd) {
          // input row-major (5, D): order k, coordinate j -> column k, row j
          const double* src = x.data() + 5 * D * i;
          for (int k = 0; k < 5; ++k)
            for (int j = 0; j < D; ++j) xd(j, k) = src[k * D + j];
        };
        auto run_chunk = [&](size_t c, PkmData& data) {
          TaskDerivatives xd = TaskDerivatives::Zero();
          for (size_t i = begin[c]; i < begin[c + 1]; ++i) {
            load(i, xd);
            if (solve_task_sample(s.model, data, xd, s.options) != PkmStatus::ok) {
              failed[c] = long(i);
              message[c] = describe_failure(s.model, data);
              return;
            }
            out.write(i, data);
          }
        };
        {
          nb::gil_scoped_release release;
          if (T > 1) {
            // warm states at the chunk starts: the position IK over the samples before them
            TaskDerivatives xd = TaskDerivatives::Zero();
            PkmData& seed = *extra.back();
            seed.q = s.data.q;
            size_t c = 1;
            for (size_t i = 0; i < begin[T - 1] && c < T; ++i) {
              if (i == begin[c]) extra[c - 1]->q = seed.q, ++c;
              load(i, xd);
              if (track_limb_positions(s.model, seed, xd, s.options) != PkmStatus::ok) break;  // the chunk fails there too
            }
            while (c < T) extra[c - 1]->q = seed.q, ++c;
            std::vector<std::thread> pool;
            for (size_t c2 = 1; c2 < T; ++c2) pool.emplace_back(run_chunk, c2, std::ref(*extra[c2 - 1]));
            run_chunk(0, s.data);
            for (auto& t : pool) t.join();
          } else {
            run_chunk(0, s.data);
          }
        }
        // the first failure in sample order; the solver then holds the state of the chunk that
        // ended the run (its last sample, or the failing one), as the single-threaded run would
        size_t last = T - 1;
        long first = -1;
        std::string msg;
        for (size_t c = 0; c < T; ++c)
          if (failed[c] >= 0) {
            first = failed[c];
            msg = message[c];
            last = c;
            break;
          }
        if (last > 0) s.data = *extra[last - 1];
        return out.to_dict(first, msg);
      }, nb::arg("x"), nb::arg("threads") = 1)
      // poses (N, 4, 4), twists (N, 4, 6) = V_p, dV_p, d2V_p, d3V_p (platform frame)
      .def("solve_pose_batch", [](Solver& s, InArray poses, InArray twists) {
        require_shape(poses, "poses", {-1, 4, 4});
        const size_t N = poses.shape(0);
        require_shape(twists, "twists", {long(N), 4, 6});
        BatchOutput out(N, s.model);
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
      // limb body poses at the last solved sample: (L, 6, 4, 4); bodies n_l.. of a shorter limb
      // repeat its last body (the platform side)
      .def("limb_body_poses", [](const Solver& s) {
        OutArray out = new_array({size_t(s.model.L), 6, 4, 4});
        for (int l = 0; l < s.model.L; ++l) {
          const int n = s.model.limbs[l].n;
          for (int k = 0; k < 6; ++k)
            Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(out.data() + (l * 6 + k) * 16) =
                s.data.limb[l].C[std::min(k, n - 1)].matrix();
        }
        return out;
      })
      .def("limb_wrenches", [](const Solver& s) {
        // Q, dQ, d2Q of every limb at the last sample: (3, L, 6), rows >= n_l zero
        const size_t L = size_t(s.model.L);
        OutArray out = new_array({3, L, 6});
        for (int l = 0; l < s.model.L; ++l) {
          const int n = s.model.limbs[l].n;
          Eigen::Map<Eigen::VectorXd>(out.data() + l * 6, n) = s.data.limb[l].Q;
          Eigen::Map<Eigen::VectorXd>(out.data() + 6 * L + l * 6, n) = s.data.limb[l].dQ;
          Eigen::Map<Eigen::VectorXd>(out.data() + 12 * L + l * 6, n) = s.data.limb[l].d2Q;
        }
        return out;
      })
      // A, dA, d2A (6 x n_a, platform-twist space) at the last sample
      .def("actuator_matrix", [](const Solver& s) {
        return nb::make_tuple(Eigen::MatrixXd(s.data.A), Eigen::MatrixXd(s.data.dA), Eigen::MatrixXd(s.data.d2A));
      })
      // J_IK^T, dJ_IK^T, d2J_IK^T (delta x n_a) and b, db, d2b (delta) of the task-space equations
      // J_IK^T u = b at the last sample (all models but the twist-space hexapod)
      .def("task_equations", [](const Solver& s) {
        const PkmData& d = s.data;
        return nb::make_tuple(Eigen::MatrixXd(d.JIK_T), Eigen::MatrixXd(d.dJIK_T), Eigen::MatrixXd(d.d2JIK_T),
                              Eigen::VectorXd(d.b_task), Eigen::VectorXd(d.db_task), Eigen::VectorXd(d.d2b_task));
      })
      // task screws H, dH, d2H (6 x delta) at the last sample (all models but the twist-space hexapod)
      .def("task_screws", [](const Solver& s) {
        const PkmData& d = s.data;
        return nb::make_tuple(Eigen::MatrixXd(d.H), Eigen::MatrixXd(d.dH), Eigen::MatrixXd(d.d2H));
      });

  // The C++ model file reader (seapkm/io/model_yaml.hpp): a dict with the built PkmModel ("model")
  // and the fields it does not keep; a broken file raises ValueError with the reader's message.
  // Used by the tests that compare it with the Python loader (tests/python/test_model_yaml_cpp.py).
  auto file_dict = [](ModelFile&& f) {
    nb::dict d;
    d["name"] = f.name;
    d["task"] = f.task;
    d["stroke"] = f.stroke;
    d["force_limit"] = f.force_limit;
    d["model"] = nb::cast(std::move(f.model));
    return d;
  };
  m.def("read_model_yaml", [file_dict](const std::string& path) { return file_dict(read_model_yaml(path)); },
        nb::arg("path"));
  m.def("parse_model_yaml", [file_dict](const std::string& text) { return file_dict(parse_model_yaml(text)); },
        nb::arg("text"));
}
