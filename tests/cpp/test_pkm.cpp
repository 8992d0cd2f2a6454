// The PKM solver on a 6-UPS Gough-Stewart platform (test_helpers.hpp): platform motion, limb
// inverse kinematics to fourth order, actuator forces u, du, d2u, SEA feed-forward, error
// statuses, and energy/virtual-work balances computed without the solver's dynamics.
#include "test_helpers.hpp"

namespace seapkm_test {
namespace {

using namespace seapkm;

constexpr double kH = 1e-3;  // fourth-order stencil; task frequencies <= 5 rad/s: truncation ~1e-10
// FD checks: errors relative to max(1, |ref|); observed ~1e-10, tolerance 1e-7
constexpr double kFdTol = 1e-7;

struct Fixture {
  GoughStewart gs;
  PkmModel model;
  explicit Fixture(const GoughStewartOptions& opt = GoughStewartOptions())
      : gs(make_gough_stewart(opt)), model(gs.model()) {}
};

const std::vector<double>& sample_times() {
  static const std::vector<double> t = {0.0, 0.37, 1.1, 2.45};
  return t;
}

// Solve at time s of a trajectory into `data`; expects success.
void solve_at(const PkmModel& model, PkmData& data, const TaskTrajectory& traj, double s) {
  const PkmStatus st = solve_task_sample(model, data, traj(s));
  ASSERT_EQ(st, PkmStatus::ok) << to_string(st) << " at t = " << s;
}

TEST(Pkm, PlatformMotionMatchesTaskParameterisationAndItsDerivatives) {
  Fixture f;
  PkmData data(f.model), tmp(f.model);
  Worst wC("C_p vs r_home + x, R_home Rx Ry Rz", 1e-15), wV("V_p vs C_p^-1 dC_p/dt (FD)", kFdTol),
      wdV("dV_p vs FD of V_p", kFdTol), wd2V("d2V_p vs FD of dV_p", kFdTol), wd3V("d3V_p vs FD of d2V_p", kFdTol);
  for (int seed = 0; seed < 5; ++seed) {
    Rng rng(14000 + seed);
    const TaskTrajectory traj(rng);
    for (double t : sample_times()) {
      solve_at(f.model, data, traj, t);
      wC.add(pose_error(data.C_p, task_pose_reference(f.gs.home, traj(t).col(0))));
      const Matrix4 dC = central_diff(
          [&](double s) -> Matrix4 { return pose_matrix(task_pose_reference(f.gs.home, traj(s).col(0))); }, t, kH);
      wV.add(rel_err(data.V_p, vee4(pose_matrix(data.C_p).inverse() * dC)));
      auto fd = [&](int which) {
        return central_diff(
            [&](double s) -> Vector6 {
              platform_motion(f.model, tmp, traj(s));
              return which == 0 ? tmp.V_p : which == 1 ? tmp.dV_p : tmp.d2V_p;
            },
            t, kH);
      };
      wdV.add(rel_err(data.dV_p, fd(0)));
      wd2V.add(rel_err(data.d2V_p, fd(1)));
      wd3V.add(rel_err(data.d3V_p, fd(2)));
    }
  }
}

TEST(Pkm, PlatformMotionClosedFormEqualsTheTaskChainRecursion) {
  // platform_motion's closed form (docs/theory.md section 4) against the forward twist recursion
  // of the task chain P P P R R R it replaced, on random jets with large angles and rates; the
  // two round differently: 1e-14 relative to max(1, the largest component) (measured 1.8e-15)
  Fixture f;
  PkmData data(f.model);
  ChainData chain_data(f.model.task_chain);
  Worst wC("C_p: closed form vs task chain", 1e-14), wV("V_p..d3V_p: closed form vs task chain", 1e-14);
  Rng rng(14100);
  for (int i = 0; i < 2000; ++i) {
    TaskDerivatives x;
    for (int k = 0; k < 5; ++k) x.col(k) = rng.vec6(-1.0, 1.0) * std::pow(rng.uniform(0.5, 20.0), k);
    x.col(0).tail<3>() = rng.vec(-3.0, 3.0);  // angles beyond +-pi/2 too
    platform_motion(f.model, data, x);
    const ChainModel& chain = f.model.task_chain;
    forward_kinematics(chain, chain_data, x.col(0));
    twist_derivatives(chain, chain_data, x.col(1), x.col(2), x.col(3), x.col(4), 3, false);
    const int n = chain.n - 1;
    wC.add(pose_error(data.C_p, chain_data.C[n]));
    const Vector6* closed[4] = {&data.V_p, &data.dV_p, &data.d2V_p, &data.d3V_p};
    const Vector6* ref[4] = {&chain_data.V[n], &chain_data.dV[n], &chain_data.d2V[n], &chain_data.d3V[n]};
    for (int d = 0; d < 4; ++d) wV.add(rel_err(*closed[d], *ref[d]));
  }
}

TEST(Pkm, EveryLimbClosesTheLoopAtTheIkSolution) {
  Fixture f;
  PkmData data(f.model);
  // the IK is solved to a 1e-12 pose residual; 1e-10 as specified
  Worst w("limb FK at IK solution vs C_p", 1e-10);
  for (int seed = 0; seed < 5; ++seed) {
    Rng rng(14100 + seed);
    const TaskTrajectory traj(rng);
    for (double t : sample_times()) {
      solve_at(f.model, data, traj, t);
      for (int l = 0; l < f.model.L; ++l) {
        ChainData cd(f.model.limbs[l]);
        const Vector6 q = data.q.col(l);
        forward_kinematics(f.model.limbs[l], cd, q);
        w.add(pose_error(cd.C[5], data.C_p), [&] { return (Describe() << "limb " << l << " t " << t).str(); });
        w.add(pose_error(data.limb[l].C[5], data.C_p), [&] { return (Describe() << "limb " << l << " t " << t).str(); });
      }
    }
  }
}

TEST(Pkm, ActuatedJointIsTheLegLengthChange) {
  // independent of the IK: theta_l = |C_p p_l - b_l| - |s_l - b_l|_home for a P axis from b to s
  Fixture f;
  PkmData data(f.model), tmp(f.model);
  Worst w("theta vs leg length - home length", 1e-12), wd("dtheta vs FD of leg length", kFdTol);
  Rng rng(14200);
  const TaskTrajectory traj(rng);
  auto lengths = [&](const Pose& C) {
    Vector6 len;
    for (int l = 0; l < 6; ++l) {
      const Vector3 s0 = f.gs.home.act(f.gs.p[l]);
      len[l] = (C.act(f.gs.p[l]) - f.gs.b[l]).norm() - (s0 - f.gs.b[l]).norm();
    }
    return len;
  };
  for (double t : sample_times()) {
    solve_at(f.model, data, traj, t);
    w.add(rel_err(data.theta, lengths(data.C_p)));
    for (int l = 0; l < 6; ++l) EXPECT_EQ(data.theta[l], data.q(2, l));
    const Vector6 fd = central_diff([&](double s) -> Vector6 { return lengths(task_pose_reference(f.gs.home, traj(s).col(0))); }, t, kH);
    wd.add(rel_err(data.dtheta, fd));
  }
}

TEST(Pkm, LimbJointDerivativesMatchFiniteDifferences) {
  Fixture f;
  PkmData data(f.model), tmp(f.model);
  Worst w1("dq vs FD of q", kFdTol), w2("d2q vs FD of dq", kFdTol), w3("d3q vs FD of d2q", kFdTol),
      w4("d4q vs FD of d3q", kFdTol);
  for (int seed = 0; seed < 5; ++seed) {
    Rng rng(14300 + seed);
    const TaskTrajectory traj(rng);
    for (double t : sample_times()) {
      solve_at(f.model, data, traj, t);
      auto fd = [&](int which) {
        return central_diff(
            [&](double s) -> Matrix6 {
              solve_at(f.model, tmp, traj, s);
              return which == 0 ? tmp.q : which == 1 ? tmp.dq : which == 2 ? tmp.d2q : tmp.d3q;
            },
            t, kH);
      };
      w1.add(rel_err(data.dq, fd(0)), [&] { return (Describe() << "t " << t).str(); });
      w2.add(rel_err(data.d2q, fd(1)), [&] { return (Describe() << "t " << t).str(); });
      w3.add(rel_err(data.d3q, fd(2)), [&] { return (Describe() << "t " << t).str(); });
      w4.add(rel_err(data.d4q, fd(3)), [&] { return (Describe() << "t " << t).str(); });
    }
  }
}

TEST(Pkm, ActuatorForceDerivativesMatchFiniteDifferences) {
  Fixture f;
  PkmData data(f.model), tmp(f.model);
  Worst w1("du vs FD of u", kFdTol), w2("d2u vs FD of du", kFdTol);
  for (int seed = 0; seed < 5; ++seed) {
    Rng rng(14400 + seed);
    const TaskTrajectory traj(rng);
    for (double t : sample_times()) {
      solve_at(f.model, data, traj, t);
      const Vector6 fdu = central_diff([&](double s) -> Vector6 { solve_at(f.model, tmp, traj, s); return tmp.u; }, t, kH);
      const Vector6 fddu = central_diff([&](double s) -> Vector6 { solve_at(f.model, tmp, traj, s); return tmp.du; }, t, kH);
      w1.add(rel_err(data.du, fdu), [&] { return (Describe() << "t " << t << "\n du " << data.du.transpose() << "\n fd " << fdu.transpose()).str(); });
      w2.add(rel_err(data.d2u, fddu), [&] { return (Describe() << "t " << t << "\n d2u " << data.d2u.transpose() << "\n fd  " << fddu.transpose()).str(); });
      EXPECT_GT(data.du.cwiseAbs().maxCoeff(), 1e-2);  // the trajectory really excites du, d2u
      EXPECT_GT(data.d2u.cwiseAbs().maxCoeff(), 1e-1);
    }
  }
}

TEST(Pkm, ActuatorColumnIsTheLegPluckerLine) {
  // a_l = J_l^-T e_a: the unit force along the leg, through the S centre p_l (platform frame):
  // (p_l x d_l; d_l) with d_l the current leg direction b -> s in platform coordinates
  Fixture f;
  PkmData data(f.model);
  Worst w("A.col(l) vs (p x d; d)", 1e-12);  // a 6x6 LU solve with a well-conditioned limb J
  Rng rng(14500);
  const TaskTrajectory traj(rng);
  for (double t : sample_times()) {
    solve_at(f.model, data, traj, t);
    for (int l = 0; l < 6; ++l) {
      const Vector3 s = data.C_p.act(f.gs.p[l]);
      const Vector3 d = data.C_p.R.transpose() * (s - f.gs.b[l]).normalized();
      Vector6 line;
      line << f.gs.p[l].cross(d), d;
      const Vector6 a = data.A.col(l);
      w.add(rel_err(a, line), [&] { return (Describe() << "limb " << l << " t " << t << "\n a    " << a.transpose()
                                            << "\n line " << line.transpose()).str(); });
    }
    EXPECT_TRUE(std::isfinite(data.actuation_condition));
    EXPECT_GE(data.actuation_condition, 1.0);
    for (int l = 0; l < 6; ++l) EXPECT_GE(data.limb_condition[l], 1.0);
  }
}

TEST(Pkm, SeaFeedForwardRelations) {
  GoughStewartOptions opt;
  opt.damping = 20.0;  // so that the damping term is exercised
  Fixture f(opt);
  PkmData data(f.model), tmp(f.model);
  Worst wq("qm - (theta + u/K), tau - (M d2qm + D dqm + u)", 1e-13),  // a few flops on O(100) numbers
      wd("dqm vs FD of qm, d2qm vs FD of dqm", kFdTol);
  Rng rng(14600);
  const TaskTrajectory traj(rng);
  for (double t : sample_times()) {
    solve_at(f.model, data, traj, t);
    const Vector6 K = f.model.stiffness;
    wq.add(rel_err(data.qm, Vector6(data.theta + data.u.cwiseQuotient(K))));
    wq.add(rel_err(data.deflection, Vector6(data.u.cwiseQuotient(K))));
    const Vector6 tau = Vector6::Constant(100.0).cwiseProduct(data.d2qm) + Vector6::Constant(20.0).cwiseProduct(data.dqm) + data.u;
    wq.add(rel_err(data.tau, tau));
    const Vector6 fq = central_diff([&](double s) -> Vector6 { solve_at(f.model, tmp, traj, s); return tmp.qm; }, t, kH);
    const Vector6 fdq = central_diff([&](double s) -> Vector6 { solve_at(f.model, tmp, traj, s); return tmp.dqm; }, t, kH);
    wd.add(rel_err(data.dqm, fq));
    wd.add(rel_err(data.d2qm, fdq));
  }
}

TEST(Pkm, PowerBalanceActuatorPowerEqualsRateOfTotalEnergy) {
  // E = kinetic + potential energy of every limb body (from PkmData::limb[l].C, .V) and of the
  // platform (C_p, V_p), from the body specs; dE/dt by fourth-order FD. Relative to max(1, |P|).
  Fixture f;
  PkmData data(f.model), tmp(f.model);
  Worst w("u . dtheta vs dE/dt", 1e-8);  // FD error ~1e-11 relative
  for (int seed = 0; seed < 5; ++seed) {
    Rng rng(14700 + seed);
    const TaskTrajectory traj(rng);
    for (double t : sample_times()) {
      solve_at(f.model, data, traj, t);
      const Eigen::Matrix<double, 1, 1> dE = central_diff(
          [&](double s) {
            solve_at(f.model, tmp, traj, s);
            return Eigen::Matrix<double, 1, 1>(pkm_energy(f.model, f.gs, tmp));
          },
          t, kH);
      const double P = data.u.dot(data.dtheta);
      w.add(rel_err_scalar(P, dE[0]), [&] { return (Describe() << "t " << t << " P " << P << " dE/dt " << dE[0]).str(); });
    }
  }
}

TEST(Pkm, StaticActuatorForcesSatisfyVirtualWork) {
  // at rest, for every task direction j: sum_l u_l d theta_l / d x_j = dU / d x_j (U = potential
  // energy of all bodies). Six equations determine u completely; FD in x (h = 1e-3, 4th order).
  Fixture f;
  PkmData data(f.model), tmp(f.model);
  Worst w("u . dtheta/dx_j vs dU/dx_j at rest", 1e-8);  // FD errors ~1e-10 (U ~ 50 J)
  Rng rng(14800);
  for (int s = 0; s < 5; ++s) {
    TaskDerivatives x = TaskDerivatives::Zero();
    for (int k = 0; k < 6; ++k) x(k, 0) = (k < 3 ? 0.02 : 0.1) * rng.uniform(-1.0, 1.0);
    ASSERT_EQ(solve_task_sample(f.model, data, x), PkmStatus::ok);
    for (int j = 0; j < 6; ++j) {
      auto at = [&](double v) {
        TaskDerivatives y = x;
        y(j, 0) = v;
        EXPECT_EQ(solve_task_sample(f.model, tmp, y), PkmStatus::ok);
        Eigen::Matrix<double, 7, 1> r;
        r << tmp.theta, pkm_energy(f.model, f.gs, tmp);  // at rest the energy is all potential
        return r;
      };
      const Eigen::Matrix<double, 7, 1> d = central_diff(at, x(j, 0), kH);
      w.add(rel_err_scalar(data.u.dot(d.head<6>()), d[6]), [&] { return (Describe() << "direction " << j).str(); });
    }
    EXPECT_LE(data.du.cwiseAbs().maxCoeff(), 1e-9);  // at rest nothing changes in time
    EXPECT_LE(data.d2u.cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Pkm, PlatformLumpedIntoALimbGivesTheSameForces) {
  // docs/theory.md section 2: the platform as a separate body or lumped into any limb's terminal body
  Fixture sep;
  GoughStewartOptions opt;
  opt.lump_platform_into_limb0 = true;
  Fixture lump(opt);
  PkmData ds(sep.model), dl(lump.model);
  Worst w("u, du, d2u: separate vs lumped platform", 1e-11);  // different sums of the same terms
  Rng rng(14900);
  const TaskTrajectory traj(rng);
  for (double t : sample_times()) {
    solve_at(sep.model, ds, traj, t);
    solve_at(lump.model, dl, traj, t);
    w.add(rel_err(dl.u, ds.u));
    w.add(rel_err(dl.du, ds.du));
    w.add(rel_err(dl.d2u, ds.d2u));
  }
}

TEST(Pkm, GeneralLimbsAreSolvedByNewton) {
  // P axes tilted 0.1 rad off the legs: the limbs are not U-P-S, so no closed form; Newton on the
  // limb forward kinematics (warm-started, cold for the FD samples) must give the same consistency
  GoughStewartOptions opt;
  opt.prismatic_tilt = 0.1;
  Fixture f(opt);
  for (int l = 0; l < 6; ++l) EXPECT_FALSE(f.model.ups[l].valid) << "limb " << l;
  PkmData data(f.model), tmp(f.model);
  // Newton stops at a 1e-12 pose residual: q is known to ~1e-12, FD of it to ~1e-9 (tol 1e-7)
  Worst wc("Newton limbs: FK at IK solution vs C_p", 1e-10), wq("Newton limbs: dq..d4q vs FD", kFdTol),
      wu("Newton limbs: du, d2u vs FD", kFdTol), wp("Newton limbs: u . dtheta vs dE/dt", 1e-8);
  Rng rng(14950);
  const TaskTrajectory traj(rng);
  for (double t : sample_times()) {
    solve_at(f.model, data, traj, t);
    for (int l = 0; l < 6; ++l) {
      ChainData cd(f.model.limbs[l]);
      const Vector6 q = data.q.col(l);
      forward_kinematics(f.model.limbs[l], cd, q);
      wc.add(pose_error(cd.C[5], data.C_p), [&] { return (Describe() << "limb " << l << " t " << t).str(); });
    }
    auto fd = [&](int which) {
      return central_diff(
          [&](double s) -> Matrix6 {
            solve_at(f.model, tmp, traj, s);
            return which == 0 ? tmp.q : which == 1 ? tmp.dq : which == 2 ? tmp.d2q : tmp.d3q;
          },
          t, kH);
    };
    wq.add(rel_err(data.dq, fd(0)));
    wq.add(rel_err(data.d2q, fd(1)));
    wq.add(rel_err(data.d3q, fd(2)));
    wq.add(rel_err(data.d4q, fd(3)));
    const Vector6 fdu = central_diff([&](double s) -> Vector6 { solve_at(f.model, tmp, traj, s); return tmp.u; }, t, kH);
    const Vector6 fddu = central_diff([&](double s) -> Vector6 { solve_at(f.model, tmp, traj, s); return tmp.du; }, t, kH);
    wu.add(rel_err(data.du, fdu));
    wu.add(rel_err(data.d2u, fddu));
    const Eigen::Matrix<double, 1, 1> dE = central_diff(
        [&](double s) {
          solve_at(f.model, tmp, traj, s);
          return Eigen::Matrix<double, 1, 1>(pkm_energy(f.model, f.gs, tmp));
        },
        t, kH);
    wp.add(rel_err_scalar(data.u.dot(data.dtheta), dE[0]));
  }
}

TEST(Pkm, ConditionThresholdsReportSingularities) {
  Fixture f;
  PkmData data(f.model);
  ASSERT_EQ(solve_task_sample(f.model, data, TaskDerivatives::Zero()), PkmStatus::ok);
  const double limb_max = data.limb_condition.maxCoeff(), act = data.actuation_condition;
  // every condition number is >= 1, so a threshold of 1 flags the first limb
  PkmOptions strict;
  strict.max_condition = 1.0;
  EXPECT_EQ(solve_task_sample(f.model, data, TaskDerivatives::Zero(), strict), PkmStatus::limb_singular);
  EXPECT_EQ(data.failed_limb, 0);
  EXPECT_GE(data.failed_value, 1.0);
  if (act > limb_max) {
    PkmOptions between;
    between.max_condition = 0.5 * (act + limb_max);
    EXPECT_EQ(solve_task_sample(f.model, data, TaskDerivatives::Zero(), between), PkmStatus::actuation_singular);
    EXPECT_NEAR(data.failed_value, act, 1e-9 * act);
  } else {
    PkmOptions between;
    between.max_condition = 0.5 * (act + limb_max);
    EXPECT_EQ(solve_task_sample(f.model, data, TaskDerivatives::Zero(), between), PkmStatus::limb_singular);
  }
  EXPECT_EQ(solve_task_sample(f.model, data, TaskDerivatives::Zero()), PkmStatus::ok);
}

TEST(Pkm, UnreachableByStrokeLimitReportsJointLimit) {
  GoughStewartOptions opt;
  opt.stroke_lower = -0.3, opt.stroke_upper = 0.3;
  Fixture f(opt);
  PkmData data(f.model);
  TaskDerivatives x = TaskDerivatives::Zero();
  x(0, 0) = 5.0;  // platform 5 m away
  const PkmStatus st = solve_task_sample(f.model, data, x);
  EXPECT_EQ(st, PkmStatus::joint_limit) << to_string(st);
  EXPECT_EQ(data.status, st);
  EXPECT_GE(data.failed_limb, 0);
  EXPECT_LT(data.failed_limb, 6);
  EXPECT_EQ(data.failed_joint, 2);
  EXPECT_GT(std::abs(data.failed_value), 0.3);
  // and the next valid sample is solved again
  EXPECT_EQ(solve_task_sample(f.model, data, TaskDerivatives::Zero()), PkmStatus::ok);
  EXPECT_EQ(data.failed_limb, -1);
}

TEST(Pkm, DegenerateLegReportsUnreachable) {
  // a pose that puts S centre 3 onto its U centre: zero leg length, no leg direction
  Fixture f;
  PkmData data(f.model);
  PkmOptions opt;
  opt.check_joint_limits = false;
  const Vector3 shift = f.gs.b[3] - f.gs.home.act(f.gs.p[3]);
  const Pose C(f.gs.home.R, f.gs.home.r + shift);
  const PkmStatus st = solve_pose_sample(f.model, data, C, Vector6::Zero(), Vector6::Zero(), Vector6::Zero(),
                                         Vector6::Zero(), opt);
  EXPECT_EQ(st, PkmStatus::unreachable) << to_string(st);
  EXPECT_EQ(data.failed_limb, 3);
}

TEST(Pkm, NonFiniteInputIsReported) {
  Fixture f;
  PkmData data(f.model);
  for (int col = 0; col < 5; ++col) {
    for (int row = 0; row < 6; row += 5) {
      TaskDerivatives x = TaskDerivatives::Zero();
      x(row, col) = col % 2 ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
      const PkmStatus st = solve_task_sample(f.model, data, x);
      EXPECT_EQ(st, PkmStatus::non_finite_input) << "x(" << row << ", " << col << ")";
      EXPECT_EQ(data.status, PkmStatus::non_finite_input);
    }
  }
  Vector6 bad = Vector6::Zero();
  bad[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve_pose_sample(f.model, data, f.gs.home, Vector6::Zero(), Vector6::Zero(), bad, Vector6::Zero()),
            PkmStatus::non_finite_input);
  Pose nan_pose = f.gs.home;
  nan_pose.r.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve_pose_sample(f.model, data, nan_pose, Vector6::Zero(), Vector6::Zero(), Vector6::Zero(),
                              Vector6::Zero()),
            PkmStatus::non_finite_input);
}

TEST(Pkm, LargeUnlimitedMotionIsStillSolvedConsistently) {
  // without stroke limits a UPS limb reaches any pose with nonzero leg length: a far pose is
  // either solved (consistently: loop closed) or rejected with a status, never silent garbage
  Fixture f;
  PkmData data(f.model);
  TaskDerivatives x = TaskDerivatives::Zero();
  x(0, 0) = 5.0;
  const PkmStatus st = solve_task_sample(f.model, data, x);
  if (st == PkmStatus::ok) {
    for (int l = 0; l < 6; ++l) EXPECT_LE(pose_error(data.limb[l].C[5], data.C_p), 1e-10);
    EXPECT_TRUE(data.u.allFinite());
  } else {
    EXPECT_GE(data.failed_limb, -1);
  }
  std::printf("[info] 5 m translation without stroke limits: status '%s', actuation condition %.3g\n",
              to_string(st), data.actuation_condition);
}

}  // namespace
}  // namespace seapkm_test
