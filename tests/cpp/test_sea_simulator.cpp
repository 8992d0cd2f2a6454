// Task-space forward dynamics and the fixed-step RK4 simulator of the SEA-driven PKM: the
// composite-inertia mass matrix against the differences of inverse-dynamics samples, the forward
// dynamics against the inverse dynamics, RK4 convergence at fourth order against a fine-step
// reference, exact tracking from the exact start, the held (digital) law, and no heap
// allocation per step (the counting allocators of test_zero_allocation.cpp, in the same probe
// executable).
#include <functional>
#include <memory>

#include "general_models.hpp"
#include "seapkm/algorithm/sea_simulator.hpp"
#include "test_helpers.hpp"

// Allocation counting: this file is linked into the probe executable (tests/cpp/CMakeLists.txt,
// seapkm_zero_allocation_tests) with test_zero_allocation.cpp, whose interposed malloc family and
// operator new count the calling thread's calls in these counters.
namespace alloc_probe {
extern thread_local long new_calls;
extern thread_local long malloc_calls;
}  // namespace alloc_probe

namespace seapkm_test {
namespace {

using namespace seapkm;

struct NamedModel {
  std::string name;
  PkmModel model;
  std::function<TaskDerivatives(double)> trajectory;
};

std::vector<NamedModel> all_models() {
  std::vector<NamedModel> out;
  for (const GeneralModel& g : general_models()) {
    Rng rng(900);
    const GeneralTrajectory traj(g, rng);
    out.push_back({g.name, g.model(), [traj](double t) { return traj(t); }});
  }
  {
    Rng rng(901);
    const TaskTrajectory traj(rng);
    out.push_back({"gough_stewart", make_gough_stewart().model(), [traj](double t) { return traj(t); }});
  }
  return out;
}

PkmOptions sim_options() {
  PkmOptions o;
  o.check_joint_limits = false;
  return o;
}

ReferenceTable table(const std::function<TaskDerivatives(double)>& f, double dt, double T) {
  std::vector<TaskDerivatives> rows;
  const long n = std::lround(T / dt) + 1;
  for (long i = 0; i < n; ++i) rows.push_back(f(i * dt));
  return ReferenceTable(0.0, dt, rows);
}

// exact state on the reference at t = 0, the platform displaced by `offset` (task coordinates)
SimVector initial_state(const PkmModel& model, const TaskDerivatives& xd, const TaskVector& offset, int nz) {
  const int d = model.task_dof, n = model.n_actuators;
  PkmData data(model);
  EXPECT_EQ(solve_task_sample(model, data, xd, sim_options()), PkmStatus::ok);
  const ActuatorVector u = data.u, du = data.du;
  TaskDerivatives x0 = xd;
  x0.col(0).head(d) += offset;
  x0.col(2).setZero(), x0.col(3).setZero(), x0.col(4).setZero();
  EXPECT_EQ(solve_task_sample_u(model, data, x0, sim_options()), PkmStatus::ok);
  SimVector y = SimVector::Zero(2 * d + 2 * n + nz);
  y.segment(0, d) = x0.col(0).head(d);
  y.segment(d, d) = x0.col(1).head(d);
  y.segment(2 * d, n) = data.theta + u.cwiseQuotient(model.stiffness);
  y.segment(2 * d + n, n) = data.dtheta + du.cwiseQuotient(model.stiffness);
  return y;
}

TEST(TaskForwardDynamics, CompositeMassMatrixEqualsDifferences) {
  for (const NamedModel& m : all_models()) {
    TaskDynamicsData a(m.model), b(m.model);
    const int d = m.model.task_dof;
    double worst = 0.0, asym = 0.0;
    for (int i = 0; i < 20; ++i) {
      const TaskDerivatives X = m.trajectory(0.137 * i);
      const TaskVector x = X.col(0).head(d), dx = X.col(1).head(d);
      ASSERT_EQ(task_dynamics_terms(m.model, a, x, dx, sim_options(), TaskMassRoute::composite), PkmStatus::ok);
      ASSERT_EQ(task_dynamics_terms(m.model, b, x, dx, sim_options(), TaskMassRoute::differences), PkmStatus::ok);
      worst = std::max(worst, (a.M - b.M).cwiseAbs().maxCoeff() / b.M.cwiseAbs().maxCoeff());
      asym = std::max(asym, (b.M - b.M.transpose()).cwiseAbs().maxCoeff() / b.M.cwiseAbs().maxCoeff());
      EXPECT_LT((a.u0 - b.u0).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + b.u0.cwiseAbs().maxCoeff()));
      if (!m.model.twist_space_square) {
        EXPECT_LT((a.H - a.pkm.H).cwiseAbs().maxCoeff(), 1e-14) << m.name;
      } else {
        // the hexapod: H from the task-coordinate formula against the task chain's Jacobian
        PkmData pd(m.model);
        TaskDerivatives X0 = TaskDerivatives::Zero();
        X0.col(0) = X.col(0);
        ASSERT_EQ(solve_task_sample_u(m.model, pd, X0, sim_options()), PkmStatus::ok);
        TaskMatrix H = TaskMatrix::Zero(6, d);
        task_screws_at(m.model, pd, H);
        // V_p = H dx against a central difference of the pose along dx
        const double h = 1e-6;
        TaskDerivatives Xp = X0, Xm = X0;
        Xp.col(0) += h * X.col(1), Xm.col(0) -= h * X.col(1);
        PkmData pp(m.model), pm(m.model);
        platform_motion(m.model, pp, Xp);
        platform_motion(m.model, pm, Xm);
        const Matrix3 dR = (pp.C_p.R - pm.C_p.R) / (2 * h);
        const Vector3 dr = (pp.C_p.r - pm.C_p.r) / (2 * h);
        const Matrix3 W = pd.C_p.R.transpose() * dR;
        Vector6 V;
        V << W(2, 1), W(0, 2), W(1, 0), pd.C_p.R.transpose() * dr;
        EXPECT_LT((H * X.col(1).head(d) - V).norm(), 1e-8) << m.name;
      }
    }
    EXPECT_LT(worst, 1e-9) << m.name << ": composite vs differences (relative)";
    EXPECT_LT(asym, 1e-9) << m.name;
    std::printf("[ composite ] %-14s M_t composite vs differences %.2e (relative), asymmetry %.2e\n",
                m.name.c_str(), worst, asym);
  }
}

TEST(TaskForwardDynamics, AccelerationSatisfiesInverseDynamics) {
  for (const NamedModel& m : all_models()) {
    TaskDynamicsData a(m.model);
    PkmData check(m.model);
    const int d = m.model.task_dof, n = m.model.n_actuators;
    Rng rng(77);
    for (int i = 0; i < 10; ++i) {
      const TaskDerivatives X = m.trajectory(0.21 * i);
      const TaskVector x = X.col(0).head(d), dx = X.col(1).head(d);
      ASSERT_EQ(task_dynamics_terms(m.model, a, x, dx, sim_options()), PkmStatus::ok);
      // arbitrary forces (for the redundant model with an internal-force part)
      ActuatorVector u(n);
      for (int k = 0; k < n; ++k) u[k] = a.u0[k] + rng.uniform(-1.0, 1.0) * (0.1 + std::abs(a.u0[k]));
      TaskVector d2x;
      task_acceleration(a, u, d2x);
      TaskDerivatives Y = TaskDerivatives::Zero();
      Y.col(0).head(d) = x, Y.col(1).head(d) = dx, Y.col(2).head(d) = d2x;
      ASSERT_EQ(solve_task_sample_u(m.model, check, Y, sim_options()), PkmStatus::ok);
      const TaskVector lhs = a.J_T * check.u, rhs = a.J_T * u;
      EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + rhs.cwiseAbs().maxCoeff())) << m.name;
    }
  }
}

struct SimRun {
  std::vector<double> t;
  std::vector<double> y;
  SimulationResult result;
};

SimRun simulate(const PkmModel& model, SeaController& ctrl, const ReferenceTable& ref, const SimVector& y0,
             double T, double step, int substeps, bool hold = false) {
  SimulatorOptions opt;
  opt.step = step;
  opt.substeps = substeps;
  opt.hold = hold;
  opt.solver = sim_options();
  SeaSimulator sim(model, ctrl, opt, &ref);
  const long n = std::lround(T / step);
  SimRun r;
  r.t.resize(n + 1);
  r.y.resize((n + 1) * sim.n_state());
  std::vector<double> tau((n + 1) * model.n_actuators);
  SimVector y = y0;
  r.result = sim.run(0.0, y, n, 1, r.t.data(), r.y.data(), tau.data());
  EXPECT_EQ(r.result.status, PkmStatus::ok);
  EXPECT_EQ(r.result.records, n + 1);
  return r;
}

double max_task_difference(const SimRun& a, const SimRun& b, int ns_a, int ns_b, int d, int stride_b = 1) {
  double worst = 0.0;
  for (size_t i = 0; i < a.t.size(); ++i)
    for (int k = 0; k < d; ++k)
      worst = std::max(worst, std::abs(a.y[i * ns_a + k] - b.y[i * stride_b * ns_b + k]));
  return worst;
}

TEST(SeaSimulator, FeedforwardFromTheExactStartTracks) {
  for (const NamedModel& m : all_models()) {
    const double step = 1e-3, T = 0.3;
    const ReferenceTable ref = table(m.trajectory, step / 2, T);
    const int d = m.model.task_dof;
    const SimVector y0 = initial_state(m.model, m.trajectory(0.0), TaskVector::Zero(d), 0);
    ReferenceController sea(m.model, ref, ReferenceController::Kind::sea_feedforward, sim_options());
    ReferenceController rigid(m.model, ref, ReferenceController::Kind::rigid_feedforward, sim_options());
    const SimRun a = simulate(m.model, sea, ref, y0, T, step, 1);
    const SimRun b = simulate(m.model, rigid, ref, y0, T, step, 1);
    double ea = 0.0, eb = 0.0;
    for (size_t i = 0; i < a.t.size(); ++i) {
      const TaskDerivatives& xd = ref.at(a.t[i]);
      for (int k = 0; k < d; ++k) {
        ea = std::max(ea, std::abs(a.y[i * (2 * d + 2 * m.model.n_actuators) + k] - xd(k, 0)));
        eb = std::max(eb, std::abs(b.y[i * (2 * d + 2 * m.model.n_actuators) + k] - xd(k, 0)));
      }
    }
    EXPECT_LT(ref.max_offset, 1e-9);
    EXPECT_LT(ea, 1e-8) << m.name;
    EXPECT_GT(eb, 100 * ea) << m.name;
    std::printf("[ feedforward ] %-14s 0.3 s at 1 kHz RK4: SEA %.2e, rigid %.2e (max task error)\n", m.name.c_str(),
                ea, eb);
  }
}

TEST(SeaSimulator, Rk4ConvergesAtFourthOrder) {
  // flatness from an offset (the closed loop's own dynamics excited): steps 4, 2 ms and a 1/16 ms
  // reference; the error ratio of a step halving is 2^4 = 16 at fourth order
  for (const NamedModel& m : all_models()) {
    const int d = m.model.task_dof;
    const double T = 0.2;
    const ReferenceTable ref = table(m.trajectory, 1.0 / 32000.0, T);
    TaskVector off = TaskVector::Constant(d, 1e-3);
    const SimVector y0 = initial_state(m.model, m.trajectory(0.0), off, d);
    FlatnessController f(m.model, ref, 30.0, true, {}, -1.0, sim_options());
    const int ns = 2 * d + 2 * m.model.n_actuators + d;
    const SimRun fine = simulate(m.model, f, ref, y0, T, 4e-3, 64);
    const SimRun r1 = simulate(m.model, f, ref, y0, T, 4e-3, 1);
    const SimRun r2 = simulate(m.model, f, ref, y0, T, 4e-3, 2);
    const double e1 = max_task_difference(r1, fine, ns, ns, d), e2 = max_task_difference(r2, fine, ns, ns, d);
    std::printf("[ rk4 order ] %-14s flatness from 1 mm: error at 4 ms %.2e, at 2 ms %.2e, ratio %.1f\n",
                m.name.c_str(), e1, e2, e1 / e2);
    EXPECT_GT(e1 / e2, 11.0) << m.name;
    EXPECT_LT(e1 / e2, 23.0) << m.name;
    EXPECT_LT(e2, 1e-7) << m.name;
  }
}

TEST(SeaSimulator, SharedPlantTermsChangeNothing) {
  // a controller on the plant's own model reuses the plant's terms; on an equal copy it cannot
  for (const NamedModel& m : all_models()) {
    const int d = m.model.task_dof;
    const double T = 0.1;
    const PkmModel copy = m.model;
    const ReferenceTable ref = table(m.trajectory, 0.5e-3, T);
    const SimVector y0 = initial_state(m.model, m.trajectory(0.0), TaskVector::Constant(d, 1e-3), d);
    FlatnessController shared(m.model, ref, 30.0, true, {}, -1.0, sim_options());
    FlatnessController own(copy, ref, 30.0, true, {}, -1.0, sim_options());
    const SimRun a = simulate(m.model, shared, ref, y0, T, 1e-3, 1);
    const SimRun b = simulate(m.model, own, ref, y0, T, 1e-3, 1);
    const int ns = 2 * d + 2 * m.model.n_actuators + d;
    EXPECT_LT(max_task_difference(a, b, ns, ns, d), 1e-13) << m.name;
  }
}

TEST(SeaSimulator, StepsDoNotAllocate) {
  {
    // positive control: the probe sees an allocation
    const long c0 = alloc_probe::new_calls + alloc_probe::malloc_calls;
    std::vector<double>* v = new std::vector<double>(16, 1.0);
    const double first = (*v)[0];
    delete v;
    EXPECT_EQ(first, 1.0);
    EXPECT_GE(alloc_probe::new_calls + alloc_probe::malloc_calls - c0, 1);
  }
  for (const NamedModel& m : all_models()) {
    const int d = m.model.task_dof, n = m.model.n_actuators;
    const double step = 1e-3;
    const ReferenceTable ref = table(m.trajectory, step / 4, 0.2);
    ActuatorVector kp = ActuatorVector::Constant(n, 100.0), kd = ActuatorVector::Constant(n, 5.0);
    std::vector<std::unique_ptr<SeaController>> ctrls;
    ctrls.emplace_back(new ZeroController(m.model));
    ctrls.emplace_back(new ReferenceController(m.model, ref, ReferenceController::Kind::sea_feedforward, sim_options()));
    ctrls.emplace_back(new ReferenceController(m.model, ref, ReferenceController::Kind::rigid_feedforward, sim_options()));
    ctrls.emplace_back(new ReferenceController(m.model, ref, ReferenceController::Kind::pd, sim_options(), kp, kd));
    ctrls.emplace_back(new FlatnessController(m.model, ref, 30.0, true, {}, -1.0, sim_options()));
    ctrls.emplace_back(new FlatnessController(m.model, ref, 30.0, false, {}, -1.0, sim_options(),
                                              TaskMassRoute::differences));
    std::vector<double> tv(40), yv(40 * 64), tauv(40 * 16);
    for (size_t c = 0; c < ctrls.size(); ++c)
      for (int hold = 0; hold < 2; ++hold) {
        SimulatorOptions opt;
        opt.step = step;
        opt.substeps = 2;
        opt.hold = hold == 1;
        opt.solver = sim_options();
        opt.stop_position = 0.05;
        opt.stop_rotation = 0.5;
        SeaSimulator sim(m.model, *ctrls[c], opt, &ref);
        SimVector y = initial_state(m.model, m.trajectory(0.0), TaskVector::Constant(d, 1e-4), ctrls[c]->n_state());
        double t = 0.0;
        const long c0 = alloc_probe::new_calls + alloc_probe::malloc_calls;
        PkmStatus s = PkmStatus::ok;
        for (int k = 0; k < 20 && s == PkmStatus::ok; ++k) s = sim.step(t, y);
        const SimulationResult& res = sim.run(t, y, 30, 1, tv.data(), yv.data(), tauv.data());
        const long calls = alloc_probe::new_calls + alloc_probe::malloc_calls - c0;
        EXPECT_EQ(s, PkmStatus::ok) << m.name << " controller " << c;
        EXPECT_EQ(res.status, PkmStatus::ok) << m.name << " controller " << c;
        EXPECT_EQ(calls, 0) << m.name << " controller " << c << " hold " << hold << ": allocations";
        EXPECT_TRUE(y.allFinite());
      }
  }
}

TEST(SeaSimulator, HeldControllerConvergesToTheContinuousLaw) {
  // zero-order hold of the flatness law: the difference to the continuous-time law shrinks with
  // the control period (first order in T)
  const NamedModel m = std::move(all_models()[0]);
  const int d = m.model.task_dof;
  const double T = 0.3;
  const ReferenceTable ref = table(m.trajectory, 1.0 / 16000.0, T);
  const SimVector y0 = initial_state(m.model, m.trajectory(0.0), TaskVector::Constant(d, 1e-3), d);
  FlatnessController f(m.model, ref, 30.0, true, {}, -1.0, sim_options());
  const int ns = 2 * d + 2 * m.model.n_actuators + d;
  const SimRun c = simulate(m.model, f, ref, y0, T, 1e-3, 4);
  const SimRun h1 = simulate(m.model, f, ref, y0, T, 1e-3, 4, true);
  const SimRun h2 = simulate(m.model, f, ref, y0, T, 0.5e-3, 2, true);
  const double e1 = max_task_difference(c, h1, ns, ns, d), e2 = max_task_difference(c, h2, ns, ns, d, 2);
  std::printf("[ hold ] planar 3-RRR flatness: held at 1 kHz vs continuous %.2e m, at 2 kHz %.2e m\n", e1, e2);
  EXPECT_GT(e1 / e2, 1.6);
  EXPECT_LT(e1 / e2, 2.5);
  EXPECT_LT(e1, 1e-4);
}

}  // namespace
}  // namespace seapkm_test
