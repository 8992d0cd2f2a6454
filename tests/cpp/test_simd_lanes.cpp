// The six U-P-S limbs of a hexapod as SIMD lanes (seapkm/algorithm/simd.hpp, cpp/src/ups_lanes*):
// every lane kernel this CPU supports against the scalar per-limb route on seeded random 6-UPS
// models over whole trajectories, the lane-wise atan2 against std::atan2, the failures (which the
// lanes hand to the scalar route) and which models take the lanes. The other test files run with
// the default path (the widest the CPU has), so their reference checks cover the lanes too.
#include <cstring>
#include <functional>

#include "../../cpp/src/ups_lanes.hpp"
#include "seapkm/algorithm/limb_inverse_kinematics.hpp"
#include "seapkm/algorithm/simd.hpp"
#include "simd_paths.hpp"
#include "test_helpers.hpp"

namespace seapkm_test {
namespace {

using namespace seapkm;

using test::SimdPathGuard;
using test::scalar_then_lane_paths;
using test::supported_lane_paths;

// A seeded random 6-UPS: anchors in pairs around two circles (the hexapod anchor layout, pair
// angles 120 k +- half-gap), random S axes, masses, centres of mass and SEA parameters. With
// perpendicular_u the U axes are perpendicular (the second IK branch then comes from the first,
// UpsGeometry::u_mirror); the S axes, columns of a rotation, always are.
GoughStewart random_hexapod(Rng& rng, bool perpendicular_u = false) {
  GoughStewart gs;
  gs.home = Pose(Eigen::AngleAxisd(rng.uniform(-0.3, 0.3), Vector3::UnitZ()).toRotationMatrix(),
                 Vector3(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(0.4, 0.6)));
  const double deg = kPi / 180.0;
  const double rb = rng.uniform(0.25, 0.35), rp = rng.uniform(0.12, 0.2);
  const double gap_b = rng.uniform(10, 30), gap_p = rng.uniform(30, 50), rot = rng.uniform(-20, 20);
  gs.S_axes = rng.rotation();
  for (int i = 0; i < 6; ++i) {
    const int k = i / 2;
    const double sgn = (i % 2 == 0) ? -1.0 : 1.0;
    const double ab = (120.0 * k + sgn * gap_b + rng.uniform(-3, 3)) * deg;
    const double ap = (120.0 * k + rot + sgn * gap_p + rng.uniform(-3, 3)) * deg;
    gs.b[i] = Vector3(rb * std::cos(ab), rb * std::sin(ab), rng.uniform(-0.02, 0.02));
    gs.p[i] = Vector3(rp * std::cos(ap), rp * std::sin(ap), rng.uniform(-0.02, 0.02));
    const Vector3 s = gs.home.R * gs.p[i] + gs.home.r;
    const Vector3 d = (s - gs.b[i]).normalized();
    gs.d[i] = d;
    // U axes: a random pair normal to the leg (not necessarily orthogonal to each other)
    const Vector3 u1 = d.cross(rng.unit_vector()).normalized();
    const double u_angle = rng.uniform(1.2, 1.9);
    const Vector3 u2 = Eigen::AngleAxisd(perpendicular_u ? kPi / 2 : u_angle, d).toRotationMatrix() * u1;
    LimbSpec limb;
    limb.actuated = 2;
    limb.joints.resize(6);
    auto& J = limb.joints;
    J[0].type = JointType::revolute, J[0].axis = u1, J[0].point = gs.b[i];
    J[1].type = JointType::revolute, J[1].axis = u2, J[1].point = gs.b[i];
    J[2].type = JointType::prismatic, J[2].point = gs.b[i];
    J[2].axis = rng.bernoulli(0.5) ? d : Vector3(-d);
    for (int a = 0; a < 3; ++a) {
      J[3 + a].type = JointType::revolute;
      J[3 + a].axis = gs.S_axes.col(a);
      J[3 + a].point = s;
    }
    limb.bodies.resize(6);
    const double mc = rng.uniform(0.5, 1.5), mr = rng.uniform(0.2, 0.6);
    limb.bodies[1].mass = mc;
    limb.bodies[1].com = gs.b[i] + rng.uniform(0.1, 0.2) * d + rng.vec(-0.01, 0.01);
    limb.bodies[1].inertia = cylinder_inertia(mc, 0.03, 0.3, d);
    limb.bodies[2].mass = mr;
    limb.bodies[2].com = s - rng.uniform(0.1, 0.2) * d + rng.vec(-0.01, 0.01);
    limb.bodies[2].inertia = cylinder_inertia(mr, 0.01, 0.3, d);
    limb.attach = gs.p[i];
    gs.limbs.push_back(limb);
    ActuatorSpec act;
    act.stiffness = rng.uniform(2e4, 8e4);
    act.motor_inertia = rng.uniform(20, 60);
    act.motor_damping = rng.uniform(0, 30);
    gs.actuators.push_back(act);
  }
  gs.platform.home = gs.home;
  gs.platform.mass = rng.uniform(5, 15);
  gs.platform.com = rng.vec(-0.03, 0.03);
  gs.platform.inertia = Vector3(rng.uniform(0.1, 0.2), rng.uniform(0.1, 0.2), rng.uniform(0.15, 0.25)).asDiagonal();
  return gs;
}

// Everything a full sample returns, one row per sample.
struct TrajectoryRun {
  std::vector<Eigen::VectorXd> rows;
  std::vector<double> act_cond;
};

Eigen::VectorXd outputs(const PkmData& d) {
  Eigen::VectorXd r(6 * 13 + 6 * 6 * 6 + 6);
  int o = 0;
  for (const auto* v : {&d.u, &d.du, &d.d2u, &d.tau, &d.qm, &d.dqm, &d.d2qm, &d.theta, &d.dtheta, &d.d2theta}) {
    r.segment(o, 6) = *v;
    o += 6;
  }
  for (const Matrix6X* m : {&d.q, &d.dq, &d.d2q, &d.d3q, &d.d4q}) {
    r.segment(o, 36) = Eigen::Map<const Eigen::VectorXd>(m->data(), 36);
    o += 36;
  }
  for (int l = 0; l < 6; ++l) {
    r.segment(o, 6) = d.limb[l].Q;
    o += 6;
  }
  r.segment(o, 6) = d.limb_condition;
  o += 6;
  r.segment(o, 18) << d.b, d.db, d.d2b;
  o += 18;
  return r.head(o);
}

TrajectoryRun solve_trajectory(const PkmModel& model, const TaskTrajectory& traj, int n, double dt) {
  TrajectoryRun run;
  PkmData data(model);
  for (int i = 0; i < n; ++i) {
    const PkmStatus s = solve_task_sample(model, data, traj(i * dt));
    EXPECT_EQ(s, PkmStatus::ok) << to_string(s) << " at sample " << i;
    if (s != PkmStatus::ok) break;
    run.rows.push_back(outputs(data));
    run.act_cond.push_back(data.actuation_condition);
  }
  return run;
}

// Per output block (u, du, d2u, tau, ..., q, dq, .., d4q, Q, limb condition, b..): max over the
// trajectory of |a - b| / max over the trajectory of |b|, the measure of docs/performance.md.
struct BlockError {
  const char* name;
  int begin, size;
};
const BlockError kBlocks[] = {{"u", 0, 6},       {"du", 6, 6},     {"d2u", 12, 6},    {"tau", 18, 6},
                              {"qm", 24, 6},     {"dqm", 30, 6},   {"d2qm", 36, 6},   {"theta", 42, 6},
                              {"dtheta", 48, 6}, {"d2theta", 54, 6}, {"q", 60, 36},   {"dq", 96, 36},
                              {"d2q", 132, 36},  {"d3q", 168, 36}, {"d4q", 204, 36},  {"Q", 240, 36},
                              {"limb_condition", 276, 6},          {"b", 282, 18}};

double block_error(const TrajectoryRun& a, const TrajectoryRun& b, const BlockError& blk, double* worst_cond) {
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < b.rows.size(); ++i) {
    const double e = (a.rows[i].segment(blk.begin, blk.size) - b.rows[i].segment(blk.begin, blk.size)).cwiseAbs().maxCoeff();
    if (e > num) {
      num = e;
      *worst_cond = b.act_cond[i];
    }
    den = std::max(den, b.rows[i].segment(blk.begin, blk.size).cwiseAbs().maxCoeff());
  }
  return num / den;
}

TEST(SimdLanes, EveryCompiledPathAgreesWithTheScalarRouteOnRandomHexapods) {
  SimdPathGuard guard;
  const std::vector<SimdPath> paths = supported_lane_paths();
  ASSERT_FALSE(paths.empty());
  double worst = 0.0;
  for (int seed = 0; seed < 6; ++seed) {
    Rng rng(1300 + seed);
    const bool perpendicular_u = seed >= 3;  // both U branch routes, each against the scalar one
    const GoughStewart gs = random_hexapod(rng, perpendicular_u);
    const PkmModel model = gs.model();
    ASSERT_TRUE(uses_simd_lanes(model)) << "seed " << seed;
    ASSERT_EQ(model.lane_model->u_mirror, perpendicular_u ? 1 : 0) << "seed " << seed;
    ASSERT_EQ(model.lane_model->s_mirror, 1) << "seed " << seed;
    const TaskTrajectory traj(rng, 1.0, 3.0);
    ASSERT_TRUE(set_simd_path(SimdPath::scalar));
    const TrajectoryRun ref = solve_trajectory(model, traj, 400, 0.01);
    ASSERT_EQ(ref.rows.size(), 400u);
    for (SimdPath p : paths) {
      ASSERT_TRUE(set_simd_path(p));
      const TrajectoryRun run = solve_trajectory(model, traj, 400, 0.01);
      ASSERT_EQ(run.rows.size(), ref.rows.size());
      double largest = 0.0;
      for (const BlockError& blk : kBlocks) {
        double cond = 0.0;
        const double e = block_error(run, ref, blk, &cond);
        // the two routes round differently (other summation orders, FMA, the lanes' atan2 and
        // cos/sin from the closed form's pairs), and A u = b amplifies that by up to cond(A)
        // (measured worst on these seeds: 8.8e-15, theta = the leg-length change, a difference of
        // two lengths near 0.5 m, relative to a stroke of a few cm)
        const double tol = 2e-14;
        EXPECT_LE(e, tol) << to_string(p) << " seed " << seed << " " << blk.name << " (cond A " << cond << ")";
        worst = std::max(worst, e / tol);
        largest = std::max(largest, e);
      }
      // the lanes really ran (a sample they hand to the scalar route would agree bitwise)
      EXPECT_GT(largest, 0.0) << to_string(p) << " seed " << seed;
    }
  }
  std::printf("worst error / tolerance over all paths, models and outputs: %.3g\n", worst);
}

// The second IK branch of each two-axis subproblem from the first (t + pi, phi - t, t + psi;
// docs/theory.md section 4) against solving both, on the scalar route and on every lane path:
// poses along random trajectories, warm starts at random (so either branch is the nearest).
PkmModel without_mirror_branches(const PkmModel& model) {
  PkmModel m = model;
  for (UpsGeometry& g : m.ups) g.u_mirror = g.s_mirror = false;
  auto lanes_copy = std::make_shared<lanes::LaneModel>(*model.lane_model);
  lanes_copy->u_mirror = lanes_copy->s_mirror = 0;
  m.lane_model = lanes_copy;
  return m;
}

TEST(SimdLanes, SecondBranchFromTheFirstEqualsSolvingBoth) {
  double worst = 0.0;
  int switched = 0, poses = 0;
  for (int seed = 0; seed < 4; ++seed) {
    Rng rng(5100 + seed);
    const GoughStewart gs = random_hexapod(rng, true);
    const PkmModel model = gs.model();
    for (int l = 0; l < 6; ++l) {
      ASSERT_TRUE(model.ups[l].u_mirror && model.ups[l].s_mirror) << "seed " << seed << " limb " << l;
    }
    const PkmModel both = without_mirror_branches(model);
    const TaskTrajectory traj(rng, 1.0, 3.0);
    for (int i = 0; i < 200; ++i) {
      const Pose C_p = task_pose_reference(model.platform_home, traj(0.01 * i).col(0));
      for (int l = 0; l < 6; ++l) {
        Vector6 first = Vector6::Zero();
        for (int w = 0; w < 2; ++w) {
          const Vector6 q_near = rng.vec6(-kPi, kPi);
          Vector6 q_mirror, q_both;
          ASSERT_TRUE(ups_position_ik(model.limbs[l], model.ups[l], model.platform_home, C_p, q_near, q_mirror));
          ASSERT_TRUE(ups_position_ik(both.limbs[l], both.ups[l], both.platform_home, C_p, q_near, q_both));
          // the same branch, equal to rounding: the angles reach 2 pi (ulp 8.9e-16), and each
          // route's atan2, the sums t + pi, phi - t and the S's third angle (which carries the
          // first two) round on their own; measured 5.4e-15 over these poses
          worst = std::max(worst, (q_mirror - q_both).cwiseAbs().maxCoeff());
          if (w == 0) first = q_mirror;
          else if (std::abs(std::remainder(q_mirror[0] - first[0], 2 * kPi)) > 1.0) ++switched;
          ++poses;
        }
      }
    }
  }
  EXPECT_LE(worst, 1e-14);
  EXPECT_GT(switched, poses / 8) << "the random warm starts should pick both branches";
  std::printf("largest joint difference %.3g over %d limb poses, %d of them on both branches\n", worst, poses, switched);
}

TEST(SimdLanes, SecondBranchFromTheFirstAgreesOnEveryLanePath) {
  SimdPathGuard guard;
  Rng rng(5200);
  const GoughStewart gs = random_hexapod(rng, true);
  const PkmModel model = gs.model();
  const PkmModel both = without_mirror_branches(model);
  const TaskTrajectory traj(rng, 1.0, 3.0);
  for (SimdPath p : scalar_then_lane_paths()) {
    ASSERT_TRUE(set_simd_path(p));
    const TrajectoryRun a = solve_trajectory(model, traj, 300, 0.01), b = solve_trajectory(both, traj, 300, 0.01);
    ASSERT_EQ(a.rows.size(), b.rows.size());
    for (const BlockError& blk : kBlocks) {
      double cond = 0.0;
      // the angles differ by the rounding of t + pi against atan2; A u = b amplifies it by cond(A)
      EXPECT_LE(block_error(a, b, blk, &cond), 2e-14) << to_string(p) << " " << blk.name << " (cond A " << cond << ")";
    }
  }
}

TEST(SimdLanes, EveryPathIsDeterministic) {
  // the same sample from the same warm start gives the same bits on every lane path
  SimdPathGuard guard;
  Rng rng(77);
  const GoughStewart gs = random_hexapod(rng);
  const PkmModel model = gs.model();
  const TaskTrajectory traj(rng);
  for (SimdPath p : supported_lane_paths()) {
    ASSERT_TRUE(set_simd_path(p));
    PkmData a(model), b(model);
    for (int i = 0; i < 50; ++i) {
      ASSERT_EQ(solve_task_sample(model, a, traj(0.02 * i)), PkmStatus::ok);
      ASSERT_EQ(solve_task_sample(model, b, traj(0.02 * i)), PkmStatus::ok);
      const Eigen::VectorXd oa = outputs(a), ob = outputs(b);
      ASSERT_EQ(std::memcmp(oa.data(), ob.data(), sizeof(double) * oa.size()), 0) << to_string(p) << " sample " << i;
    }
  }
}

TEST(SimdLanes, LaneAtan2IsWithinThreeUlpOfStdAtan2) {
  Rng rng(5);
  const int n = 200000;
  std::vector<double> y(n), x(n), r(n);
  for (int i = 0; i < n; ++i) {
    const int kind = i % 8;
    const double a = rng.uniform(-1.0, 1.0), b = rng.uniform(-1.0, 1.0);
    const double s = std::pow(10.0, rng.uniform(-12.0, 12.0));
    y[i] = kind == 0 ? a * s : a;
    x[i] = kind == 1 ? b * s : b;
    if (kind == 2) x[i] = 0.0;
    if (kind == 3) y[i] = 0.0;
    if (kind == 4) y[i] = -0.0, x[i] = -std::abs(b);
    if (kind == 5) y[i] = x[i] * (1.0 + 1e-16 * a);  // near the octant boundary |y| = |x|
    if (kind == 6) y[i] = x[i] * std::tan(kPi / 16 * (1.0 + 1e-9 * a));  // near the reduction thresholds
    if (kind == 7) y[i] = x[i] * std::tan(3 * kPi / 16 * (1.0 + 1e-9 * a));
  }
  y[0] = 0.0, x[0] = 0.0;
  y[8] = -0.0, x[8] = 0.0;
  using Fn = void (*)(const double*, const double*, double*, int) noexcept;
  std::vector<std::pair<SimdPath, Fn>> fns = {{SimdPath::generic, &lanes::atan2_generic}};
#if defined(__x86_64__)
  fns.push_back({SimdPath::avx2, &lanes::atan2_avx2});
  fns.push_back({SimdPath::avx512, &lanes::atan2_avx512});
#endif
  for (const auto& [path, fn] : fns) {
    if (!simd_path_supported(path)) continue;
    fn(y.data(), x.data(), r.data(), n);
    double worst_ulp = 0.0;
    int worst_i = 0;
    for (int i = 0; i < n; ++i) {
      const double ref = std::atan2(y[i], x[i]);
      ASSERT_EQ(std::signbit(r[i]), std::signbit(ref)) << to_string(path) << " atan2(" << y[i] << ", " << x[i] << ")";
      const double ulp = std::abs(std::nextafter(ref, INFINITY) - ref);
      const double e = ref == 0.0 ? (r[i] == 0.0 ? 0.0 : INFINITY) : std::abs(r[i] - ref) / ulp;
      if (e > worst_ulp) worst_ulp = e, worst_i = i;
    }
    EXPECT_LE(worst_ulp, 3.0) << to_string(path) << " at atan2(" << y[worst_i] << ", " << x[worst_i] << ")";
    std::printf("%s atan2: worst %.2f ulp\n", to_string(path), worst_ulp);
  }
}

TEST(SimdLanes, OnlyHexapodsOfSixUpsLimbsTakeTheLanes) {
  EXPECT_TRUE(uses_simd_lanes(make_gough_stewart().model()));
  GoughStewartOptions tilted;
  tilted.prismatic_tilt = 0.05;  // not U-P-S: Newton, scalar route
  EXPECT_FALSE(uses_simd_lanes(make_gough_stewart(tilted).model()));
  GoughStewartOptions lumped;
  lumped.lump_platform_into_limb0 = true;  // limb 0's tip body has mass: other structure than the rest
  EXPECT_FALSE(uses_simd_lanes(make_gough_stewart(lumped).model()));
}

// The same failing samples through every path: the lanes hand them to the scalar route, so the
// status and the diagnostics are the scalar route's.
TEST(SimdLanes, FailuresReportTheSameDiagnosticsOnEveryPath) {
  SimdPathGuard guard;
  GoughStewartOptions opt;
  opt.stroke_lower = -0.05, opt.stroke_upper = 0.05;
  const GoughStewart gs = make_gough_stewart(opt);
  const PkmModel model = gs.model();
  using Case = std::function<PkmStatus(PkmData&)>;
  std::vector<Case> cases;
  cases.push_back([&](PkmData& d) {  // beyond the stroke: joint_limit
    TaskDerivatives x = TaskDerivatives::Zero();
    x(2, 0) = 0.2;
    return solve_task_sample(model, d, x);
  });
  cases.push_back([&](PkmData& d) {  // S centre 3 on its U centre: unreachable
    PkmOptions o;
    o.check_joint_limits = false;
    const Pose C(gs.home.R, gs.home.r + (gs.b[3] - gs.home.act(gs.p[3])));
    const Vector6 z = Vector6::Zero();
    return solve_pose_sample(model, d, C, z, z, z, z, o);
  });
  cases.push_back([&](PkmData& d) {  // every limb above a condition threshold of 1: limb_singular
    PkmOptions strict;
    strict.max_condition = 1.0;
    return solve_task_sample(model, d, TaskDerivatives::Zero(), strict);
  });
  cases.push_back([&](PkmData& d) {  // a valid sample after nothing
    TaskDerivatives x = TaskDerivatives::Zero();
    x(1, 1) = 0.1;
    return solve_task_sample(model, d, x);
  });
  const std::vector<SimdPath> paths = scalar_then_lane_paths();
  for (size_t c = 0; c < cases.size(); ++c) {
    PkmStatus ref_status = PkmStatus::ok;
    int ref_limb = -2, ref_joint = -2;
    double ref_value = 0.0;
    for (SimdPath p : paths) {
      ASSERT_TRUE(set_simd_path(p));
      PkmData data(model);
      const PkmStatus s = cases[c](data);
      if (p == SimdPath::scalar) {
        ref_status = s, ref_limb = data.failed_limb, ref_joint = data.failed_joint, ref_value = data.failed_value;
        continue;
      }
      EXPECT_EQ(s, ref_status) << "case " << c << " " << to_string(p);
      EXPECT_EQ(data.failed_limb, ref_limb) << "case " << c << " " << to_string(p);
      EXPECT_EQ(data.failed_joint, ref_joint) << "case " << c << " " << to_string(p);
      EXPECT_EQ(data.failed_value, ref_value) << "case " << c << " " << to_string(p);
    }
    const PkmStatus expected[] = {PkmStatus::joint_limit, PkmStatus::unreachable, PkmStatus::limb_singular,
                                  PkmStatus::ok};
    EXPECT_EQ(ref_status, expected[c]) << "case " << c << ": " << to_string(ref_status);
  }
}

TEST(SimdLanes, DefaultPathIsTheWidestSupportedOrTheEnvironmentsChoice) {
  const char* env = std::getenv("SEAPKM_SIMD");
  if (env == nullptr) {
    SimdPath best = SimdPath::generic;
    for (SimdPath p : {SimdPath::avx2, SimdPath::avx512})
      if (simd_path_supported(p)) best = p;
    EXPECT_EQ(simd_path(), best);
  } else {
    const std::string e(env);
    if (e == "scalar") EXPECT_EQ(simd_path(), SimdPath::scalar);
    if ((e == "generic" || e == "sse2")) EXPECT_EQ(simd_path(), SimdPath::generic);
  }
  EXPECT_TRUE(simd_path_supported(SimdPath::scalar));
  EXPECT_TRUE(simd_path_supported(SimdPath::generic));
}

}  // namespace
}  // namespace seapkm_test
