// The general limb lanes (cpp/src/chain_lanes*): every lane kernel this CPU supports against the
// scalar per-limb route on the shipped general models (examples/models), on the test builders'
// mechanisms with seeded random masses and on hexapods of six-joint limbs other than U-P-S, over
// trajectories, every output over
// whole trajectories; determinism; the failures (which the lanes hand to the scalar route, so the
// diagnostics are the scalar route's); and which models take these lanes.
#include <functional>

#include "../../cpp/src/chain_lanes_glue.hpp"
#include "general_models.hpp"
#include "simd_paths.hpp"
#include "seapkm/algorithm/simd.hpp"
#include "seapkm/io/model_yaml.hpp"

namespace seapkm_test {
namespace {

using namespace seapkm;

const std::string kModelDir = std::string(SEAPKM_SOURCE_DIR) + "/examples/models/";
const char* const kShipped[] = {"planar_3rrr", "delta_3ruu", "five_bar", "planar_4rrr_redundant"};

using test::SimdPathGuard;
using test::scalar_then_lane_paths;
using test::supported_lane_paths;

// A small sinusoid in every task coordinate of the model (reachable around home on the shipped
// models: 1 cm and 0.05 rad amplitudes).
TaskTrajectory small_motion(const PkmModel& model, Rng& rng, double scale = 1.0) {
  TaskTrajectory t;
  for (int k = 0; k < 6; ++k) {
    t.amp[k] = 0.0;
    t.w[k] = rng.uniform(2.0, 5.0);
    t.phi[k] = rng.uniform(-kPi, kPi);
  }
  for (int i = 0; i < model.task_dof; ++i)
    t.amp[i] = scale * rng.uniform(0.7, 1.0) * (model.task_axes[i] < 3 ? 0.01 : 0.05);
  return t;
}

// Named output blocks of one sample, concatenated (the measure of docs/performance.md is taken
// per block: max over the trajectory of |a - b| / max over the trajectory of |b|).
struct Block {
  std::string name;
  Eigen::VectorXd v;
};
std::vector<Block> sample_outputs(const PkmModel& model, const PkmData& d) {
  std::vector<Block> r;
  const char* an[] = {"u", "du", "d2u", "tau", "qm", "dqm", "d2qm", "theta", "dtheta", "d2theta"};
  const ActuatorVector* av[] = {&d.u, &d.du, &d.d2u, &d.tau, &d.qm, &d.dqm, &d.d2qm, &d.theta, &d.dtheta, &d.d2theta};
  for (int i = 0; i < 10; ++i) r.push_back({an[i], *av[i]});
  const char* qn[] = {"q", "dq", "d2q", "d3q", "d4q"};
  const Matrix6X* qv[] = {&d.q, &d.dq, &d.d2q, &d.d3q, &d.d4q};
  for (int i = 0; i < 5; ++i) r.push_back({qn[i], Eigen::Map<const Eigen::VectorXd>(qv[i]->data(), qv[i]->size())});
  for (int l = 0; l < model.L; ++l) {
    const std::string s = std::to_string(l);
    r.push_back({"Q" + s, d.limb[l].Q});
    r.push_back({"dQ" + s, d.limb[l].dQ});
    r.push_back({"d2Q" + s, d.limb[l].d2Q});
    r.push_back({"J+" + s, Eigen::Map<const Eigen::VectorXd>(d.limb_J_inv[l].data(), 36)});
    for (int k = 0; k < model.limb_dynamic_bodies[l]; ++k)  // the twists of the bodies with mass
      r.push_back({"V" + s + "." + std::to_string(k), d.limb[l].V[k]});
  }
  r.push_back({"limb_condition", d.limb_condition});
  r.push_back({"b", d.b});
  r.push_back({"db", d.db});
  r.push_back({"d2b", d.d2b});
  r.push_back({"A", Eigen::Map<const Eigen::VectorXd>(d.A.data(), d.A.size())});
  r.push_back({"dA", Eigen::Map<const Eigen::VectorXd>(d.dA.data(), d.dA.size())});
  r.push_back({"d2A", Eigen::Map<const Eigen::VectorXd>(d.d2A.data(), d.d2A.size())});
  return r;
}

std::vector<std::vector<Block>> run(const PkmModel& model, const TaskTrajectory& traj, int n, double dt, bool full) {
  std::vector<std::vector<Block>> rows;
  PkmData data(model);
  for (int i = 0; i < n; ++i) {
    const PkmStatus s =
        full ? solve_task_sample(model, data, traj(i * dt)) : solve_task_sample_u(model, data, traj(i * dt));
    EXPECT_EQ(s, PkmStatus::ok) << to_string(s) << " at sample " << i;
    if (s != PkmStatus::ok) break;
    rows.push_back(sample_outputs(model, data));
  }
  return rows;
}

// worst block error of `a` against the reference `b`; its name in *which
double worst_block_error(const std::vector<std::vector<Block>>& a, const std::vector<std::vector<Block>>& b,
                         std::string* which) {
  double worst = 0.0;
  for (size_t k = 0; k < b[0].size(); ++k) {
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < b.size(); ++i) {
      num = std::max(num, (a[i][k].v - b[i][k].v).cwiseAbs().maxCoeff());
      den = std::max(den, b[i][k].v.cwiseAbs().maxCoeff());
    }
    const double e = den > 0.0 ? num / den : num;
    if (e > worst) worst = e, *which = b[0][k].name;
  }
  return worst;
}

std::vector<std::pair<std::string, PkmModel>> test_models() {
  std::vector<std::pair<std::string, PkmModel>> m;
  for (const char* name : kShipped) m.emplace_back(name, read_model_yaml(kModelDir + name + ".yaml").model);
  // the test builders' mechanisms with seeded random masses, centres of mass and inertias per limb
  // (every lane sees other constants)
  for (int seed = 0; seed < 2; ++seed) {
    Rng rng(2600 + seed);
    for (GeneralModel g : general_models()) {
      for (LimbSpec& limb : g.limbs)
        for (BodySpec& b : limb.bodies)
          if (b.mass > 0.0) {
            const double f = rng.uniform(0.5, 2.0);
            b.mass *= f;
            b.inertia *= f;
            b.com += rng.vec(-0.01, 0.01);
          }
      m.emplace_back(g.name + " seed " + std::to_string(seed), g.model());
    }
  }
  // hexapods of six-joint limbs without the closed form (P axes tilted off the legs: Newton by
  // the square Jacobian), and with it in only some limbs (no U-P-S lanes then: mixed structures)
  GoughStewartOptions tilted;
  tilted.prismatic_tilt = 0.1;
  m.emplace_back("tilted-P hexapod", make_gough_stewart(tilted).model());
  {
    GoughStewart gs = make_gough_stewart();
    const GoughStewart gt = make_gough_stewart(tilted);
    for (int l = 0; l < 6; l += 2) gs.limbs[l] = gt.limbs[l];
    m.emplace_back("half-tilted hexapod", gs.model());
  }
  return m;
}

TEST(ChainLanes, EveryCompiledPathAgreesWithTheScalarRouteOnTheGeneralModels) {
  SimdPathGuard guard;
  const std::vector<SimdPath> paths = supported_lane_paths();
  ASSERT_FALSE(paths.empty());
  double worst = 0.0;
  std::string worst_where;
  int seed = 0;
  for (const auto& [name, model] : test_models()) {
    ASSERT_TRUE(uses_chain_lanes(model)) << name;
    Rng rng(3100 + seed++);
    const TaskTrajectory traj = small_motion(model, rng);
    for (bool full : {true, false}) {
      ASSERT_TRUE(set_simd_path(SimdPath::scalar));
      const auto ref = run(model, traj, 300, 0.01, full);
      ASSERT_EQ(ref.size(), 300u) << name;
      for (SimdPath p : paths) {
        ASSERT_TRUE(set_simd_path(p));
        const auto got = run(model, traj, 300, 0.01, full);
        ASSERT_EQ(got.size(), ref.size()) << name << " " << to_string(p);
        std::string which;
        const double e = worst_block_error(got, ref, &which);
        // Both routes solve the position IK by the same Gauss-Newton to a pose residual of at most
        // newton_tolerance = 1e-12, but from steps rounded differently (normal equations by
        // Cholesky in the lanes, the padded 6 x 6 inverse in the scalar route), so near that threshold one route may stop
        // an iteration earlier: q then differs by up to |J^+| 1e-12 (measured 7e-12 absolute, 5.3e-11
        // relative to the largest |q| of a 4-RRR limb) and every output inherits that (measured
        // <= 6e-12). Without such a sample the outputs differ by rounding only (<= 2e-13 measured:
        // other summation orders and FMA on AVX2 / AVX-512 in J^+ (the same QR in both routes)
        // and elsewhere, amplified by the actuation condition, up to 10^3 on the redundant 4-RRR).
        const double tol = 2e-10;
        EXPECT_LE(e, tol) << name << " " << to_string(p) << (full ? " full" : " u only") << ": " << which;
        EXPECT_GT(e, 0.0) << name << " " << to_string(p) << ": the lanes did not run";
        if (e > worst) worst = e, worst_where = name + " " + to_string(p) + " " + which;
      }
    }
  }
  std::printf("worst relative error over all paths, models and outputs: %.3g (%s)\n", worst, worst_where.c_str());
}

TEST(ChainLanes, EveryPathIsDeterministic) {
  SimdPathGuard guard;
  const PkmModel model = read_model_yaml(kModelDir + "planar_4rrr_redundant.yaml").model;
  Rng rng(91);
  const TaskTrajectory traj = small_motion(model, rng);
  for (SimdPath p : supported_lane_paths()) {
    ASSERT_TRUE(set_simd_path(p));
    const auto a = run(model, traj, 50, 0.01, true), b = run(model, traj, 50, 0.01, true);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i)
      for (size_t k = 0; k < a[i].size(); ++k)
        ASSERT_TRUE(a[i][k].v == b[i][k].v) << to_string(p) << " sample " << i << " " << a[i][k].name;
  }
}

TEST(ChainLanes, TrackedWarmStatesAreBitwiseThoseOfSolving) {
  // the threaded batch starts each chunk from track_limb_positions over the samples before it
  SimdPathGuard guard;
  GoughStewartOptions tilted;  // six-joint limbs: the scalar route's Newton inside the lanes
  tilted.prismatic_tilt = 0.1;
  const PkmModel models[2] = {read_model_yaml(kModelDir + "delta_3ruu.yaml").model, make_gough_stewart(tilted).model()};
  for (const PkmModel& model : models) {
    Rng rng(57);
    const TaskTrajectory traj = small_motion(model, rng);
    const std::vector<SimdPath> paths = scalar_then_lane_paths();
    for (SimdPath p : paths) {
      ASSERT_TRUE(set_simd_path(p));
      PkmData solved(model), tracked(model);
      for (int i = 0; i < 40; ++i) {
        ASSERT_EQ(solve_task_sample(model, solved, traj(i * 0.01)), PkmStatus::ok);
        ASSERT_EQ(track_limb_positions(model, tracked, traj(i * 0.01)), PkmStatus::ok);
        ASSERT_TRUE(solved.q == tracked.q) << to_string(p) << " L " << model.L << " sample " << i;
      }
    }
  }
}

TEST(ChainLanes, FailuresReportTheScalarRoutesDiagnosticsOnEveryPath) {
  SimdPathGuard guard;
  const PkmModel model = read_model_yaml(kModelDir + "planar_3rrr.yaml").model;
  const Vector6 z = Vector6::Zero();
  using Case = std::function<PkmStatus(PkmData&)>;
  std::vector<std::pair<PkmStatus, Case>> cases;
  cases.push_back({PkmStatus::limb_singular, [&](PkmData& d) {  // every limb above a condition of 1
                     PkmOptions strict;
                     strict.max_condition = 1.0;
                     return solve_task_sample(model, d, TaskDerivatives::Zero(), strict);
                   }});
  cases.push_back({PkmStatus::inconsistent_motion, [&](PkmData& d) {  // out of the plane, first order
                     Vector6 V = z;
                     V[5] = 0.1;
                     return solve_pose_sample(model, d, model.platform_home, V, z, z, z);
                   }});
  cases.push_back({PkmStatus::inconsistent_motion, [&](PkmData& d) {  // out of the plane, third order
                     Vector6 d2V = z;
                     d2V[0] = 0.3;
                     return solve_pose_sample(model, d, model.platform_home, z, z, d2V, z);
                   }});
  cases.push_back({PkmStatus::ik_not_converged, [&](PkmData& d) {  // far out of reach
                     TaskDerivatives x = TaskDerivatives::Zero();
                     x(0, 0) = 5.0;
                     return solve_task_sample(model, d, x);
                   }});
  cases.push_back({PkmStatus::ok, [&](PkmData& d) {  // a valid sample
                     TaskDerivatives x = TaskDerivatives::Zero();
                     x(1, 1) = 0.1;
                     return solve_task_sample(model, d, x);
                   }});
  const std::vector<SimdPath> paths = scalar_then_lane_paths();
  for (size_t c = 0; c < cases.size(); ++c) {
    PkmStatus ref_status = PkmStatus::ok;
    int ref_limb = -2, ref_joint = -2, ref_order = -2;
    double ref_value = 0.0;
    Matrix6X ref_q;
    for (SimdPath p : paths) {
      ASSERT_TRUE(set_simd_path(p));
      PkmData data(model);
      const PkmStatus s = cases[c].second(data);
      if (p == SimdPath::scalar) {
        ref_status = s, ref_limb = data.failed_limb, ref_joint = data.failed_joint, ref_order = data.failed_order;
        ref_value = data.failed_value, ref_q = data.q;
        continue;
      }
      EXPECT_EQ(s, ref_status) << "case " << c << " " << to_string(p);
      EXPECT_EQ(data.failed_limb, ref_limb) << "case " << c << " " << to_string(p);
      EXPECT_EQ(data.failed_joint, ref_joint) << "case " << c << " " << to_string(p);
      EXPECT_EQ(data.failed_order, ref_order) << "case " << c << " " << to_string(p);
      EXPECT_EQ(data.failed_value, ref_value) << "case " << c << " " << to_string(p);
      if (s != PkmStatus::ok) EXPECT_TRUE(data.q == ref_q) << "case " << c << " " << to_string(p) << ": warm start";
    }
    EXPECT_EQ(ref_status, cases[c].first) << "case " << c << ": " << to_string(ref_status);
  }
}

TEST(ChainLanes, EveryModelButTheUpsHexapodTakesTheseLanes) {
  for (const char* name : kShipped)
    EXPECT_TRUE(uses_chain_lanes(read_model_yaml(kModelDir + name + ".yaml").model)) << name;
  for (const GeneralModel& g : general_models()) EXPECT_TRUE(uses_chain_lanes(g.model())) << g.name;
  // the U-P-S hexapod has its own lanes; six-joint limbs of other kinds take these
  const PkmModel torso = read_model_yaml(kModelDir + "recupera_torso.yaml").model;
  EXPECT_TRUE(uses_simd_lanes(torso));
  EXPECT_FALSE(uses_chain_lanes(torso));
  GoughStewartOptions tilted;
  tilted.prismatic_tilt = 0.1;
  const PkmModel tilted_model = make_gough_stewart(tilted).model();
  EXPECT_FALSE(uses_simd_lanes(tilted_model));
  EXPECT_TRUE(uses_chain_lanes(tilted_model));
  // the planar 3-RRR's limbs share one group, the 4-RRR's four limbs too
  const PkmModel p4 = read_model_yaml(kModelDir + "planar_4rrr_redundant.yaml").model;
  ASSERT_NE(p4.chain_lane_model, nullptr);
  EXPECT_EQ(p4.chain_lane_model->n_groups, 1);
  EXPECT_EQ(p4.chain_lane_model->group[0].count, 4);
}

}  // namespace
}  // namespace seapkm_test
