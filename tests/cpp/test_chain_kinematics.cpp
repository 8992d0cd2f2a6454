// Serial-chain kinematics on seeded random chains (1..10 joints, mixed R/P, random axes and points,
// some massless bodies, some with a tip frame): forward kinematics against the product of
// exponentials, body twists and their derivatives against finite differences in time along
// smooth joint trajectories, the terminal Jacobian against finite differences in q, and its time
// derivatives against finite differences of J.
#include "test_helpers.hpp"

namespace seapkm_test {
namespace {

using namespace seapkm;

constexpr int kChains = 30;

ChainSpec chain_for(int i) {
  Rng rng(1000 + i);
  return random_chain_spec(rng, 1 + i % 10, 0.25, i % 3 == 2);
}

// Stack of body twists (or a derivative) of all bodies: [6n]
VectorXd stack(const std::vector<Vector6>& v) {
  VectorXd s(6 * v.size());
  for (size_t k = 0; k < v.size(); ++k) s.segment<6>(6 * k) = v[k];
  return s;
}

// Full kinematics of a chain at time t along a trajectory, into `data`.
void kinematics_at(const ChainModel& model, ChainData& data, const JointTrajectory& traj, double t,
                   bool gravity = false) {
  const VectorXd q = traj(0, t), dq = traj(1, t), d2q = traj(2, t), d3q = traj(3, t), d4q = traj(4, t);
  forward_kinematics(model, data, q);
  twist_derivatives(model, data, dq, d2q, d3q, d4q, 3, gravity);
  terminal_jacobian(model, data);
  jacobian_derivatives(model, data, dq, d2q, d3q, 3);
}

TEST(ChainKinematics, ModelScrewsAreTheDefinitionFromTheSpecs) {
  for (int i = 0; i < kChains; ++i) {
    const ChainSpec spec = chain_for(i);
    const ChainModel model = spec.build();
    for (int k = 0; k < model.n; ++k) {
      EXPECT_LE((model.Y[k] - screw_from_spec(spec.joints[k])).cwiseAbs().maxCoeff(), 1e-15)  // ulps
          << "chain " << i << " joint " << k;
      // body-fixed screw X = Ad_A^-1 Y, and B = A_{k-1}^-1 A_k
      EXPECT_LE((model.X[k] - Ad_inv(model.A[k]) * model.Y[k]).cwiseAbs().maxCoeff(), 1e-14);
      const Pose Aprev = k == 0 ? Pose() : model.A[k - 1];
      EXPECT_LE(pose_error(Aprev * model.B[k], model.A[k]), 1e-14);
    }
  }
}

TEST(ChainKinematics, ForwardKinematicsEqualsProductOfExponentials) {
  // composition of n <= 10 poses with |r| up to ~4 m: ulps of n |r|; 1e-13
  Worst w_expm("FK vs prod expm(hat(Y_i) q_i) A_k (Taylor, long double)", 1e-13);
  Worst w_rod("FK vs prod of rotations about lines / translations", 1e-13);
  for (int i = 0; i < kChains; ++i) {
    const ChainSpec spec = chain_for(i);
    const ChainModel model = spec.build();
    ChainData data(model);
    Rng rng(2000 + i);
    for (int s = 0; s < 20; ++s) {
      VectorXd q(model.n);
      for (int k = 0; k < model.n; ++k) q[k] = s == 0 ? 0.0 : rng.uniform(-2.0, 2.0);
      forward_kinematics(model, data, q);
      Matrix4L P = Matrix4L::Identity();
      Pose Pr;
      for (int k = 0; k < model.n; ++k) {
        P = P * expm_taylor_ld((hat4(model.Y[k]) * q[k]).cast<long double>());
        const Vector3 e = spec.joints[k].axis.normalized();
        Pr = Pr * joint_motion_reference(spec.joints[k].type, e, spec.joints[k].point, q[k]);
        const Pose Cref = pose_from_matrix((P * pose_matrix(model.A[k]).cast<long double>()).cast<double>());
        w_expm.add(pose_error(data.C[k], Cref), [&] { return (Describe() << "chain " << i << " body " << k).str(); });
        w_rod.add(pose_error(data.C[k], Pr * model.A[k]), [&] { return (Describe() << "chain " << i << " body " << k).str(); });
        // C_rel is the pose of body k in body k-1
        const Pose Cprev = k == 0 ? Pose() : data.C[k - 1];
        EXPECT_LE(pose_error(Cprev * data.C_rel[k], data.C[k]), 1e-13);
      }
      if (s == 0) {
        for (int k = 0; k < model.n; ++k) EXPECT_LE(pose_error(data.C[k], model.A[k]), 1e-15);  // home
      }
    }
  }
}

TEST(ChainKinematics, PrismaticJointTranslatesTheBody) {
  const Vector3 e = Vector3(1.0, 2.0, -2.0) / 3.0;
  std::vector<JointSpec> joints(2);
  joints[0].type = JointType::prismatic, joints[0].axis = 3.0 * e;  // normalised by the model
  joints[1].type = JointType::revolute, joints[1].axis = Vector3::UnitZ(), joints[1].point = Vector3(0.1, 0.2, 0.3);
  const ChainModel model(joints, std::vector<BodySpec>(2), Vector3::Zero());
  ChainData data(model);
  VectorXd q(2);
  q << 0.7, 0.0;
  forward_kinematics(model, data, q);
  EXPECT_LE((data.C[0].r - (model.A[0].r + 0.7 * e)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((data.C[0].R - Matrix3::Identity()).cwiseAbs().maxCoeff(), 0.0);
  // the revolute joint's axis went along with it
  EXPECT_LE((data.C[1].r - (model.A[1].r + 0.7 * e)).cwiseAbs().maxCoeff(), 1e-15);
}

// Fourth-order central differences with h = 1e-3 along trajectories with |dq| <~ 1.2 rad/s:
// truncation h^4 |f^(5)| / 30 and rounding eps |f| / h are both ~1e-12 relative; the derivatives
// of a 10-joint chain grow with the order, so errors are measured relative to max(1, |ref|) and
// the tolerance is 1e-8 (four orders above the observed errors, well below any formula error).
constexpr double kH = 1e-3;
constexpr double kFdTol = 1e-8;

TEST(ChainKinematics, TwistDerivativesMatchFiniteDifferencesInTime) {
  Worst wV("V  vs C^-1 dC/dt (FD of the pose)", kFdTol), wdV("dV vs FD of V", kFdTol),
      wd2V("d2V vs FD of dV", kFdTol), wd3V("d3V vs FD of d2V", kFdTol);
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData data(model), tmp(model);
    Rng rng(3000 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    for (double t : {0.3, 1.1, 2.7}) {
      kinematics_at(model, data, traj, t);
      for (int k = 0; k < model.n; ++k) {
        const Matrix4 dC = central_diff(
            [&](double s) -> Matrix4 {
              forward_kinematics(model, tmp, traj(0, s));
              return pose_matrix(tmp.C[k]);
            },
            t, kH);
        const Vector6 Vfd = vee4(pose_matrix(data.C[k]).inverse() * dC);
        wV.add(rel_err(data.V[k], Vfd), [&] { return (Describe() << "chain " << i << " body " << k << " t " << t).str(); });
      }
      auto fd_of = [&](int order) {
        return central_diff(
            [&](double s) -> VectorXd {
              kinematics_at(model, tmp, traj, s);
              return stack(order == 0 ? tmp.V : order == 1 ? tmp.dV : tmp.d2V);
            },
            t, kH);
      };
      wdV.add(rel_err(stack(data.dV), fd_of(0)), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
      wd2V.add(rel_err(stack(data.d2V), fd_of(1)), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
      wd3V.add(rel_err(stack(data.d3V), fd_of(2)), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
    }
  }
}

TEST(ChainKinematics, GravityIsAUniformlyAcceleratingBase) {
  // With include_gravity the base is given the apparent acceleration (0; -g) at the current instant
  // (V_0 = 0, dV_0 = (0; -g), d2V_0 = d3V_0 = 0): by the equivalence principle the chain then moves
  // like the gravity-free chain on a base translating with V_0(s) = (0; -g (s - t)). Body k's
  // absolute twist is V_k(s) + (s - t) G_k(s) with G_k = Ad_{C_k}^-1 (0; -g) = (0; -R_k^T g), so at
  // s = t:  dV(g) = dV + G,  d2V(g) = d2V + 2 dG/dt,  d3V(g) = d3V + 3 d2G/dt2.
  // (This is what makes the backward pass give the time derivatives of Q with gravity.)
  Worst w0("dV(g) - dV(0) - G", 1e-13),  // the same sums, gravity added: rounding
      w1("d2V(g) - d2V(0) - 2 FD(G)", kFdTol),
      w2("d3V(g) - d3V(0) - 3 FD^2(G)", 1e-6);  // nested FD: rounding eps |G| / h^2 ~ 1e-9
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData dg(model), d0(model), tmp(model);
    Rng rng(3500 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    const double t = 0.8;
    kinematics_at(model, dg, traj, t, true);
    kinematics_at(model, d0, traj, t, false);
    auto G = [&](double s) -> VectorXd {
      forward_kinematics(model, tmp, traj(0, s));
      VectorXd g = VectorXd::Zero(6 * model.n);
      for (int k = 0; k < model.n; ++k) g.segment<3>(6 * k + 3) = -(tmp.C[k].R.transpose() * model.gravity);
      return g;
    };
    w0.add(rel_err(stack(dg.dV) - stack(d0.dV), G(t)), [&] { return (Describe() << "chain " << i).str(); });
    const VectorXd dG = central_diff(G, t, kH);
    w1.add(rel_err(stack(dg.d2V) - stack(d0.d2V), VectorXd(2.0 * dG)), [&] { return (Describe() << "chain " << i).str(); });
    const VectorXd d2G = central_diff([&](double s) -> VectorXd { return central_diff(G, s, kH); }, t, kH);
    w2.add(rel_err(stack(dg.d3V) - stack(d0.d3V), VectorXd(3.0 * d2G)), [&] { return (Describe() << "chain " << i).str(); });
    // velocities do not see gravity
    EXPECT_EQ(rel_err(stack(dg.V), stack(d0.V)), 0.0);
  }
}

TEST(ChainKinematics, TerminalJacobianMatchesFiniteDifferencesInQ) {
  Worst wJ("J vs C_n^-1 dC_n/dq_i (FD in q)", kFdTol), wVJ("V_n vs J dq", 1e-13);  // same sums reordered
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData data(model), tmp(model);
    Rng rng(4000 + i);
    for (int s = 0; s < 5; ++s) {
      VectorXd q(model.n), dq(model.n);
      for (int k = 0; k < model.n; ++k) q[k] = rng.uniform(-2.0, 2.0), dq[k] = rng.uniform(-1.0, 1.0);
      forward_kinematics(model, data, q);
      terminal_jacobian(model, data);
      const Matrix4 Cn_inv = pose_matrix(data.C[model.n - 1]).inverse();
      for (int j = 0; j < model.n; ++j) {
        const Matrix4 dC = central_diff(
            [&](double x) -> Matrix4 {
              VectorXd qq = q;
              qq[j] = x;
              forward_kinematics(model, tmp, qq);
              return pose_matrix(tmp.C[model.n - 1]);
            },
            q[j], kH);
        const Vector6 col = data.J.col(j);
        wJ.add(rel_err(col, vee4(Cn_inv * dC)), [&] { return (Describe() << "chain " << i << " column " << j).str(); });
      }
      const VectorXd zero = VectorXd::Zero(model.n);
      twist_derivatives(model, data, dq, zero, zero, zero, 0, false);
      const Vector6 Jdq = data.J * dq;
      wVJ.add(rel_err(data.V[model.n - 1], Jdq), [&] { return (Describe() << "chain " << i).str(); });
    }
  }
}

TEST(ChainKinematics, JacobianDerivativesMatchFiniteDifferencesInTime) {
  Worst wdJ("dJ vs FD of J", kFdTol), wd2J("d2J vs FD of dJ", kFdTol), wd3J("d3J vs FD of d2J", kFdTol);
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData data(model), tmp(model);
    Rng rng(5000 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    for (double t : {0.4, 1.9}) {
      kinematics_at(model, data, traj, t);
      auto fd_of = [&](int order) -> Matrix6X {
        return central_diff(
            [&](double s) -> Matrix6X {
              kinematics_at(model, tmp, traj, s);
              return order == 0 ? tmp.J : order == 1 ? tmp.dJ : tmp.d2J;
            },
            t, kH);
      };
      wdJ.add(rel_err(data.dJ, fd_of(0)), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
      wd2J.add(rel_err(data.d2J, fd_of(1)), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
      wd3J.add(rel_err(data.d3J, fd_of(2)), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
    }
  }
}

TEST(ChainKinematics, TerminalTwistDerivativesEqualJacobianExpansion) {
  // dV_n = dJ dq + J d2q, d2V_n = d2J dq + 2 dJ d2q + J d3q, d3V_n = d3J dq + 3 d2J d2q + 3 dJ d3q + J d4q
  // (no gravity): two independent recursions must agree to rounding (relative 1e-12)
  Worst w("terminal dV, d2V, d3V vs Jacobian expansion", 1e-12);
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData data(model);
    Rng rng(5500 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    const double t = 1.3;
    kinematics_at(model, data, traj, t);
    const VectorXd dq = traj(1, t), d2q = traj(2, t), d3q = traj(3, t), d4q = traj(4, t);
    const int n = model.n - 1;
    const Vector6 e1 = data.dJ * dq + data.J * d2q;
    const Vector6 e2 = data.d2J * dq + 2.0 * data.dJ * d2q + data.J * d3q;
    const Vector6 e3 = data.d3J * dq + 3.0 * data.d2J * d2q + 3.0 * data.dJ * d3q + data.J * d4q;
    w.add(rel_err(data.dV[n], e1), [&] { return (Describe() << "chain " << i).str(); });
    w.add(rel_err(data.d2V[n], e2), [&] { return (Describe() << "chain " << i).str(); });
    w.add(rel_err(data.d3V[n], e3), [&] { return (Describe() << "chain " << i).str(); });
  }
}

TEST(ChainKinematics, LowerOrdersDoNotReadHigherInputs) {
  // documented: inputs beyond `order` are not read; NaN there must not leak into the results
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData full(model), part(model);
    Rng rng(5800 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    const double t = 0.6;
    kinematics_at(model, full, traj, t, true);
    const VectorXd q = traj(0, t), dq = traj(1, t), d2q = traj(2, t), d3q = traj(3, t);
    const VectorXd bad = VectorXd::Constant(model.n, nan);
    forward_kinematics(model, part, q);
    twist_derivatives(model, part, dq, d2q, bad, bad, 1, true);
    EXPECT_EQ(rel_err(stack(part.V), stack(full.V)), 0.0) << "chain " << i;
    EXPECT_EQ(rel_err(stack(part.dV), stack(full.dV)), 0.0) << "chain " << i;
    twist_derivatives(model, part, dq, d2q, d3q, bad, 2, true);
    EXPECT_EQ(rel_err(stack(part.d2V), stack(full.d2V)), 0.0) << "chain " << i;
    terminal_jacobian(model, part);
    jacobian_derivatives(model, part, dq, bad, bad, 1);
    EXPECT_EQ(rel_err(part.dJ, full.dJ), 0.0) << "chain " << i;
    jacobian_derivatives(model, part, dq, d2q, bad, 2);
    EXPECT_EQ(rel_err(part.d2J, full.d2J), 0.0) << "chain " << i;
  }
}

}  // namespace
}  // namespace seapkm_test
