// Serial-chain inverse dynamics and its time derivatives (inverse_dynamics_dt) on seeded random
// chains, against: an independent Lagrangian model (mass matrix and energies from first principles,
// derivatives by finite differences), finite differences of Q and dQ in time, the power balance
// Q . dq = dE/dt, the static gravity load, and the tip-wrench map Q = J^T W.
#include "test_helpers.hpp"

namespace seapkm_test {
namespace {

using namespace seapkm;

constexpr int kChains = 30;
constexpr double kH = 1e-3;  // fourth-order stencil: truncation and rounding both ~1e-12 relative

ChainSpec chain_for(int i, bool gravity = true) {
  Rng rng(7000 + i);
  ChainSpec s = random_chain_spec(rng, 1 + i % 10, 0.25, i % 3 == 1);
  if (!gravity) s.gravity.setZero();
  return s;
}

// ------------------------------------------------------------------------------------------------
// Independent rigid-body model of the chain, from the specs only (world coordinates):
//   body j moves with T_j(q) = prod_{i<=j} (rotation about the line of joint i | translation),
//   its world screw S_i(q) moves with the joints before it; Jacobians of the COM velocity and the
//   angular velocity give the mass matrix M(q); T = 1/2 dq^T M dq, U = -sum m g . c.
struct ReferenceChain {
  const ChainSpec& spec;
  int n;
  explicit ReferenceChain(const ChainSpec& s) : spec(s), n(static_cast<int>(s.joints.size())) {}

  std::vector<Pose> motions(const VectorXd& q) const {
    std::vector<Pose> T(n);
    Pose P;
    for (int i = 0; i < n; ++i) {
      const JointSpec& j = spec.joints[i];
      P = P * joint_motion_reference(j.type, j.axis.normalized(), j.point, q[i]);
      T[i] = P;
    }
    return T;
  }
  // current axis direction and point of joint i (moved by the joints before it)
  void axis(const std::vector<Pose>& T, int i, Vector3& e, Vector3& p) const {
    const Pose pre = i == 0 ? Pose() : T[i - 1];
    e = pre.R * spec.joints[i].axis.normalized();
    p = pre.R * spec.joints[i].point + pre.r;
  }
  Vector3 com(const std::vector<Pose>& T, int j) const { return T[j].R * spec.bodies[j].com + T[j].r; }

  Eigen::MatrixXd mass_matrix(const VectorXd& q) const {
    const std::vector<Pose> T = motions(q);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    for (int j = 0; j < n; ++j) {
      const BodySpec& b = spec.bodies[j];
      if (b.mass == 0.0) continue;
      const Vector3 c = com(T, j);
      Eigen::MatrixXd Jw = Eigen::MatrixXd::Zero(3, n), Jv = Eigen::MatrixXd::Zero(3, n);
      for (int i = 0; i <= j; ++i) {
        Vector3 e, p;
        axis(T, i, e, p);
        if (spec.joints[i].type == JointType::revolute) {
          Jw.col(i) = e;
          Jv.col(i) = e.cross(c - p);
        } else {
          Jv.col(i) = e;
        }
      }
      const Matrix3 Iw = T[j].R * b.inertia * T[j].R.transpose();
      M += b.mass * Jv.transpose() * Jv + Jw.transpose() * Iw * Jw;
    }
    return M;
  }
  double kinetic(const VectorXd& q, const VectorXd& dq) const { return 0.5 * dq.dot(mass_matrix(q) * dq); }
  double potential(const VectorXd& q) const {
    const std::vector<Pose> T = motions(q);
    double U = 0.0;
    for (int j = 0; j < n; ++j) U -= spec.bodies[j].mass * spec.gravity.dot(com(T, j));
    return U;
  }
  // static gravity load: the joint forces holding the chain at rest against gravity
  VectorXd gravity_load(const VectorXd& q) const {
    const std::vector<Pose> T = motions(q);
    VectorXd Q = VectorXd::Zero(n);
    for (int k = 0; k < n; ++k) {
      Vector3 e, p;
      axis(T, k, e, p);
      for (int j = k; j < n; ++j) {
        const Vector3 f = spec.bodies[j].mass * spec.gravity;
        if (spec.joints[k].type == JointType::revolute)
          Q[k] -= e.dot((com(T, j) - p).cross(f));  // moment of m g about the joint axis
        else
          Q[k] -= e.dot(f);  // force of m g along the joint axis
      }
    }
    return Q;
  }
};

void dynamics_at(const ChainModel& model, ChainData& data, const JointTrajectory& traj, double t,
                 const TipWrench& tip = TipWrench()) {
  inverse_dynamics_dt(model, data, traj(0, t), traj(1, t), traj(2, t), traj(3, t), traj(4, t), tip);
}

TEST(ChainDynamics, InverseDynamicsSatisfiesLagrangeEquations) {
  // Q = d/dt (M(q) dq) - dT/dq + dU/dq with every derivative by fourth-order FD (h = 1e-3) of the
  // independent model: FD errors ~1e-11 relative to |Q|; tolerance 1e-8
  Worst w("Q vs Lagrange equations of the reference model", 1e-8);
  for (int i = 0; i < kChains; ++i) {
    const ChainSpec spec = chain_for(i);
    const ChainModel model = spec.build();
    const ReferenceChain ref(spec);
    ChainData data(model);
    Rng rng(7100 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    for (double t : {0.2, 1.7}) {
      dynamics_at(model, data, traj, t);
      const VectorXd q = traj(0, t), dq = traj(1, t);
      VectorXd Qref = central_diff([&](double s) -> VectorXd { return ref.mass_matrix(traj(0, s)) * traj(1, s); }, t, kH);
      for (int k = 0; k < model.n; ++k) {
        auto at = [&](double x) {
          VectorXd qq = q;
          qq[k] = x;
          return qq;
        };
        const Eigen::Matrix<double, 1, 1> dT =
            central_diff([&](double x) { return Eigen::Matrix<double, 1, 1>(ref.kinetic(at(x), dq)); }, q[k], kH);
        const Eigen::Matrix<double, 1, 1> dU =
            central_diff([&](double x) { return Eigen::Matrix<double, 1, 1>(ref.potential(at(x))); }, q[k], kH);
        Qref[k] += -dT[0] + dU[0];
      }
      w.add(rel_err(data.Q, Qref), [&] { return (Describe() << "chain " << i << " t " << t << "\n Q    " << data.Q.transpose()
                                                << "\n Qref " << Qref.transpose()).str(); });
    }
  }
}

TEST(ChainDynamics, DQMatchesFiniteDifferenceOfQ) {
  Worst w1("dQ vs FD of Q", 1e-8), w2("d2Q vs FD of dQ", 1e-8);  // FD errors ~1e-11 relative
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData data(model), tmp(model);
    Rng rng(7200 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    for (double t : {0.5, 2.2}) {
      dynamics_at(model, data, traj, t);
      const VectorXd fdQ = central_diff([&](double s) -> VectorXd { dynamics_at(model, tmp, traj, s); return tmp.Q; }, t, kH);
      const VectorXd fddQ = central_diff([&](double s) -> VectorXd { dynamics_at(model, tmp, traj, s); return tmp.dQ; }, t, kH);
      w1.add(rel_err(data.dQ, fdQ), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
      w2.add(rel_err(data.d2Q, fddQ), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
    }
  }
}

TEST(ChainDynamics, PowerBalanceQdqEqualsRateOfTotalEnergy) {
  // E = sum (kinetic + potential) of all bodies from their poses and twists (not the backward
  // pass); dE/dt by fourth-order FD: ~1e-11 relative to max(1, |dE/dt|); tolerance 1e-8
  Worst w("Q . dq vs dE/dt", 1e-8);
  for (int i = 0; i < kChains; ++i) {
    const ChainSpec spec = chain_for(i);
    const ChainModel model = spec.build();
    ChainData data(model), tmp(model);
    Rng rng(7300 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    auto energy = [&](double s) {
      const VectorXd q = traj(0, s), dq = traj(1, s), z = VectorXd::Zero(model.n);
      forward_kinematics(model, tmp, q);
      twist_derivatives(model, tmp, dq, z, z, z, 0, false);
      double E = 0.0;
      for (int k = 0; k < model.n; ++k) E += body_energy(spec.bodies[k], model.A[k], tmp.C[k], tmp.V[k], spec.gravity);
      return Eigen::Matrix<double, 1, 1>(E);
    };
    for (double t : {0.1, 0.9, 3.3}) {
      dynamics_at(model, data, traj, t);
      const double P = data.Q.dot(traj(1, t));
      w.add(rel_err_scalar(P, central_diff(energy, t, kH)[0]), [&] { return (Describe() << "chain " << i << " t " << t).str(); });
    }
  }
}

TEST(ChainDynamics, StaticsEqualsGravityLoad) {
  // a few sums of products of O(10) numbers: 1e-12 relative
  Worst w("Q at rest vs independent gravity load", 1e-12);
  for (int i = 0; i < kChains; ++i) {
    const ChainSpec spec = chain_for(i);
    const ChainModel model = spec.build();
    const ReferenceChain ref(spec);
    ChainData data(model);
    Rng rng(7400 + i);
    const VectorXd z = VectorXd::Zero(model.n);
    for (int s = 0; s < 5; ++s) {
      VectorXd q(model.n);
      for (int k = 0; k < model.n; ++k) q[k] = rng.uniform(-2.0, 2.0);
      inverse_dynamics_dt(model, data, q, z, z, z, z);
      w.add(rel_err(data.Q, ref.gravity_load(q)), [&] { return (Describe() << "chain " << i << "\n Q   " << data.Q.transpose()
                                                                << "\n ref " << ref.gravity_load(q).transpose()).str(); });
      // at rest with no jerk the load is constant in time
      EXPECT_LE(data.dQ.cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE(data.d2Q.cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(ChainDynamics, TipWrenchMapsThroughJacobianTranspose) {
  // zero gravity, at rest, constant tip wrench: Q = J^T W_tip (ulps of |J| |W|: 1e-13 relative)
  Worst w("Q vs J^T W_tip (rest, no gravity)", 1e-13);
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i, false).build();
    ChainData data(model);
    Rng rng(7500 + i);
    const VectorXd z = VectorXd::Zero(model.n);
    for (int s = 0; s < 5; ++s) {
      VectorXd q(model.n);
      for (int k = 0; k < model.n; ++k) q[k] = rng.uniform(-2.0, 2.0);
      TipWrench tip;
      tip.W = rng.vec6(-10.0, 10.0);
      inverse_dynamics_dt(model, data, q, z, z, z, z, tip);
      terminal_jacobian(model, data);
      const VectorXd JtW = data.J.transpose() * tip.W;
      w.add(rel_err(data.Q, JtW), [&] { return (Describe() << "chain " << i).str(); });
      EXPECT_LE(data.dQ.cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE(data.d2Q.cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(ChainDynamics, TimeVaryingTipWrenchDerivatives) {
  // Linearity of the backward pass: Q(tip) - Q(0) = J^T W, dQ(tip) - dQ(0) = dJ^T W + J^T dW,
  // d2Q(tip) - d2Q(0) = d2J^T W + 2 dJ^T dW + J^T d2W (rounding: 1e-12 relative); and dQ, d2Q
  // against FD in time with W(t) = W0 + W1 sin(2t) (FD: 1e-8)
  Worst wa("Q, dQ, d2Q tip-wrench parts vs J, dJ, d2J expansion", 1e-12);
  Worst wf("dQ, d2Q with moving tip wrench vs FD", 1e-8);
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData data(model), free(model), tmp(model);
    Rng rng(7600 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    const Vector6 W0 = rng.vec6(-5.0, 5.0), W1 = rng.vec6(-5.0, 5.0);
    auto tip_at = [&](double s) {
      TipWrench tip;
      tip.W = W0 + W1 * std::sin(2.0 * s);
      tip.dW = 2.0 * W1 * std::cos(2.0 * s);
      tip.d2W = -4.0 * W1 * std::sin(2.0 * s);
      return tip;
    };
    const double t = 0.7;
    const TipWrench tip = tip_at(t);
    dynamics_at(model, data, traj, t, tip);
    dynamics_at(model, free, traj, t);
    terminal_jacobian(model, free);
    jacobian_derivatives(model, free, traj(1, t), traj(2, t), traj(3, t), 2);
    const VectorXd e0 = free.J.transpose() * tip.W;
    const VectorXd e1 = free.dJ.transpose() * tip.W + free.J.transpose() * tip.dW;
    const VectorXd e2 = free.d2J.transpose() * tip.W + 2.0 * free.dJ.transpose() * tip.dW + free.J.transpose() * tip.d2W;
    wa.add(rel_err(VectorXd(data.Q - free.Q), e0), [&] { return (Describe() << "chain " << i).str(); });
    wa.add(rel_err(VectorXd(data.dQ - free.dQ), e1), [&] { return (Describe() << "chain " << i).str(); });
    wa.add(rel_err(VectorXd(data.d2Q - free.d2Q), e2), [&] { return (Describe() << "chain " << i).str(); });
    const VectorXd fdQ =
        central_diff([&](double s) -> VectorXd { dynamics_at(model, tmp, traj, s, tip_at(s)); return tmp.Q; }, t, kH);
    const VectorXd fddQ =
        central_diff([&](double s) -> VectorXd { dynamics_at(model, tmp, traj, s, tip_at(s)); return tmp.dQ; }, t, kH);
    wf.add(rel_err(data.dQ, fdQ), [&] { return (Describe() << "chain " << i).str(); });
    wf.add(rel_err(data.d2Q, fddQ), [&] { return (Describe() << "chain " << i).str(); });
  }
}

TEST(ChainDynamics, BackwardPassOrdersAreConsistent) {
  // order 0 and 1 give the same Q (and dQ) as the full pass and do not read higher inputs
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < kChains; ++i) {
    const ChainModel model = chain_for(i).build();
    ChainData full(model), part(model);
    Rng rng(7700 + i);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    const double t = 1.2;
    dynamics_at(model, full, traj, t);
    const VectorXd bad = VectorXd::Constant(model.n, nan);
    forward_kinematics(model, part, traj(0, t));
    twist_derivatives(model, part, traj(1, t), traj(2, t), bad, bad, 1, true);
    inverse_dynamics_backward(model, part, traj(1, t), bad, TipWrench(), 0);
    EXPECT_EQ(rel_err(part.Q, full.Q), 0.0) << "chain " << i;
    twist_derivatives(model, part, traj(1, t), traj(2, t), traj(3, t), bad, 2, true);
    inverse_dynamics_backward(model, part, traj(1, t), bad, TipWrench(), 1);
    EXPECT_EQ(rel_err(part.Q, full.Q), 0.0) << "chain " << i;
    EXPECT_EQ(rel_err(part.dQ, full.dQ), 0.0) << "chain " << i;
  }
}

TEST(ChainDynamics, MasslessChainNeedsNoForce) {
  Rng rng(7800);
  ChainSpec spec = random_chain_spec(rng, 7, 1.0);  // every body massless
  const ChainModel model = spec.build();
  for (int k = 0; k < model.n; ++k) EXPECT_TRUE(model.massless(k));
  ChainData data(model);
  const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
  dynamics_at(model, data, traj, 0.4);
  EXPECT_EQ(data.Q.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(data.dQ.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(data.d2Q.cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace seapkm_test
