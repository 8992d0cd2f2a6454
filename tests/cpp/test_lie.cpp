// Property tests of the Lie-group core (lie/se3.hpp, lie/adjoint.hpp, lie/inertia.hpp) against
// references computed independently: Rodrigues in long double, a Taylor-series 4x4 matrix
// exponential in long double, 4x4 conjugation and commutators, point-mass inertia.
#include <vector>

#include "test_helpers.hpp"

namespace seapkm_test {
namespace {

using namespace seapkm;

constexpr int kSamples = 500;

// Rotation angles on both sides of kSmallAngle = 1e-4 (where the coefficients switch to series),
// near pi (where log_so3 switches to the symmetric-part axis), and generic ones.
std::vector<double> test_angles(Rng& rng) {
  std::vector<double> a = {0.0,  1e-12, 1e-8, 0.5e-4, 0.99e-4, 1.01e-4, 2e-4, 1e-3,
                           1e-2, 0.5,   1.0,  2.0,    kPi - 1e-2, kPi - 1e-3 - 1e-7,
                           kPi - 1e-3 + 1e-7, kPi - 1e-4, kPi - 1e-6};
  for (int i = 0; i < 40; ++i) a.push_back(rng.uniform(0.0, kPi));
  return a;
}

double rotation_error(const Matrix3& A, const Matrix3& B) { return (A - B).cwiseAbs().maxCoeff(); }

TEST(Lie, ExpSo3MatchesLongDoubleRodrigues) {
  Rng rng(101);
  // exp_so3 is a handful of well-conditioned double operations on unit-size numbers: a few ulps
  Worst worst("exp_so3 vs long-double Rodrigues", 4e-15);
  for (double angle : test_angles(rng)) {
    for (int s = 0; s < 20; ++s) {
      const Vector3 w = rng.unit_vector() * angle;
      const double err = rotation_error(exp_so3(w), rodrigues_ld(w));
      worst.add(err, [&] { return (Describe() << "angle " << angle << " err " << err).str(); });
    }
  }
}

TEST(Lie, ExpSo3IsARotation) {
  Rng rng(102);
  Worst worst("exp_so3 orthonormality |R^T R - I|, det", 4e-15);  // rounding of unit-size products
  for (double angle : test_angles(rng)) {
    for (int s = 0; s < 10; ++s) {
      const Matrix3 R = exp_so3(rng.unit_vector() * angle);
      const double err = std::max((R.transpose() * R - Matrix3::Identity()).cwiseAbs().maxCoeff(),
                                  std::abs(R.determinant() - 1.0));
      worst.add(err, [&] { return (Describe() << "angle " << angle).str(); });
    }
  }
}

TEST(Lie, LogSo3InvertsExpSo3) {
  Rng rng(103);
  // log is well conditioned for angles in [0, pi): the rotation vector is determined to O(eps) by
  // R. Allow 1e-12 (a few thousand ulps) to cover the arccos of the trace near pi.
  Worst worst("log_so3(exp_so3(w)) - w", 1e-12);
  Worst wref("log_so3(Rodrigues_ld(w)) - w", 1e-12);
  for (double angle : test_angles(rng)) {
    for (int s = 0; s < 20; ++s) {
      const Vector3 w = rng.unit_vector() * angle;
      const Vector3 w2 = log_so3(exp_so3(w));
      const double err = (w2 - w).cwiseAbs().maxCoeff();
      worst.add(err, [&] { return (Describe() << "angle " << angle << " w " << w.transpose() << " log " << w2.transpose()).str(); });
      const double err_ref = (log_so3(rodrigues_ld(w)) - w).cwiseAbs().maxCoeff();
      wref.add(err_ref, [&] { return (Describe() << "angle " << angle).str(); });
    }
  }
}

TEST(Lie, LogSo3AtPiGivesAValidRotationVector) {
  // at exactly pi the sign of the axis is arbitrary, but exp(log R) must be R
  Rng rng(104);
  Worst worst("exp_so3(log_so3(R)) - R at angle pi", 1e-14);  // the axis is read from R + R^T
  for (int s = 0; s < 200; ++s) {
    const Vector3 e = rng.unit_vector();
    const Matrix3 R = 2.0 * e * e.transpose() - Matrix3::Identity();  // rotation by pi about e
    const Vector3 w = log_so3(R);
    // the angle of R is determined to O(eps) by R (e.g. atan2 of the skew and symmetric parts);
    // an arccos of the trace would resolve it only to sqrt(eps) ~ 1e-8 here
    EXPECT_NEAR(w.norm(), kPi, 1e-12);
    worst.add(rotation_error(rodrigues_ld(w), R));
  }
}

TEST(Lie, ExpSe3MatchesTaylorSeriesMatrixExponential) {
  Rng rng(105);
  // a correct double implementation is accurate to a few ulps of |X|; 1e-14 * (1 + |eta|)
  Worst worst("exp_se3 vs long-double Taylor expm (/(1+|eta|))", 1e-14);
  for (double angle : test_angles(rng)) {
    for (int s = 0; s < 20; ++s) {
      Vector6 X;
      X << rng.unit_vector() * angle, rng.vec(-2.0, 2.0);
      const Pose C = exp_se3(X);
      const Pose Cref = exp_se3_reference(X);
      const double err = pose_error(C, Cref) / (1.0 + X.tail<3>().norm());
      worst.add(err, [&] { return (Describe() << "angle " << angle << " err " << err).str(); });
    }
  }
}

TEST(Lie, LogSe3InvertsExpSe3) {
  Rng rng(106);
  // log_se3 = (log_so3, Jl^-1 r): well conditioned below pi; same budget as log_so3, relative
  // to (1 + |eta|)
  Worst worst("log_se3(exp_se3(X)) - X (/(1+|eta|))", 1e-12);
  Worst wref("log_se3(Taylor expm(X)) - X (/(1+|eta|))", 1e-12);
  for (double angle : test_angles(rng)) {
    for (int s = 0; s < 20; ++s) {
      Vector6 X;
      X << rng.unit_vector() * angle, rng.vec(-2.0, 2.0);
      const Vector6 X2 = log_se3(exp_se3(X));
      const double err = (X2 - X).cwiseAbs().maxCoeff() / (1.0 + X.tail<3>().norm());
      worst.add(err, [&] { return (Describe() << "angle " << angle << " X " << X.transpose() << " log " << X2.transpose()).str(); });
      const double err_ref = (log_se3(exp_se3_reference(X)) - X).cwiseAbs().maxCoeff() / (1.0 + X.tail<3>().norm());
      wref.add(err_ref, [&] { return (Describe() << "angle " << angle).str(); });
    }
  }
}

TEST(Lie, LeftJacobianTimesItsInverseIsIdentity) {
  Rng rng(107);
  // both are unit-size matrices for angles below pi: a few ulps if the coefficients are accurate
  Worst worst("Jl(w) Jl^-1(w) - I", 1e-13);
  for (double angle : test_angles(rng)) {
    if (angle > kPi - 1e-3) continue;  // Jl^-1 grows like 1/(pi - angle) close to 2 pi only
    for (int s = 0; s < 10; ++s) {
      const Vector3 w = rng.unit_vector() * angle;
      const double err = (left_jacobian_so3(w) * left_jacobian_inverse_so3(w) - Matrix3::Identity()).cwiseAbs().maxCoeff();
      worst.add(err, [&] { return (Describe() << "angle " << angle).str(); });
    }
  }
}

TEST(Lie, AdjointIsAHomomorphism) {
  Rng rng(110);
  Worst worst("Ad(T1 T2) - Ad(T1) Ad(T2)", 1e-14);  // products of unit-size numbers and |r| <= 2
  for (int s = 0; s < kSamples; ++s) {
    const Pose T1 = rng.pose(1.0), T2 = rng.pose(1.0);
    worst.add((Ad(T1 * T2) - Ad(T1) * Ad(T2)).cwiseAbs().maxCoeff());
  }
}

TEST(Lie, AdjointInverseIsInverseOfAdjoint) {
  Rng rng(111);
  Worst w1("Ad_inv(T) - Ad(T)^-1", 1e-13);          // LU inverse of a well-conditioned 6x6
  Worst w2("Ad_inv(T) - Ad(T.inverse())", 1e-14);   // same formula through two routes
  Worst w3("Ad_inv(T) Ad(T) - I", 1e-14);
  for (int s = 0; s < kSamples; ++s) {
    const Pose T = rng.pose(1.0);
    const Matrix6 inv = Ad(T).inverse();
    w1.add((Ad_inv(T) - inv).cwiseAbs().maxCoeff());
    w2.add((Ad_inv(T) - Ad(T.inverse())).cwiseAbs().maxCoeff());
    w3.add((Ad_inv(T) * Ad(T) - Matrix6::Identity()).cwiseAbs().maxCoeff());
  }
}

TEST(Lie, AdjointConjugatesHat) {
  // C hat(X) C^-1 = hat(Ad_C X): the definition of Ad, with 4x4 matrices
  Rng rng(112);
  Worst worst("C hat(X) C^-1 - hat(Ad_C X)", 1e-14);  // unit-size products
  for (int s = 0; s < kSamples; ++s) {
    const Pose C = rng.pose(1.0);
    const Vector6 X = rng.vec6(-1.0, 1.0);
    const Matrix4 lhs = pose_matrix(C) * hat4(X) * pose_matrix(C).inverse();
    worst.add((lhs - hat4(Ad(C) * X)).cwiseAbs().maxCoeff());
  }
}

TEST(Lie, AdjointConjugatesSmallAdjoint) {
  Rng rng(113);
  Worst worst("Ad(C) ad(V) Ad(C)^-1 - ad(Ad(C) V)", 1e-14);
  for (int s = 0; s < kSamples; ++s) {
    const Pose C = rng.pose(1.0);
    const Vector6 V = rng.vec6(-1.0, 1.0);
    const Matrix6 lhs = Ad(C) * ad(V) * Ad_inv(C);
    worst.add((lhs - ad(Ad(C) * V)).cwiseAbs().maxCoeff());
  }
}

TEST(Lie, SmallAdjointIsTheMatrixCommutator) {
  // [hat(X), hat(Y)] = hat(ad_X Y): fixes the sign and layout of ad independently
  Rng rng(114);
  Worst worst("hat(X) hat(Y) - hat(Y) hat(X) - hat(ad_X Y)", 4e-15);  // a few ulps of sums of size ~2
  for (int s = 0; s < kSamples; ++s) {
    const Vector6 X = rng.vec6(-1.0, 1.0), Y = rng.vec6(-1.0, 1.0);
    const Matrix4 lhs = hat4(X) * hat4(Y) - hat4(Y) * hat4(X);
    worst.add((lhs - hat4(ad(X) * Y)).cwiseAbs().maxCoeff());
  }
}

TEST(Lie, SmallAdjointSatisfiesJacobiIdentity) {
  Rng rng(115);
  Worst worst("Jacobi identity of ad", 1e-14);  // sums of products of unit-size numbers
  for (int s = 0; s < kSamples; ++s) {
    const Vector6 X = rng.vec6(-1.0, 1.0), Y = rng.vec6(-1.0, 1.0), Z = rng.vec6(-1.0, 1.0);
    const Vector6 j = ad(X) * (ad(Y) * Z) + ad(Y) * (ad(Z) * X) + ad(Z) * (ad(X) * Y);
    worst.add(j.cwiseAbs().maxCoeff());
  }
}

TEST(Lie, SmallAdjointOfItselfVanishes) {
  Rng rng(116);
  // a x a and b x a + a x b vanish up to the rounding of sums of products of size 9: 1e-14
  Worst worst("ad_X X (matrix and matrix-free)", 1e-14);
  for (int s = 0; s < kSamples; ++s) {
    const Vector6 X = rng.vec6(-3.0, 3.0);
    worst.add((ad(X) * X).cwiseAbs().maxCoeff());
    worst.add(ad_apply(X, X).cwiseAbs().maxCoeff());
  }
}

TEST(Lie, MatrixFreeApplicationsEqualMatrixForms) {
  Rng rng(117);
  // same arithmetic in a different order: a few ulps of the operands (|r| <= 2, |X| <= 2)
  const double tol = 1e-14;
  Worst wAd("Ad_apply vs Ad * X", tol), wAdi("Ad_inv_apply vs Ad_inv * X", tol),
      wAdT("Ad_transpose_apply vs Ad^T W", tol), wAdiT("Ad_inv_transpose_apply vs Ad_inv^T W", tol),
      wad("ad_apply vs ad * Y", tol), wadd("ad_dual_apply vs ad^T W", tol),
      wdual("ad_dual(X) - ad(X)^T", 0.0), wM("SpatialInertia::apply vs matrix * V", tol),
      wKE("kinetic_energy vs 1/2 V^T M V", tol);
  for (int s = 0; s < kSamples; ++s) {
    const Pose C = rng.pose(2.0);
    const Vector6 X = rng.vec6(-2.0, 2.0), W = rng.vec6(-2.0, 2.0);
    wAd.add((Ad_apply(C, X) - Ad(C) * X).cwiseAbs().maxCoeff());
    wAdi.add((Ad_inv_apply(C, X) - Ad_inv(C) * X).cwiseAbs().maxCoeff());
    wAdT.add((Ad_transpose_apply(C, W) - Ad(C).transpose() * W).cwiseAbs().maxCoeff());
    wAdiT.add((Ad_inv_transpose_apply(C, W) - Ad_inv(C).transpose() * W).cwiseAbs().maxCoeff());
    wad.add((ad_apply(X, W) - ad(X) * W).cwiseAbs().maxCoeff());
    wadd.add((ad_dual_apply(X, W) - ad(X).transpose() * W).cwiseAbs().maxCoeff());
    wdual.add((ad_dual(X) - ad(X).transpose()).cwiseAbs().maxCoeff());
    const double m = rng.uniform(0.1, 5.0);
    const SpatialInertia I = SpatialInertia::from_com(m, rng.vec(-1.0, 1.0), random_inertia(rng, 0.1 * m));
    wM.add((I.apply(X) - I.matrix() * X).cwiseAbs().maxCoeff() / (1.0 + I.matrix().cwiseAbs().maxCoeff()));
    wKE.add(std::abs(I.kinetic_energy(X) - 0.5 * X.dot(I.matrix() * X)) /
                        (1.0 + I.matrix().cwiseAbs().maxCoeff()));
  }
}

TEST(Lie, WrenchTwistPairingIsInvariant) {
  // power W^T V is frame independent: (Ad_C^T W) . X = W . (Ad_C X), and ad^T is the dual of ad
  Rng rng(118);
  // dot products of six terms of size up to ~10 (|r|, |X|, |W| <= 2..3.5): a few ulps of 50 -> 1e-13
  Worst w1("Ad_transpose_apply(C,W).X - W.Ad_apply(C,X)", 1e-13), w2("ad_dual_apply(X,W).Y - W.ad_apply(X,Y)", 1e-13),
      w3("Ad_inv_transpose_apply(C,W).X - W.Ad_inv_apply(C,X)", 1e-13);
  for (int s = 0; s < kSamples; ++s) {
    const Pose C = rng.pose(2.0);
    const Vector6 X = rng.vec6(-2.0, 2.0), Y = rng.vec6(-2.0, 2.0), W = rng.vec6(-2.0, 2.0);
    w1.add(std::abs(Ad_transpose_apply(C, W).dot(X) - W.dot(Ad_apply(C, X))));
    w2.add(std::abs(ad_dual_apply(X, W).dot(Y) - W.dot(ad_apply(X, Y))));
    w3.add(std::abs(Ad_inv_transpose_apply(C, W).dot(X) - W.dot(Ad_inv_apply(C, X))));
  }
}

TEST(Lie, ExpRevoluteEqualsExpSe3OfRevoluteScrew) {
  Rng rng(120);
  // closed form vs series: a few ulps of |p| q; 1e-13 with |p| <= 2, |q| <= 3
  Worst worst("exp_revolute(Y,q) vs Taylor expm(hat(Y) q)", 1e-13);
  Worst wfix("exp_revolute fixes the axis line", 1e-14);
  Worst wlib("exp_revolute(Y,q) vs exp_se3(Y q)", 1e-13);  // both closed forms, |q| >= ~1e-3 here
  for (int s = 0; s < kSamples; ++s) {
    const Vector3 e = rng.unit_vector(), p = rng.vec(-2.0, 2.0);
    const double q = rng.uniform(-3.0, 3.0);
    Vector6 Y;
    Y << e, p.cross(e);
    const Pose C = exp_revolute(Y, q);
    worst.add(pose_error(C, exp_se3_reference(Y * q)));
    worst.add(pose_error(C, joint_motion_reference(JointType::revolute, e, p, q)));
    wlib.add(pose_error(C, exp_se3(Y * q)));
    // points on the axis stay where they are, and the axis direction is preserved
    wfix.add((C.act(p + 0.7 * e) - (p + 0.7 * e)).cwiseAbs().maxCoeff());
    wfix.add((C.R * e - e).cwiseAbs().maxCoeff());
  }
}

TEST(Lie, ExpRevoluteHandlesScrewsWithPitch) {
  // the documented formula r = (I - R)(e x eta) + e (e . eta) q holds for any screw with unit e
  Rng rng(121);
  Worst worst("exp_revolute(e; p x e + h e) vs Taylor expm", 1e-13);
  for (int s = 0; s < kSamples; ++s) {
    const Vector3 e = rng.unit_vector(), p = rng.vec(-2.0, 2.0);
    const double h = rng.uniform(-1.0, 1.0), q = rng.uniform(-3.0, 3.0);
    Vector6 Y;
    Y << e, p.cross(e) + h * e;
    worst.add(pose_error(exp_revolute(Y, q), exp_se3_reference(Y * q)));
  }
}

TEST(Lie, ExpPrismaticEqualsExpSe3AndTranslates) {
  Rng rng(122);
  Worst worst("exp_prismatic(Y,q) vs Taylor expm(hat(Y) q)", 1e-15);  // a single product e q
  for (int s = 0; s < kSamples; ++s) {
    const Vector3 e = rng.unit_vector();
    const double q = rng.uniform(-3.0, 3.0);
    Vector6 Y;
    Y << Vector3::Zero(), e;
    const Pose C = exp_prismatic(Y, q);
    worst.add(pose_error(C, exp_se3_reference(Y * q)));
    worst.add(pose_error(C, exp_se3(Y * q)));
    // it really translates by e q and does not rotate
    EXPECT_EQ((C.R - Matrix3::Identity()).cwiseAbs().maxCoeff(), 0.0);
    worst.add((C.r - e * q).cwiseAbs().maxCoeff());
    if (std::abs(q) > 0.1) {
      EXPECT_GT(C.r.norm(), 0.09);
    }
  }
}

TEST(Lie, ExpSe3ComposesAlongOneScrew) {
  // exp(X s) exp(X t) = exp(X (s + t)): a one-parameter subgroup
  Rng rng(123);
  Worst worst("exp_se3(Xs) exp_se3(Xt) - exp_se3(X(s+t))", 1e-13);  // ulps of |X| (s+t) <= 6
  for (int s = 0; s < kSamples; ++s) {
    Vector6 X;
    X << rng.unit_vector() * rng.uniform(0.0, 1.0), rng.vec(-1.0, 1.0);
    const double a = rng.uniform(-1.5, 1.5), b = rng.uniform(-1.5, 1.5);
    worst.add(pose_error(exp_se3(X * a) * exp_se3(X * b), exp_se3(X * (a + b))));
  }
}

// A rigid body made of point masses: spatial inertia about the frame origin by definition.
//   momentum of a point mass m at p moving with body twist (w; v): (p x m(v + w x p); m(v + w x p))
struct PointMasses {
  std::vector<double> m;
  std::vector<Vector3> p;
  Matrix6 spatial_inertia() const {
    Matrix6 M = Matrix6::Zero();
    for (size_t i = 0; i < m.size(); ++i) {
      const Matrix3 P = skew_ref(p[i]);
      M.topLeftCorner<3, 3>() += -m[i] * P * P;
      M.topRightCorner<3, 3>() += m[i] * P;
      M.bottomLeftCorner<3, 3>() += -m[i] * P;
      M.bottomRightCorner<3, 3>() += m[i] * Matrix3::Identity();
    }
    return M;
  }
  Vector6 momentum(const Vector6& V) const {
    Vector6 h = Vector6::Zero();
    for (size_t i = 0; i < m.size(); ++i) {
      const Vector3 vel = V.tail<3>() + V.head<3>().cross(p[i]);
      h.head<3>() += p[i].cross(m[i] * vel);
      h.tail<3>() += m[i] * vel;
    }
    return h;
  }
  double kinetic_energy(const Vector6& V) const {
    double T = 0.0;
    for (size_t i = 0; i < m.size(); ++i) T += 0.5 * m[i] * (V.tail<3>() + V.head<3>().cross(p[i])).squaredNorm();
    return T;
  }
  double mass() const {
    double s = 0.0;
    for (double x : m) s += x;
    return s;
  }
  Vector3 com() const {
    Vector3 c = Vector3::Zero();
    for (size_t i = 0; i < m.size(); ++i) c += m[i] * p[i];
    return c / mass();
  }
  Matrix3 inertia_about_com() const {
    const Vector3 c = com();
    Matrix3 I = Matrix3::Zero();
    for (size_t i = 0; i < m.size(); ++i) {
      const Vector3 d = p[i] - c;
      I += m[i] * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose());
    }
    return I;
  }
};

PointMasses random_point_masses(Rng& rng, const Vector3& centre) {
  PointMasses pm;
  const int n = rng.integer(4, 8);
  for (int i = 0; i < n; ++i) {
    pm.m.push_back(rng.uniform(0.1, 2.0));
    pm.p.push_back(centre + rng.vec(-0.5, 0.5));
  }
  return pm;
}

TEST(Lie, FromComAppliesParallelAxisShift) {
  Rng rng(130);
  // sums of a few products of O(1..10) numbers: relative 1e-14
  Worst wM("from_com(...).matrix() vs point-mass definition", 1e-14),
      wh("SpatialInertia::apply vs point-mass momentum", 1e-14),
      wT("kinetic_energy vs point-mass kinetic energy", 1e-14);
  for (int s = 0; s < 200; ++s) {
    const PointMasses pm = random_point_masses(rng, rng.vec(-1.5, 1.5));
    const SpatialInertia I = SpatialInertia::from_com(pm.mass(), pm.com(), pm.inertia_about_com());
    const Matrix6 Mref = pm.spatial_inertia();
    wM.add(rel_err(I.matrix(), Mref));
    const Vector6 V = rng.vec6(-2.0, 2.0);
    wh.add(rel_err(I.apply(V), pm.momentum(V)));
    wT.add(rel_err_scalar(I.kinetic_energy(V), pm.kinetic_energy(V)));
  }
}

TEST(Lie, ExpressedInParentMatchesTransformedPointMasses) {
  Rng rng(131);
  Worst wM("expressed_in_parent vs point masses moved to parent", 1e-13),  // a rotation and shift of O(1)
      wT("kinetic energy invariant under change of frame", 1e-13),
      wh("momentum transforms as a wrench: M_F V_F = Ad^-T M_B V_B", 1e-13);
  for (int s = 0; s < 200; ++s) {
    const PointMasses pm = random_point_masses(rng, rng.vec(-1.0, 1.0));
    const SpatialInertia IB = SpatialInertia::from_com(pm.mass(), pm.com(), pm.inertia_about_com());
    const Pose C_FB = rng.pose(1.5);
    const SpatialInertia IF = IB.expressed_in_parent(C_FB);
    PointMasses pmF = pm;
    for (auto& p : pmF.p) p = C_FB.R * p + C_FB.r;
    wM.add(rel_err(IF.matrix(), pmF.spatial_inertia()));
    EXPECT_NEAR(IF.mass, IB.mass, 0.0);
    // the same motion seen in both frames: V_B = Ad_{C_FB}^-1 V_F
    const Vector6 VF = rng.vec6(-2.0, 2.0);
    const Vector6 VB = Ad_inv(C_FB) * VF;
    wT.add(rel_err_scalar(IF.kinetic_energy(VF), IB.kinetic_energy(VB)));
    wT.add(rel_err_scalar(0.5 * VF.dot(IF.matrix() * VF), 0.5 * VB.dot(IB.matrix() * VB)));
    wh.add(rel_err(IF.apply(VF), Ad_inv(C_FB).transpose() * IB.apply(VB)));
  }
}

TEST(Lie, SpatialInertiaIsSymmetricPositiveSemidefinite) {
  Rng rng(132);
  for (int s = 0; s < 200; ++s) {
    const PointMasses pm = random_point_masses(rng, rng.vec(-1.0, 1.0));
    const Matrix6 M = SpatialInertia::from_com(pm.mass(), pm.com(), pm.inertia_about_com()).matrix();
    EXPECT_LE((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-14);  // exact up to rounding of Theta
    const Vector6 V = rng.vec6(-1.0, 1.0);
    EXPECT_GE(V.dot(M * V), -1e-12);
  }
}

TEST(Lie, RpyMatchesElementaryRotations) {
  Rng rng(133);
  for (int s = 0; s < 100; ++s) {
    const Vector3 rpy = rng.vec(-3.0, 3.0);
    const Eigen::AngleAxisd ra(rpy.x(), Vector3::UnitX()), rb(rpy.y(), Vector3::UnitY()), rc(rpy.z(), Vector3::UnitZ());
    EXPECT_LE(rotation_error(rpy_to_matrix(rpy), (ra * rb * rc).toRotationMatrix()), 1e-15);  // ulps
  }
}

}  // namespace
}  // namespace seapkm_test
