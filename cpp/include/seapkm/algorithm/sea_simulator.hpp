// Closed-loop simulation of the SEA-driven PKM by a fixed-step RK4 (docs/simulation.md, "C++
// integrator"). State y = (x, dx, q_m, dq_m, z): the delta task coordinates and rates, the n_a motor
// coordinates and velocities, and the controller's own states z (integral action):
//
//   u = K (q_m - theta_a(x))                          (all n_a springs)
//   M_t(x) d2x + c_t(x, dx) + g_t(x) = J_IK(x)^T u     (task_forward_dynamics.hpp)
//   M_m d2q_m + D_m dq_m + u = tau                    (motors)
//   tau, dz/dt = controller(t, x, dx, q_m, dq_m, z)
//
// One step() is one control period T, integrated by `substeps` RK4 steps of T / substeps. The
// controller is evaluated either at every RK4 stage (the continuous-time law, as the adaptive
// Python reference does) or once per control period with tau held and z advanced by T dz
// (zero-order hold, as a digital controller on hardware). Built once (allocating); step(), run()
// and every controller's output() are noexcept and allocation free.
#pragma once

#include <limits>
#include <vector>

#include "seapkm/algorithm/task_forward_dynamics.hpp"

namespace seapkm {

inline constexpr int kMaxControllerStates = 16;
inline constexpr int kMaxSimState = 2 * 6 + 2 * kMaxActuators + kMaxControllerStates;

using ControllerState = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxControllerStates, 1>;
using SimVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSimState, 1>;

// The reference motion: task coordinates and four derivatives (TaskDerivatives rows 0..delta-1)
// sampled at t0 + i dt, i = 0..N-1 (from analytic trajectory derivatives). at(t) returns the
// nearest sample: the simulator queries only its stage times, so dt = (step / substeps) / 2 (or a
// divisor of it) makes every query exact.
class ReferenceTable {
 public:
  ReferenceTable() = default;
  ReferenceTable(double t0, double dt, std::vector<TaskDerivatives> rows);
  const TaskDerivatives& at(double t) const noexcept;
  double t0() const noexcept { return t0_; }
  double dt() const noexcept { return dt_; }
  long size() const noexcept { return static_cast<long>(rows_.size()); }
  // largest |t - t_i| of a query so far relative to dt (0 when every query hit a sample)
  mutable double max_offset = 0.0;

 private:
  double t0_ = 0.0, dt_ = 1.0;
  std::vector<TaskDerivatives> rows_;
};

// A motor-force law. output() gets the measured plant state and the controller's own state z
// (n_state()), writes tau (n_a) and dz/dt (n_state()); noexcept, allocation free. A status other
// than ok stops the simulation (the controller's inverse dynamics failed).
class SeaController {
 public:
  virtual ~SeaController() = default;
  virtual int n_state() const noexcept { return 0; }
  virtual PkmStatus output(double t, const TaskVector& x, const TaskVector& dx, const ActuatorVector& qm,
                           const ActuatorVector& dqm, const ControllerState& z, ActuatorVector& tau,
                           ControllerState& dz) noexcept = 0;
  // the PkmData of the failing inverse-dynamics call (for its diagnostics), or nullptr
  virtual const PkmData* failure_data() const noexcept { return nullptr; }
  // The simulator offers its plant's task-dynamics terms (evaluated before the controller at the
  // same state, every RK4 stage): a controller on the same model may reuse them instead of
  // evaluating its own (it must check that they are of its x, dx).
  virtual void share_plant_terms(const PkmModel& /*plant*/, const TaskDynamicsData& /*terms*/,
                                 TaskMassRoute /*route*/) noexcept {}
};

// tau = 0 (the passive system).
class ZeroController final : public SeaController {
 public:
  explicit ZeroController(const PkmModel& model) : n_a_(model.n_actuators) {}
  PkmStatus output(double, const TaskVector&, const TaskVector&, const ActuatorVector&, const ActuatorVector&,
                   const ControllerState&, ActuatorVector& tau, ControllerState&) noexcept override {
    tau.setZero(n_a_);
    return PkmStatus::ok;
  }

 private:
  int n_a_;
};

// Laws along the reference of a nominal model:
//   sea:   tau = M_m (d2theta + K^-1 d2u) + D_m dq_m,ref + u     (the SEA feed-forward, open loop)
//   rigid: tau = u + M_m d2theta + D_m dtheta                     (springs ignored)
//   pd:    tau = tau_sea + kp (q_m,ref - q_m) + kd (dq_m,ref - dq_m), per motor
class ReferenceController final : public SeaController {
 public:
  enum class Kind { sea_feedforward, rigid_feedforward, pd };
  ReferenceController(const PkmModel& model, const ReferenceTable& reference, Kind kind,
                      const PkmOptions& options = PkmOptions(), const ActuatorVector& kp = ActuatorVector(),
                      const ActuatorVector& kd = ActuatorVector());
  PkmStatus output(double t, const TaskVector& x, const TaskVector& dx, const ActuatorVector& qm,
                   const ActuatorVector& dqm, const ControllerState& z, ActuatorVector& tau,
                   ControllerState& dz) noexcept override;
  const PkmData* failure_data() const noexcept override { return &data_; }

 private:
  const PkmModel& model_;
  const ReferenceTable& reference_;
  Kind kind_;
  PkmOptions options_;
  ActuatorVector kp_, kd_;
  PkmData data_;
  double cached_t_ = std::numeric_limits<double>::quiet_NaN();
};

// Flatness-based tracking (docs/simulation.md, "Flatness law"): x^(2), x^(3) reconstructed from
// the measured state with the nominal model, nu = x_d^(4) + sum_j K_j (x_d^(j) - x^(j)) [+ K_I z],
// tau = M_m (d2theta + K^-1 d2u_c(nu)) + D_m dq_m + u; redundant models with the internal-force
// regulation of the Python law. Gains: (s + pole)^5 with integral, (s + pole)^4 without, unless
// given (gains: K_I, K_0..K_3 with integral, else K_0..K_3).
class FlatnessController final : public SeaController {
 public:
  FlatnessController(const PkmModel& model, const ReferenceTable& reference, double pole = 30.0,
                     bool integral = true, const std::vector<double>& gains = {}, double internal_pole = -1.0,
                     const PkmOptions& options = PkmOptions(), TaskMassRoute route = TaskMassRoute::composite);
  int n_state() const noexcept override { return integral_ ? model_.task_dof : 0; }
  PkmStatus output(double t, const TaskVector& x, const TaskVector& dx, const ActuatorVector& qm,
                   const ActuatorVector& dqm, const ControllerState& z, ActuatorVector& tau,
                   ControllerState& dz) noexcept override;
  const PkmData* failure_data() const noexcept override { return &dyn_.pkm; }
  void share_plant_terms(const PkmModel& plant, const TaskDynamicsData& terms, TaskMassRoute route) noexcept override {
    shared_ = (&plant == &model_ && route == route_) ? &terms : nullptr;
  }
  double gain(int j) const noexcept { return k_[j]; }  // K_0..K_3
  double integral_gain() const noexcept { return k_int_; }

 private:
  const PkmModel& model_;
  const ReferenceTable& reference_;
  bool integral_;
  double k_[4] = {0, 0, 0, 0};
  double k_int_ = 0.0;
  double k_internal_[2] = {0, 0};  // k_0, k_1 of (s + internal_pole)^2
  PkmOptions options_;
  TaskMassRoute route_;
  TaskDynamicsData dyn_;
  const TaskDynamicsData* shared_ = nullptr;
};

// Gains of e^(n) + K_{n-1} e^(n-1) + ... + K_0 e = 0 with all n poles at -pole: K_j = C(n, j) pole^(n-j).
void pole_placement_gains(double pole, int order, double* gains) noexcept;

struct SimulatorOptions {
  double step = 1e-3;   // control period T (s)
  int substeps = 1;     // RK4 steps per control period
  bool hold = false;    // true: controller once per period (zero-order hold); false: at every RK4 stage
  PkmOptions solver;    // the plant's inverse dynamics (joint-limit checks are usually off)
  TaskMassRoute route = TaskMassRoute::composite;
  // tracking lost: stop when |r - r_d| > stop_position (m) or angle(R_d^T R) > stop_rotation (rad),
  // checked at every control tick against the reference (if one is given)
  double stop_position = std::numeric_limits<double>::infinity();
  double stop_rotation = std::numeric_limits<double>::infinity();
};

// Outcome of run(): ok, lost (tracking lost, lost_at), or the failing inverse dynamics' status.
struct SimulationResult {
  PkmStatus status = PkmStatus::ok;
  bool lost = false;
  double lost_at = 0.0;       // s
  double failed_time = 0.0;   // s, of a failure
  bool failed_in_controller = false;
  long steps = 0;             // control periods integrated
  long records = 0;           // rows written
  long plant_evaluations = 0;
  long controller_evaluations = 0;
};

class SeaSimulator {
 public:
  // plant: the simulated mechanism (may differ from the controller's model: mass error);
  // reference: for the tracking-lost check (optional). The model, controller and reference must
  // outlive the simulator.
  SeaSimulator(const PkmModel& plant, SeaController& controller, const SimulatorOptions& options,
               const ReferenceTable* reference = nullptr);

  int n_plant_state() const noexcept { return 2 * delta_ + 2 * n_a_; }
  int n_state() const noexcept { return n_plant_state() + nz_; }

  // dy/dt of the plant part (2 delta + 2 n_a) under the motor forces tau.
  PkmStatus plant_derivative(const SimVector& y, const ActuatorVector& tau, SimVector& dy) noexcept;

  // One control period from (t, y): t += T, y advanced. On a failure t, y are left at the start of
  // the period and result() says where.
  PkmStatus step(double& t, SimVector& y) noexcept;

  // n_periods control periods from (t0, y); row i of the record (every `record_every` periods,
  // starting with the initial state, ending with the final one) gets t, y (n_state) and the motor
  // forces applied at that instant (n_a): t_out [rows], y_out [rows x n_state], tau_out
  // [rows x n_a], row-major, rows = n_periods / record_every + 1 (+1 if not divisible).
  // Stops early on a failure or lost tracking (rows so far written, result().records).
  const SimulationResult& run(double t0, SimVector& y, long n_periods, long record_every, double* t_out,
                              double* y_out, double* tau_out) noexcept;

  const SimulationResult& result() const noexcept { return result_; }
  const TaskDynamicsData& plant_terms() const noexcept { return dyn_; }
  const ActuatorVector& applied_tau() const noexcept { return tau_; }
  // the PkmData of the last failure (plant or controller)
  const PkmData& failure_data() const noexcept;
  // position and orientation errors of task coordinates x against the reference at t
  void tracking_errors(double t, const TaskVector& x, double& position, double& rotation) noexcept;

 private:
  PkmStatus evaluate(double t, const SimVector& y, SimVector& dy, bool call_controller) noexcept;
  PkmStatus plant_terms_at(const SimVector& y) noexcept;
  void plant_rates(const SimVector& y, const ActuatorVector& tau, SimVector& dy) noexcept;
  PkmStatus rk4(double t, double h, SimVector& y, bool call_controller) noexcept;

  const PkmModel& plant_;
  SeaController& controller_;
  SimulatorOptions options_;
  const ReferenceTable* reference_;
  int delta_, n_a_, nz_;
  TaskDynamicsData dyn_;
  PkmData pose_data_;  // the reference pose (tracking check)
  SimulationResult result_;
  // scratch
  TaskVector x_, dx_, d2x_;
  ActuatorVector qm_, dqm_, u_, tau_, tau_first_;
  ControllerState z_, dz_, dz_hold_;
  SimVector k1_, k2_, k3_, k4_, ytmp_, ywork_, ystart_;
  bool first_stage_ = false;
};

}  // namespace seapkm
