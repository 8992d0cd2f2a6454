#include "seapkm/algorithm/sea_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "seapkm/algorithm/platform_motion.hpp"

namespace seapkm {

// -- reference ---------------------------------------------------------------------------------

ReferenceTable::ReferenceTable(double t0, double dt, std::vector<TaskDerivatives> rows)
    : t0_(t0), dt_(dt), rows_(std::move(rows)) {}

const TaskDerivatives& ReferenceTable::at(double t) const noexcept {
  const double s = (t - t0_) / dt_;
  long i = std::lround(s);
  const long n = static_cast<long>(rows_.size());
  i = std::min(std::max(i, 0L), n - 1);
  const double off = std::abs(s - static_cast<double>(i));
  if (off > max_offset) max_offset = off;
  return rows_[static_cast<size_t>(i)];
}

void pole_placement_gains(double pole, int order, double* gains) noexcept {
  for (int j = 0; j < order; ++j) {
    double binom = 1.0;  // C(order, j)
    for (int i = 1; i <= j; ++i) binom = binom * (order - j + i) / i;
    gains[j] = binom * std::pow(pole, order - j);
  }
}

// -- reference laws ----------------------------------------------------------------------------

ReferenceController::ReferenceController(const PkmModel& model, const ReferenceTable& reference, Kind kind,
                                         const PkmOptions& options, const ActuatorVector& kp,
                                         const ActuatorVector& kd)
    : model_(model), reference_(reference), kind_(kind), options_(options), kp_(kp), kd_(kd), data_(model) {
  const int n = model.n_actuators;
  if (kp_.size() != n) kp_ = ActuatorVector::Zero(n);
  if (kd_.size() != n) kd_ = ActuatorVector::Zero(n);
}

PkmStatus ReferenceController::output(double t, const TaskVector&, const TaskVector&, const ActuatorVector& qm,
                                      const ActuatorVector& dqm, const ControllerState&, ActuatorVector& tau,
                                      ControllerState&) noexcept {
  if (!(t == cached_t_)) {
    const PkmStatus s = solve_task_sample(model_, data_, reference_.at(t), options_);
    if (s != PkmStatus::ok) {
      cached_t_ = std::numeric_limits<double>::quiet_NaN();
      return s;
    }
    cached_t_ = t;
  }
  switch (kind_) {
    case Kind::sea_feedforward:
      tau = data_.tau;
      break;
    case Kind::rigid_feedforward:
      tau = data_.u + model_.motor_inertia.cwiseProduct(data_.d2theta) +
            model_.motor_damping.cwiseProduct(data_.dtheta);
      break;
    case Kind::pd:
      tau = data_.tau + kp_.cwiseProduct(data_.qm - qm) + kd_.cwiseProduct(data_.dqm - dqm);
      break;
  }
  return PkmStatus::ok;
}

// -- flatness ------------------------------------------------------------------------------------

FlatnessController::FlatnessController(const PkmModel& model, const ReferenceTable& reference, double pole,
                                       bool integral, const std::vector<double>& gains, double internal_pole,
                                       const PkmOptions& options, TaskMassRoute route)
    : model_(model), reference_(reference), integral_(integral), options_(options), route_(route), dyn_(model) {
  const int order = integral ? 5 : 4;
  double g[5] = {0, 0, 0, 0, 0};
  if (gains.empty()) {
    pole_placement_gains(pole, order, g);
  } else {
    if (static_cast<int>(gains.size()) != order)
      throw std::invalid_argument(integral ? "gains: expected 5 numbers (K_I, K_0..K_3)"
                                           : "gains: expected 4 numbers (K_0..K_3)");
    std::copy(gains.begin(), gains.end(), g);
  }
  if (integral) {
    k_int_ = g[0];
    for (int j = 0; j < 4; ++j) k_[j] = g[j + 1];
  } else {
    for (int j = 0; j < 4; ++j) k_[j] = g[j];
  }
  pole_placement_gains(internal_pole > 0.0 ? internal_pole : pole, 2, k_internal_);
}

PkmStatus FlatnessController::output(double t, const TaskVector& x, const TaskVector& dx, const ActuatorVector& qm,
                                     const ActuatorVector& dqm, const ControllerState& z, ActuatorVector& tau,
                                     ControllerState& dz) noexcept {
  const int nt = model_.task_dof;
  PkmStatus s = PkmStatus::ok;
  // the plant's terms when they are those of this model at this state, else our own
  const TaskDynamicsData* terms = &dyn_;
  if (shared_ && shared_->X.col(0).head(nt) == x && shared_->X.col(1).head(nt) == dx) {
    terms = shared_;
  } else {
    s = task_dynamics_terms(model_, dyn_, x, dx, options_, route_);
    if (s != PkmStatus::ok) return s;
  }
  const ActuatorVector& K = model_.stiffness;
  const ActuatorVector u = K.cwiseProduct(qm - terms->theta);
  const ActuatorVector du = K.cwiseProduct(dqm - terms->dtheta);
  TaskVector d2x, d3x;
  task_acceleration(*terms, u, d2x);
  // the jerk from du: J_IK^T du + dJ_IK^T u = db, affine in d3x through M_t; with (u*, du*) the
  // solver's forces at d3x = 0: M_t d3x = J_IK^T (du - du*) + dJ_IK^T (u - u*)
  PkmData& pd = dyn_.pkm;
  TaskDerivatives X = TaskDerivatives::Zero();
  X.col(0).head(nt) = x;
  X.col(1).head(nt) = dx;
  X.col(2).head(nt) = d2x;
  s = solve_task_sample(model_, pd, X, options_);
  if (s != PkmStatus::ok) return s;
  TaskVector r = terms->J_T * (du - pd.du);
  if (model_.redundant) r.noalias() += pd.dJIK_T * (u - pd.u);
  task_mass_solve(*terms, r, d3x);
  // nu = x_d^(4) + sum_j K_j (x_d^(j) - x^(j)) [+ K_I z]
  const TaskDerivatives& xd = reference_.at(t);
  X.col(3).head(nt) = d3x;
  TaskVector nu = xd.col(4).head(nt);
  for (int j = 0; j < 4; ++j) nu.noalias() += k_[j] * (xd.col(j).head(nt) - X.col(j).head(nt));
  if (integral_) nu.noalias() += k_int_ * z.head(nt);
  X.col(4).head(nt) = nu;
  s = solve_task_sample(model_, pd, X, options_);
  if (s != PkmStatus::ok) return s;
  ActuatorVector d2qm = pd.d2qm;
  if (model_.redundant) {
    // d2u_c = d2u* + W^-1 J_IK N^-1 r + P (-k_1 de - k_0 e), e = u - u*, de = du - du*
    const ActuatorVector e = u - pd.u, de = du - pd.du;
    const TaskActuatorMatrix& J_T = pd.JIK_T;
    TaskVector rr = -2.0 * (pd.dJIK_T * de);
    rr.noalias() -= pd.d2JIK_T * e;
    const ActuatorVector w_inv = model_.actuator_weights.cwiseInverse();
    // WJ = W^-1 J_IK (n_a x delta), N = J_IK^T W^-1 J_IK (delta x delta), padded to 6 x 6
    ActuatorTaskMatrix WJ = w_inv.asDiagonal() * J_T.transpose();
    Matrix6 N = Matrix6::Identity();
    N.topLeftCorner(nt, nt).noalias() = J_T * WJ;
    const Eigen::PartialPivLU<Matrix6> lu(N);
    ActuatorVector internal = -k_internal_[1] * de - k_internal_[0] * e;
    Vector6 a = Vector6::Zero();
    a.head(nt).noalias() = J_T * internal;
    a = lu.solve(a);
    internal.noalias() -= WJ * a.head(nt);
    Vector6 b = Vector6::Zero();
    b.head(nt) = rr;
    b = lu.solve(b);
    ActuatorVector corr = internal;
    corr.noalias() += WJ * b.head(nt);
    d2qm += corr.cwiseQuotient(K);
  }
  tau = model_.motor_inertia.cwiseProduct(d2qm) + model_.motor_damping.cwiseProduct(dqm) + u;
  if (integral_) dz.head(nt) = xd.col(0).head(nt) - x;
  return PkmStatus::ok;
}

// -- simulator -----------------------------------------------------------------------------------

SeaSimulator::SeaSimulator(const PkmModel& plant, SeaController& controller, const SimulatorOptions& options,
                           const ReferenceTable* reference)
    : plant_(plant), controller_(controller), options_(options), reference_(reference), delta_(plant.task_dof),
      n_a_(plant.n_actuators), nz_(controller.n_state()), dyn_(plant), pose_data_(plant) {
  if (!(options.step > 0.0) || options.substeps < 1)
    throw std::invalid_argument("SimulatorOptions: step must be > 0 and substeps >= 1");
  if (nz_ < 0 || nz_ > kMaxControllerStates) throw std::invalid_argument("controller: too many states");
  x_ = dx_ = d2x_ = TaskVector::Zero(delta_);
  for (ActuatorVector* v : {&qm_, &dqm_, &u_, &tau_, &tau_first_}) *v = ActuatorVector::Zero(n_a_);
  z_ = dz_ = dz_hold_ = ControllerState::Zero(nz_);
  const int ns = n_state();
  for (SimVector* v : {&k1_, &k2_, &k3_, &k4_, &ytmp_, &ywork_, &ystart_}) *v = SimVector::Zero(ns);
  controller.share_plant_terms(plant, dyn_, options.route);
}

const PkmData& SeaSimulator::failure_data() const noexcept {
  if (result_.failed_in_controller && controller_.failure_data()) return *controller_.failure_data();
  return dyn_.pkm;
}

PkmStatus SeaSimulator::plant_terms_at(const SimVector& y) noexcept {
  x_ = y.segment(0, delta_);
  dx_ = y.segment(delta_, delta_);
  return task_dynamics_terms(plant_, dyn_, x_, dx_, options_.solver, options_.route);
}

void SeaSimulator::plant_rates(const SimVector& y, const ActuatorVector& tau, SimVector& dy) noexcept {
  const int d = delta_, n = n_a_;
  u_ = plant_.stiffness.cwiseProduct(y.segment(2 * d, n) - dyn_.theta);
  task_acceleration(dyn_, u_, d2x_);
  dy.segment(0, d) = y.segment(d, d);
  dy.segment(d, d) = d2x_;
  dy.segment(2 * d, n) = y.segment(2 * d + n, n);
  dy.segment(2 * d + n, n) =
      (tau - u_ - plant_.motor_damping.cwiseProduct(y.segment(2 * d + n, n))).cwiseQuotient(plant_.motor_inertia);
  ++result_.plant_evaluations;
}

PkmStatus SeaSimulator::plant_derivative(const SimVector& y, const ActuatorVector& tau, SimVector& dy) noexcept {
  const PkmStatus s = plant_terms_at(y);
  if (s != PkmStatus::ok) return s;
  plant_rates(y, tau, dy);
  return PkmStatus::ok;
}

// dy at (t, y): the controller at this stage (or the held tau, dz), then the plant
PkmStatus SeaSimulator::evaluate(double t, const SimVector& y, SimVector& dy, bool call_controller) noexcept {
  const int d = delta_, n = n_a_, np = n_plant_state();
  // the plant's terms first (a controller on the same model may reuse them), then the controller
  PkmStatus s = plant_terms_at(y);
  if (s != PkmStatus::ok) {
    result_.failed_in_controller = false;
    return s;
  }
  if (call_controller) {
    qm_ = y.segment(2 * d, n);
    dqm_ = y.segment(2 * d + n, n);
    z_ = y.segment(np, nz_);
    s = controller_.output(t, x_, dx_, qm_, dqm_, z_, tau_, dz_);
    ++result_.controller_evaluations;
    if (s != PkmStatus::ok) {
      result_.failed_in_controller = true;
      return s;
    }
  }
  plant_rates(y, tau_, dy);
  if (nz_) dy.segment(np, nz_) = call_controller ? dz_ : ControllerState::Zero(nz_);
  return PkmStatus::ok;
}

PkmStatus SeaSimulator::rk4(double t, double h, SimVector& y, bool call_controller) noexcept {
  PkmStatus s = evaluate(t, y, k1_, call_controller);
  if (s != PkmStatus::ok) return s;
  if (call_controller && first_stage_) tau_first_ = tau_;  // the forces at the period's start
  first_stage_ = false;
  ytmp_ = y + (0.5 * h) * k1_;
  if ((s = evaluate(t + 0.5 * h, ytmp_, k2_, call_controller)) != PkmStatus::ok) return s;
  ytmp_ = y + (0.5 * h) * k2_;
  if ((s = evaluate(t + 0.5 * h, ytmp_, k3_, call_controller)) != PkmStatus::ok) return s;
  ytmp_ = y + h * k3_;
  if ((s = evaluate(t + h, ytmp_, k4_, call_controller)) != PkmStatus::ok) return s;
  y += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
  return PkmStatus::ok;
}

PkmStatus SeaSimulator::step(double& t, SimVector& y) noexcept {
  const double T = options_.step;
  const int m = options_.substeps;
  const double h = T / m;
  const int np = n_plant_state();
  if (options_.hold) {
    x_ = y.segment(0, delta_);
    dx_ = y.segment(delta_, delta_);
    qm_ = y.segment(2 * delta_, n_a_);
    dqm_ = y.segment(2 * delta_ + n_a_, n_a_);
    z_ = y.segment(np, nz_);
    PkmStatus s = controller_.output(t, x_, dx_, qm_, dqm_, z_, tau_, dz_hold_);
    ++result_.controller_evaluations;
    if (s != PkmStatus::ok) {
      result_.failed_in_controller = true;
      result_.failed_time = t;
      return s;
    }
    tau_first_ = tau_;
  }
  // integrate on a copy so that a failure leaves (t, y) at the start of the period
  SimVector& yw = ywork_;
  yw = y;
  first_stage_ = true;
  for (int i = 0; i < m; ++i) {
    const PkmStatus s = rk4(t + i * h, h, yw, !options_.hold);
    if (s != PkmStatus::ok) {
      result_.failed_time = t + i * h;
      return s;
    }
  }
  if (options_.hold && nz_) yw.segment(np, nz_) += T * dz_hold_;
  y = yw;
  t += T;
  ++result_.steps;
  return PkmStatus::ok;
}

void SeaSimulator::tracking_errors(double t, const TaskVector& x, double& position, double& rotation) noexcept {
  position = rotation = 0.0;
  if (!reference_) return;
  TaskDerivatives X = TaskDerivatives::Zero();
  X.col(0).head(delta_) = x;
  platform_motion(plant_, pose_data_, X);
  const Pose C = pose_data_.C_p;
  X.col(0).head(delta_) = reference_->at(t).col(0).head(delta_);
  platform_motion(plant_, pose_data_, X);
  const Pose& Cd = pose_data_.C_p;
  position = (C.r - Cd.r).norm();
  const Matrix3 E = Cd.R.transpose() * C.R;
  const Vector3 w(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1));
  rotation = std::atan2(0.5 * w.norm(), 0.5 * (E.trace() - 1.0));
}

const SimulationResult& SeaSimulator::run(double t0, SimVector& y, long n_periods, long record_every,
                                          double* t_out, double* y_out, double* tau_out) noexcept {
  result_ = SimulationResult();
  const int ns = n_state(), np = n_plant_state();
  if (record_every < 1) record_every = 1;
  double t = t0;
  long row = 0;
  const bool check = reference_ && (std::isfinite(options_.stop_position) || std::isfinite(options_.stop_rotation));
  auto record = [&](double tr, const SimVector& yr, const ActuatorVector& tau) {
    if (t_out) t_out[row] = tr;
    if (y_out) Eigen::Map<Eigen::VectorXd>(y_out + row * ns, ns) = yr;
    if (tau_out) Eigen::Map<Eigen::VectorXd>(tau_out + row * n_a_, n_a_) = tau;
    ++row;
  };
  bool complete = true;
  for (long k = 0; k < n_periods; ++k) {
    if (check) {
      double pos, rot;
      tracking_errors(t, y.segment(0, delta_), pos, rot);
      if (pos > options_.stop_position || rot > options_.stop_rotation) {
        result_.lost = true;
        result_.lost_at = t;
        complete = false;
        break;
      }
    }
    ystart_ = y;
    const double ts = t;
    const PkmStatus s = step(t, y);
    if (s != PkmStatus::ok) {
      result_.status = s;
      result_.records = row;
      return result_;
    }
    // the state at the start of the period and the motor forces applied there
    if (k % record_every == 0) record(ts, ystart_, tau_first_);
  }
  if (complete && n_periods % record_every == 0) {
    // the final state, with the controller's output there
    x_ = y.segment(0, delta_);
    dx_ = y.segment(delta_, delta_);
    qm_ = y.segment(2 * delta_, n_a_);
    dqm_ = y.segment(2 * delta_ + n_a_, n_a_);
    z_ = y.segment(np, nz_);
    const PkmStatus s = controller_.output(t, x_, dx_, qm_, dqm_, z_, tau_, dz_);
    if (s != PkmStatus::ok) {
      result_.status = s;
      result_.failed_in_controller = true;
      result_.failed_time = t;
      result_.records = row;
      return result_;
    }
    record(t, y, tau_);
  }
  result_.records = row;
  return result_;
}

}  // namespace seapkm
