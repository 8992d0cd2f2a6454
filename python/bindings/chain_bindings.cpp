// Serial chains: model construction and batch algorithms over a leading time axis.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "common.hpp"
#include "seapkm/algorithm/inverse_dynamics_dt.hpp"
#include "seapkm/algorithm/jacobian_derivatives.hpp"

namespace nb = nanobind;
using namespace seapkm;
using seapkm_py::InArray;
using seapkm_py::require_shape;
using seapkm_py::new_array;
using seapkm_py::OutArray;

namespace {

using RowMap = Eigen::Map<const Eigen::VectorXd>;

// row i of an (N, n) array as an n-vector
RowMap row(const InArray& a, size_t i, int n) { return RowMap(a.data() + i * n, n); }

void write_pose(double* out, const Pose& C) {
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> T(out);
  T = C.matrix();
}

void write6(double* out, const Vector6& v) {
  Eigen::Map<Vector6> m(out);
  m = v;
}

}  // namespace

void bind_chain(nb::module_& m) {
  nb::enum_<JointType>(m, "JointType").value("revolute", JointType::revolute).value("prismatic", JointType::prismatic);

  nb::class_<JointSpec>(m, "JointSpec")
      .def(nb::init<>())
      .def_rw("type", &JointSpec::type)
      .def_rw("axis", &JointSpec::axis)
      .def_rw("point", &JointSpec::point)
      .def_rw("lower", &JointSpec::lower)
      .def_rw("upper", &JointSpec::upper);

  nb::class_<BodySpec>(m, "BodySpec")
      .def(nb::init<>())
      .def_rw("mass", &BodySpec::mass)
      .def_rw("com", &BodySpec::com)
      .def_rw("inertia", &BodySpec::inertia);

  nb::class_<ChainModel>(m, "ChainModel")
      .def(
          "__init__",
          [](ChainModel* self, const std::vector<JointSpec>& joints, const std::vector<BodySpec>& bodies,
             const Vector3& gravity, std::optional<Matrix4> tip) {
            std::optional<Pose> tip_pose;
            if (tip) tip_pose = Pose(tip->topLeftCorner<3, 3>(), tip->topRightCorner<3, 1>());
            new (self) ChainModel(joints, bodies, gravity, tip_pose);
          },
          nb::arg("joints"), nb::arg("bodies"), nb::arg("gravity"), nb::arg("tip") = nb::none())
      .def_ro("n", &ChainModel::n)
      .def_ro("gravity", &ChainModel::gravity)
      .def_prop_ro("Y", [](const ChainModel& c) {
        Eigen::MatrixXd Y(c.n, 6);
        for (int k = 0; k < c.n; ++k) Y.row(k) = c.Y[k].transpose();
        return Y;
      })
      .def_prop_ro(
          "body_frames_home",
          [](const ChainModel& c) {
            OutArray out = new_array({size_t(c.n), 4, 4});
            for (int k = 0; k < c.n; ++k) write_pose(out.data() + 16 * k, c.A[k]);
            return out;
          },
          nb::rv_policy::move)
      .def_prop_ro(
          "spatial_inertias",
          [](const ChainModel& c) {
            OutArray out = new_array({size_t(c.n), 6, 6});
            for (int k = 0; k < c.n; ++k)
              Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(out.data() + 36 * k) = c.M[k].matrix();
            return out;
          },
          nb::rv_policy::move);

  // q: (N, n) -> poses (N, n, 4, 4) of every body
  m.def("_chain_forward_kinematics", [](const ChainModel& model, InArray q) {
    require_shape(q, "q", {-1, model.n});
    const size_t N = q.shape(0);
    const int n = model.n;
    ChainData data(model);
    OutArray out = new_array({N, size_t(n), 4, 4});
    for (size_t i = 0; i < N; ++i) {
      forward_kinematics(model, data, row(q, i, n));
      for (int k = 0; k < n; ++k) write_pose(out.data() + (i * n + k) * 16, data.C[k]);
    }
    return out;
  });

  // (N, n) x 5 -> V, dV, d2V, d3V each (N, n, 6)
  m.def("_chain_twist_derivatives", [](const ChainModel& model, InArray q, InArray dq, InArray d2q, InArray d3q,
                                       InArray d4q, bool include_gravity) {
    require_shape(q, "q", {-1, model.n});
    const size_t N = q.shape(0);
    for (const auto& [a, name] : {std::pair{&dq, "dq"}, {&d2q, "d2q"}, {&d3q, "d3q"}, {&d4q, "d4q"}})
      require_shape(*a, name, {long(N), model.n});
    const int n = model.n;
    ChainData data(model);
    OutArray V = new_array({N, size_t(n), 6}), dV = new_array({N, size_t(n), 6}),
             d2V = new_array({N, size_t(n), 6}), d3V = new_array({N, size_t(n), 6});
    for (size_t i = 0; i < N; ++i) {
      forward_kinematics(model, data, row(q, i, n));
      twist_derivatives(model, data, row(dq, i, n), row(d2q, i, n), row(d3q, i, n), row(d4q, i, n), 3,
                        include_gravity);
      for (int k = 0; k < n; ++k) {
        const size_t o = (i * n + k) * 6;
        write6(V.data() + o, data.V[k]);
        write6(dV.data() + o, data.dV[k]);
        write6(d2V.data() + o, data.d2V[k]);
        write6(d3V.data() + o, data.d3V[k]);
      }
    }
    return nb::make_tuple(V, dV, d2V, d3V);
  });

  // (N, n) x 4 -> J, dJ, d2J, d3J each (N, 6, n), terminal frame
  m.def("_chain_jacobian_derivatives", [](const ChainModel& model, InArray q, InArray dq, InArray d2q, InArray d3q) {
    require_shape(q, "q", {-1, model.n});
    const size_t N = q.shape(0);
    for (const auto& [a, name] : {std::pair{&dq, "dq"}, {&d2q, "d2q"}, {&d3q, "d3q"}})
      require_shape(*a, name, {long(N), model.n});
    const int n = model.n;
    ChainData data(model);
    OutArray J = new_array({N, 6, size_t(n)}), dJ = new_array({N, 6, size_t(n)}),
             d2J = new_array({N, 6, size_t(n)}), d3J = new_array({N, 6, size_t(n)});
    using RowMat = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>;
    for (size_t i = 0; i < N; ++i) {
      forward_kinematics(model, data, row(q, i, n));
      terminal_jacobian(model, data);
      jacobian_derivatives(model, data, row(dq, i, n), row(d2q, i, n), row(d3q, i, n), 3);
      Eigen::Map<RowMat>(J.data() + i * 6 * n, 6, n) = data.J;
      Eigen::Map<RowMat>(dJ.data() + i * 6 * n, 6, n) = data.dJ;
      Eigen::Map<RowMat>(d2J.data() + i * 6 * n, 6, n) = data.d2J;
      Eigen::Map<RowMat>(d3J.data() + i * 6 * n, 6, n) = data.d3J;
    }
    return nb::make_tuple(J, dJ, d2J, d3J);
  });

  // (N, n) x 5, tip wrench (N, 3, 6) or None -> Q, dQ, d2Q each (N, n)
  m.def(
      "_chain_inverse_dynamics_dt",
      [](const ChainModel& model, InArray q, InArray dq, InArray d2q, InArray d3q, InArray d4q,
         std::optional<InArray> tip) {
        require_shape(q, "q", {-1, model.n});
        const size_t N = q.shape(0);
        for (const auto& [a, name] : {std::pair{&dq, "dq"}, {&d2q, "d2q"}, {&d3q, "d3q"}, {&d4q, "d4q"}})
          require_shape(*a, name, {long(N), model.n});
        if (tip) require_shape(*tip, "tip", {long(N), 3, 6});
        const int n = model.n;
        ChainData data(model);
        OutArray Q = new_array({N, size_t(n)}), dQ = new_array({N, size_t(n)}), d2Q = new_array({N, size_t(n)});
        TipWrench w;
        for (size_t i = 0; i < N; ++i) {
          if (tip) {
            const double* t = tip->data() + i * 18;
            w.W = Eigen::Map<const Vector6>(t);
            w.dW = Eigen::Map<const Vector6>(t + 6);
            w.d2W = Eigen::Map<const Vector6>(t + 12);
          }
          inverse_dynamics_dt(model, data, row(q, i, n), row(dq, i, n), row(d2q, i, n), row(d3q, i, n),
                              row(d4q, i, n), w);
          Eigen::Map<Eigen::VectorXd>(Q.data() + i * n, n) = data.Q;
          Eigen::Map<Eigen::VectorXd>(dQ.data() + i * n, n) = data.dQ;
          Eigen::Map<Eigen::VectorXd>(d2Q.data() + i * n, n) = data.d2Q;
        }
        return nb::make_tuple(Q, dQ, d2Q);
      },
      nb::arg("model"), nb::arg("q"), nb::arg("dq"), nb::arg("d2q"), nb::arg("d3q"), nb::arg("d4q"),
      nb::arg("tip") = nb::none());
}
