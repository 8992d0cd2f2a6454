// The general PKM solver (docs/theory.md section 9) on a planar 3-RRR, a five-bar, a Delta and a
// redundant 4-RRR, and the hexapod's two routes (twist space and task space) against each other.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "general_models.hpp"
#include "seapkm/seapkm.hpp"

namespace seapkm_test {
namespace {

using namespace seapkm;

double max_abs(const ActuatorVector& v) { return v.cwiseAbs().maxCoeff(); }

TEST(GeneralPkm, ModelsHaveTheirDimensions) {
  const int task[4] = {3, 2, 3, 3}, actuators[4] = {3, 2, 3, 4};
  const auto models = general_models();
  for (size_t i = 0; i < models.size(); ++i) {
    const PkmModel m = models[i].model();
    EXPECT_EQ(m.task_dof, task[i]) << models[i].name;
    EXPECT_EQ(m.n_actuators, actuators[i]) << models[i].name;
    EXPECT_FALSE(m.twist_space_square) << models[i].name;
    EXPECT_EQ(m.redundant, i == 3) << models[i].name;
    // the five-bar's pin may turn about itself: reported, allowed because it moves no mass
    EXPECT_EQ(m.massless_free_directions.size(), i == 1 ? 1u : 0u) << models[i].name;
  }
}

// 5-point central differences in time of u and du (h = 1e-4): roundoff ~1e-12 / h relative and
// truncation h^4 |u^(5)| / 30 ~ 1e-14 for these sinusoids; tolerance 1e-7 relative.
TEST(GeneralPkm, DerivativesOfUMatchFiniteDifferences) {
  for (const GeneralModel& g : general_models()) {
    const PkmModel model = g.model();
    PkmData data(model);
    Rng rng(321);
    const GeneralTrajectory traj(g, rng);
    const double h = 1e-4;
    for (double t : {0.1, 0.43, 0.77}) {
      ActuatorVector u[5], du[5];
      for (int k = 0; k < 5; ++k) {
        ASSERT_EQ(solve_task_sample(model, data, traj(t + (k - 2) * h)), PkmStatus::ok) << g.name;
        u[k] = data.u;
        du[k] = data.du;
      }
      ASSERT_EQ(solve_task_sample(model, data, traj(t)), PkmStatus::ok);
      const ActuatorVector fd_du = (u[0] - 8.0 * u[1] + 8.0 * u[3] - u[4]) / (12.0 * h);
      const ActuatorVector fd_d2u = (du[0] - 8.0 * du[1] + 8.0 * du[3] - du[4]) / (12.0 * h);
      EXPECT_LE((data.du - fd_du).cwiseAbs().maxCoeff(), 1e-7 * max_abs(fd_du)) << g.name << " t = " << t;
      EXPECT_LE((data.d2u - fd_d2u).cwiseAbs().maxCoeff(), 1e-7 * max_abs(fd_d2u)) << g.name << " t = " << t;
    }
  }
}

// The hexapod goes through A u = b in twist space; forcing the general task-space route (H^T A u =
// H^T b with the task chain's H, dH, d2H) must give the same u, du, d2u to rounding (both solve
// well-conditioned 6 x 6 systems: ~1e-14 relative measured; tolerance 1e-11).
TEST(GeneralPkm, HexapodTwistSpaceAndTaskSpaceRoutesAgree) {
  const PkmModel fast = make_gough_stewart().model();
  PkmModel general = fast;
  ASSERT_TRUE(fast.twist_space_square);
  general.twist_space_square = false;
  PkmData df(fast), dg(general);
  Rng rng(99);
  const TaskTrajectory traj(rng);
  for (int i = 0; i < 50; ++i) {
    const TaskDerivatives x = traj(0.02 * i);
    ASSERT_EQ(solve_task_sample(fast, df, x), PkmStatus::ok);
    ASSERT_EQ(solve_task_sample(general, dg, x), PkmStatus::ok);
    EXPECT_LE((df.u - dg.u).cwiseAbs().maxCoeff(), 1e-11 * max_abs(df.u)) << i;
    EXPECT_LE((df.du - dg.du).cwiseAbs().maxCoeff(), 1e-11 * max_abs(df.du)) << i;
    EXPECT_LE((df.d2u - dg.d2u).cwiseAbs().maxCoeff(), 1e-11 * max_abs(df.d2u)) << i;
    EXPECT_LE((df.tau - dg.tau).cwiseAbs().maxCoeff(), 1e-11 * max_abs(df.tau)) << i;
  }
}

// Redundant 4-RRR: J_IK^T u = b, and u is the weighted minimum-norm solution: W u is orthogonal
// to the null space of J_IK^T (the KKT condition).
TEST(GeneralPkm, RedundantUIsTheWeightedMinimumNormSolution) {
  const GeneralModel g = make_planar_nrrr(4, {1.0, 2.0, 0.5, 4.0});
  const PkmModel model = g.model();
  PkmData data(model);
  Rng rng(5);
  const GeneralTrajectory traj(g, rng);
  for (double t : {0.0, 0.3, 0.9}) {
    ASSERT_EQ(solve_task_sample(model, data, traj(t)), PkmStatus::ok);
    const Eigen::MatrixXd JT = data.JIK_T;
    const Eigen::VectorXd u = data.u, b = data.b_task;
    EXPECT_LE((JT * u - b).cwiseAbs().maxCoeff(), 1e-12 * JT.cwiseAbs().maxCoeff() * u.cwiseAbs().maxCoeff());
    const Eigen::MatrixXd null = Eigen::FullPivLU<Eigen::MatrixXd>(JT).kernel();
    ASSERT_EQ(null.cols(), 1);
    const Eigen::VectorXd Wu = model.actuator_weights.cwiseProduct(data.u);
    EXPECT_LE(std::abs(null.col(0).dot(Wu)), 1e-12 * Wu.norm()) << "t = " << t;
  }
}

// The pose route recovers the task coordinates and gives the task route's results; a pose lifted
// out of the plane is reported as inconsistent, naming the coordinate (z) and order 0.
TEST(GeneralPkm, PoseRouteMatchesTaskRouteAndRejectsMotionOutsideTheTask) {
  const GeneralModel g = make_planar_nrrr(3);
  const PkmModel model = g.model();
  PkmData dt(model), dp(model);
  Rng rng(8);
  const GeneralTrajectory traj(g, rng);
  ASSERT_EQ(solve_task_sample(model, dt, traj(0.4)), PkmStatus::ok);
  ASSERT_EQ(solve_pose_sample(model, dp, dt.C_p, dt.V_p, dt.dV_p, dt.d2V_p, dt.d3V_p), PkmStatus::ok);
  EXPECT_LE((dt.u - dp.u).cwiseAbs().maxCoeff(), 1e-10 * max_abs(dt.u));
  EXPECT_LE((dt.d2u - dp.d2u).cwiseAbs().maxCoeff(), 1e-9 * max_abs(dt.d2u));
  Pose lifted = dt.C_p;
  lifted.r.z() += 1e-4;
  EXPECT_EQ(solve_pose_sample(model, dp, lifted, dt.V_p, dt.dV_p, dt.d2V_p, dt.d3V_p), PkmStatus::inconsistent_motion);
  EXPECT_EQ(dp.failed_joint, 2);
  EXPECT_EQ(dp.failed_order, 0);
}

// A limb of fewer than 6 joints asked to follow a platform twist outside its range: the residual
// of its rate equation is reported (limb, order), not a least-squares answer.
TEST(GeneralPkm, LimbRateEquationOutsideItsRangeIsReported) {
  const GeneralModel g = make_planar_nrrr(3);
  PkmModel model = g.model();
  model.twist_space_square = false;
  PkmData data(model);
  Rng rng(8);
  const GeneralTrajectory traj(g, rng);
  ASSERT_EQ(solve_task_sample(model, data, traj(0.4)), PkmStatus::ok);
  Vector6 V = data.V_p;
  V[0] += 0.3;  // rotation about the platform's x axis: out of the plane
  data.V_p = V;
  EXPECT_EQ(actuator_forces(model, data, PkmOptions()), PkmStatus::inconsistent_motion);
  EXPECT_EQ(data.failed_limb, 0);
  EXPECT_EQ(data.failed_order, 1);
  EXPECT_GT(data.failed_value, 0.1);
}

// Version 2 of the text format carries the task, any actuated joints and the redundancy rule: a
// model written by hand and read back solves exactly like the model built in memory.
TEST(GeneralPkm, TextFormatVersion2ReadsTheGeneralModel) {
  const GeneralModel g = make_planar_nrrr(4, {1.0, 2.0, 0.5, 4.0});
  std::ostringstream s;
  s.precision(17);
  auto m3 = [&](const Matrix3& M) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s << ' ' << M(i, j);
  };
  auto v3 = [&](const Vector3& v) { s << ' ' << v.x() << ' ' << v.y() << ' ' << v.z(); };
  s << "seapkm_model 2\ngravity";
  v3(g.gravity);
  s << "\nplatform_home";
  m3(g.platform.home.R);
  v3(g.platform.home.r);
  s << "\nplatform_body " << g.platform.mass;
  v3(g.platform.com);
  m3(g.platform.inertia);
  s << "\ntask " << g.platform.task.size();
  for (int k : g.platform.task) s << ' ' << k;
  s << "\nlimbs " << g.limbs.size() << '\n';
  for (const LimbSpec& l : g.limbs) {
    s << "limb " << l.name << ' ' << l.actuated_joints.size();
    for (int k : l.actuated_joints) s << ' ' << k;
    s << ' ' << l.joints.size() << " 0\n";
    for (const JointSpec& j : l.joints) {
      s << " joint revolute";
      v3(j.axis);
      v3(j.point);
      s << " -inf inf\n";
    }
    for (const BodySpec& b : l.bodies) {
      s << " body " << b.mass;
      v3(b.com);
      m3(b.inertia);
      s << '\n';
    }
  }
  s << "actuators " << g.actuators.size() << '\n';
  for (const ActuatorSpec& a : g.actuators)
    s << "actuator " << a.stiffness << ' ' << a.motor_inertia << ' ' << a.motor_damping << '\n';
  s << "redundancy minimum-norm 4 1 2 0.5 4\n";
  const std::string path = testing::TempDir() + "seapkm_general_model.txt";
  std::ofstream(path) << s.str();
  const PkmModel read = read_model_text(path).build();
  const PkmModel built = g.model();
  PkmData dr(read), db(built);
  Rng rng(3);
  const GeneralTrajectory traj(g, rng);
  ASSERT_EQ(solve_task_sample(read, dr, traj(0.2)), PkmStatus::ok);
  ASSERT_EQ(solve_task_sample(built, db, traj(0.2)), PkmStatus::ok);
  EXPECT_EQ(read.task_dof, 3);
  EXPECT_TRUE(read.redundant);
  EXPECT_LE((dr.d2u - db.d2u).cwiseAbs().maxCoeff(), 1e-13 * max_abs(db.d2u));
  std::remove(path.c_str());
}

TEST(GeneralPkm, TopologyErrorsNameTheCulprit) {
  auto message = [](const GeneralModel& g) {
    try {
      g.model();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  GeneralModel fb = make_five_bar();
  fb.platform.mass = 0.1;
  fb.platform.inertia = 1e-5 * Matrix3::Identity();
  EXPECT_NE(message(fb).find("platform.task: the limbs leave the platform free to rotate"), std::string::npos)
      << message(fb);
  GeneralModel under = make_planar_nrrr(3);
  under.limbs[2].actuated_joints.clear();
  under.actuators.pop_back();
  EXPECT_NE(message(under).find("under-actuated"), std::string::npos) << message(under);
  GeneralModel z = make_five_bar();
  z.platform.task = {0, 2};
  EXPECT_NE(message(z).find("cannot follow task coordinate 'z'"), std::string::npos) << message(z);
  GeneralModel red = make_planar_nrrr(4);
  red.redundancy = RedundancySpec();
  EXPECT_NE(message(red).find("redundancy: minimum-norm"), std::string::npos) << message(red);
}

}  // namespace
}  // namespace seapkm_test
