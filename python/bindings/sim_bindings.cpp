// The fixed-step RK4 simulator of the SEA-driven PKM (cpp/include/seapkm/algorithm/sea_simulator.hpp)
// with its built-in controllers, or a Python callable as the controller.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include "common.hpp"
#include "seapkm/algorithm/sea_simulator.hpp"

namespace nb = nanobind;
using namespace seapkm;
using seapkm_py::InArray;
using seapkm_py::new_array;
using seapkm_py::OutArray;

namespace {

std::string failure_text(const PkmModel& model, const PkmData& d) {
  std::string s;
  if (d.failed_limb >= 0 && d.failed_limb < model.L) s += "limb " + model.limb_names[d.failed_limb] + ": ";
  s += to_string(d.status);
  if (d.failed_value != 0.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " (value %.6g)", d.failed_value);
    s += buf;
  }
  return s;
}

// A Python callable f(t, x, dx, qm, dqm, z) -> (tau, dz) as the controller (holds the GIL per call).
class PythonController final : public SeaController {
 public:
  PythonController(nb::object f, int n_a, int n_state) : f_(std::move(f)), n_a_(n_a), nz_(n_state) {}
  int n_state() const noexcept override { return nz_; }
  PkmStatus output(double t, const TaskVector& x, const TaskVector& dx, const ActuatorVector& qm,
                   const ActuatorVector& dqm, const ControllerState& z, ActuatorVector& tau,
                   ControllerState& dz) noexcept override {
    nb::gil_scoped_acquire gil;
    try {
      nb::object r = f_(t, Eigen::VectorXd(x), Eigen::VectorXd(dx), Eigen::VectorXd(qm), Eigen::VectorXd(dqm),
                        Eigen::VectorXd(z));
      nb::tuple tup = nb::cast<nb::tuple>(r);
      const Eigen::VectorXd ta = nb::cast<Eigen::VectorXd>(tup[0]);
      if (ta.size() != n_a_) throw std::runtime_error("controller: tau must have n_a entries");
      tau = ta;
      if (nz_) {
        const Eigen::VectorXd dzv = nb::cast<Eigen::VectorXd>(tup[1]);
        if (dzv.size() != nz_) throw std::runtime_error("controller: dz must have n_state entries");
        dz = dzv;
      }
      return PkmStatus::ok;
    } catch (nb::python_error& e) {
      error = e.what();
    } catch (std::exception& e) {
      error = e.what();
    }
    return PkmStatus::non_finite_output;
  }
  std::string error;

 private:
  nb::object f_;
  int n_a_, nz_;
};

struct Simulator {
  const PkmModel& plant;
  const PkmModel& model;
  ReferenceTable reference;
  std::unique_ptr<SeaController> controller;
  std::unique_ptr<SeaSimulator> sim;
  PythonController* python = nullptr;

  Simulator(const PkmModel& plant_, const PkmModel& model_) : plant(plant_), model(model_) {}
};

ReferenceTable make_table(const PkmModel& model, double t0, double dt, InArray ref) {
  const long D = model.task_dof;
  if (ref.ndim() != 3 || ref.shape(1) != 5 || long(ref.shape(2)) != D || ref.shape(0) < 1)
    throw nb::value_error(("reference: expected shape (N, 5, " + std::to_string(D) + ")").c_str());
  if (!(dt > 0.0)) throw nb::value_error("reference: dt must be > 0");
  std::vector<TaskDerivatives> rows(ref.shape(0), TaskDerivatives::Zero());
  for (size_t i = 0; i < ref.shape(0); ++i) {
    const double* src = ref.data() + 5 * D * i;
    for (int k = 0; k < 5; ++k)
      for (int j = 0; j < D; ++j) rows[i](j, k) = src[k * D + j];
  }
  return ReferenceTable(t0, dt, std::move(rows));
}

ActuatorVector actuator_vector(const Eigen::VectorXd& v, int n, const char* name) {
  if (v.size() == 0) return ActuatorVector::Zero(n);
  if (v.size() != n) throw nb::value_error((std::string(name) + ": expected n_a values").c_str());
  return v;
}

}  // namespace

void bind_sim(nb::module_& m) {
  nb::class_<Simulator>(m, "SeaSimulator")
      .def(
          "__init__",
          [](Simulator* self, const PkmModel& plant, const PkmModel& model, const std::string& controller,
             double ref_t0, double ref_dt, InArray ref, double step, int substeps, bool hold,
             const PkmOptions& options, const std::string& route, double stop_position, double stop_rotation,
             double pole, bool integral, const std::vector<double>& gains, double internal_pole,
             const Eigen::VectorXd& kp, const Eigen::VectorXd& kd, nb::object callback, int callback_states) {
            if (plant.task_dof != model.task_dof || plant.n_actuators != model.n_actuators)
              throw nb::value_error("plant and controller models differ in task coordinates or actuators");
            new (self) Simulator(plant, model);
            self->reference = make_table(model, ref_t0, ref_dt, ref);
            TaskMassRoute r;
            if (route == "composite")
              r = TaskMassRoute::composite;
            else if (route == "differences")
              r = TaskMassRoute::differences;
            else
              throw nb::value_error("route: expected 'composite' or 'differences'");
            const ReferenceTable& tab = self->reference;
            using Kind = ReferenceController::Kind;
            if (controller == "zero") {
              self->controller = std::make_unique<ZeroController>(model);
            } else if (controller == "sea-feedforward") {
              self->controller = std::make_unique<ReferenceController>(model, tab, Kind::sea_feedforward, options);
            } else if (controller == "rigid-feedforward") {
              self->controller = std::make_unique<ReferenceController>(model, tab, Kind::rigid_feedforward, options);
            } else if (controller == "pd") {
              self->controller = std::make_unique<ReferenceController>(
                  model, tab, Kind::pd, options, actuator_vector(kp, model.n_actuators, "kp"),
                  actuator_vector(kd, model.n_actuators, "kd"));
            } else if (controller == "flatness") {
              try {
                self->controller =
                    std::make_unique<FlatnessController>(model, tab, pole, integral, gains, internal_pole, options, r);
              } catch (std::invalid_argument& e) {
                throw nb::value_error(e.what());
              }
            } else if (controller == "python") {
              if (callback.is_none()) throw nb::value_error("controller 'python' needs a callback");
              auto p = std::make_unique<PythonController>(callback, model.n_actuators, callback_states);
              self->python = p.get();
              self->controller = std::move(p);
            } else {
              throw nb::value_error(("unknown controller '" + controller +
                                     "' (zero, sea-feedforward, rigid-feedforward, pd, flatness, python)")
                                        .c_str());
            }
            SimulatorOptions o;
            o.step = step;
            o.substeps = substeps;
            o.hold = hold;
            o.solver = options;
            o.route = r;
            o.stop_position = stop_position;
            o.stop_rotation = stop_rotation;
            try {
              self->sim = std::make_unique<SeaSimulator>(plant, *self->controller, o, &self->reference);
            } catch (std::invalid_argument& e) {
              throw nb::value_error(e.what());
            }
          },
          nb::arg("plant"), nb::arg("model"), nb::arg("controller"), nb::arg("ref_t0"), nb::arg("ref_dt"),
          nb::arg("reference"), nb::arg("step") = 1e-3, nb::arg("substeps") = 1, nb::arg("hold") = false,
          nb::arg("options") = PkmOptions(), nb::arg("route") = "composite",
          nb::arg("stop_position") = INFINITY, nb::arg("stop_rotation") = INFINITY, nb::arg("pole") = 30.0,
          nb::arg("integral") = true, nb::arg("gains") = std::vector<double>(), nb::arg("internal_pole") = -1.0,
          nb::arg("kp") = Eigen::VectorXd(), nb::arg("kd") = Eigen::VectorXd(), nb::arg("callback") = nb::none(),
          nb::arg("callback_states") = 0, nb::keep_alive<1, 2>(), nb::keep_alive<1, 3>())
      .def_prop_ro("n_state", [](const Simulator& s) { return s.sim->n_state(); })
      .def_prop_ro("n_controller_state", [](const Simulator& s) { return s.controller->n_state(); })
      .def_prop_ro("reference_max_offset", [](const Simulator& s) { return s.reference.max_offset; })
      // dy/dt of the plant state (2 delta + 2 n_a) under the motor forces tau (n_a)
      .def("plant_derivative",
           [](Simulator& s, const Eigen::VectorXd& y, const Eigen::VectorXd& tau) {
             const int np = s.sim->n_plant_state();
             if (y.size() < np || tau.size() != s.plant.n_actuators)
               throw nb::value_error("plant_derivative: y (2 delta + 2 n_a) and tau (n_a) expected");
             SimVector yv = y.head(np), dy = SimVector::Zero(np);
             const ActuatorVector t = tau;
             if (s.sim->plant_derivative(yv, t, dy) != PkmStatus::ok)
               throw nb::value_error(failure_text(s.plant, s.sim->plant_terms().pkm).c_str());
             return Eigen::VectorXd(dy);
           })
      // n_periods control periods from (t0, y0): dict of t (R,), y (R, n_state), tau (R, n_a) at
      // every record_every-th period (and the end), status, message, lost / lost_at, seconds (wall),
      // cpu_seconds (thread CPU time)
      .def("run", [](Simulator& s, double t0, const Eigen::VectorXd& y0, long n_periods, long record_every) {
        const int ns = s.sim->n_state(), na = s.plant.n_actuators;
        if (y0.size() != ns) throw nb::value_error(("y0: expected " + std::to_string(ns) + " numbers").c_str());
        if (n_periods < 0 || record_every < 1) throw nb::value_error("n_periods >= 0 and record_every >= 1 expected");
        const size_t rows = size_t(n_periods / record_every + 1);
        OutArray t = new_array({rows}), y = new_array({rows, size_t(ns)}), tau = new_array({rows, size_t(na)});
        SimVector yv = y0;
        SimulationResult res;
        double seconds, cpu_seconds;
        {
          std::unique_ptr<nb::gil_scoped_release> release;
          if (!s.python) release = std::make_unique<nb::gil_scoped_release>();
          timespec c0{}, c1{};
          clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
          const auto start = std::chrono::steady_clock::now();
          res = s.sim->run(t0, yv, n_periods, record_every, t.data(), y.data(), tau.data());
          seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
          cpu_seconds = double(c1.tv_sec - c0.tv_sec) + 1e-9 * double(c1.tv_nsec - c0.tv_nsec);
        }
        nb::dict out;
        out["t"] = t;
        out["y"] = y;
        out["tau"] = tau;
        out["records"] = res.records;
        out["ok"] = res.status == PkmStatus::ok;
        out["status"] = std::string(to_string(res.status));
        std::string message;
        if (res.status != PkmStatus::ok) {
          if (s.python && res.failed_in_controller && !s.python->error.empty())
            message = "controller: " + s.python->error;
          else
            message = (res.failed_in_controller ? "controller: " : "plant: ") +
                      failure_text(res.failed_in_controller ? s.model : s.plant, s.sim->failure_data());
          if (!res.failed_in_controller) {
            // the task coordinates of the failing stage
            std::string xs = " at task coordinates [";
            char buf[32];
            for (int j = 0; j < s.plant.task_dof; ++j) {
              std::snprintf(buf, sizeof buf, "%s%.9g", j ? ", " : "", s.sim->plant_terms().X(j, 0));
              xs += buf;
            }
            message += xs + "]";
          }
        }
        out["message"] = message;
        out["failed_time"] = res.failed_time;
        out["lost"] = res.lost;
        out["lost_at"] = res.lost_at;
        out["steps"] = res.steps;
        out["plant_evaluations"] = res.plant_evaluations;
        out["controller_evaluations"] = res.controller_evaluations;
        out["seconds"] = seconds;          // wall time of the run
        out["cpu_seconds"] = cpu_seconds;  // the calling thread's CPU time
        out["final_state"] = Eigen::VectorXd(yv);
        return out;
      });

  m.def("flatness_gains", [](double pole, int order) {
    std::vector<double> g(order);
    pole_placement_gains(pole, order, g.data());
    return g;
  });
}
