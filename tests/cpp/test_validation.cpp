// Model validation: ChainModel (and PkmModel) reject invalid input with std::invalid_argument whose
// message names the joint/body index and the field; valid input is accepted and axes normalised.
#include <functional>
#include <stdexcept>

#include "test_helpers.hpp"

namespace seapkm_test {
namespace {

using namespace seapkm;

ChainSpec valid_chain() {
  Rng rng(9000);
  ChainSpec s = random_chain_spec(rng, 4, 0.0);
  for (auto& j : s.joints) j.type = JointType::revolute;
  s.joints[2].type = JointType::prismatic;
  return s;
}

// Runs `build`, expects std::invalid_argument, and returns its message ("" if none was thrown).
std::string invalid_argument_message(const std::function<void()>& build) {
  try {
    build();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "";
}

#define EXPECT_MESSAGE_HAS(msg, part) \
  EXPECT_NE((msg).find(part), std::string::npos) << "message: \"" << (msg) << "\" lacks \"" << (part) << "\""

TEST(Validation, ValidChainIsAccepted) {
  const ChainSpec s = valid_chain();
  EXPECT_NO_THROW(s.build());
}

TEST(Validation, ZeroAxisNamesJointAndAxis) {
  ChainSpec s = valid_chain();
  s.joints[2].axis.setZero();
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "joints[2]");
  EXPECT_MESSAGE_HAS(msg, "axis");
}

TEST(Validation, NanAxisNamesJointAndAxis) {
  ChainSpec s = valid_chain();
  s.joints[1].axis.y() = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "joints[1]");
  EXPECT_MESSAGE_HAS(msg, "axis");
}

TEST(Validation, NanPointNamesJointAndPoint) {
  ChainSpec s = valid_chain();
  s.joints[3].point.x() = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "joints[3]");
  EXPECT_MESSAGE_HAS(msg, "point");
}

TEST(Validation, NonSymmetricInertiaNamesBodyAndInertia) {
  ChainSpec s = valid_chain();
  s.bodies[1].inertia(0, 1) += 0.01;
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "bodies[1]");
  EXPECT_MESSAGE_HAS(msg, "inertia");
  EXPECT_MESSAGE_HAS(msg, "symmetric");
}

TEST(Validation, NegativeDefiniteInertiaNamesBodyAndInertia) {
  ChainSpec s = valid_chain();
  s.bodies[0].inertia = -0.1 * Matrix3::Identity();
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "bodies[0]");
  EXPECT_MESSAGE_HAS(msg, "inertia");
  EXPECT_MESSAGE_HAS(msg, "positive");
}

TEST(Validation, TriangleInequalityViolationNamesBodyAndInertia) {
  ChainSpec s = valid_chain();
  const Matrix3 Q = Rng(9001).rotation();
  s.bodies[3].inertia = Q * Vector3(0.1, 0.1, 0.3).asDiagonal() * Q.transpose();  // 0.3 > 0.1 + 0.1
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "bodies[3]");
  EXPECT_MESSAGE_HAS(msg, "inertia");
  EXPECT_MESSAGE_HAS(msg, "triangle");
  // the boundary case (a thin rod or disc: I3 = I1 + I2) is physical and accepted
  s.bodies[3].inertia = Q * Vector3(0.1, 0.2, 0.3).asDiagonal() * Q.transpose();
  EXPECT_NO_THROW(s.build());
}

TEST(Validation, NegativeMassNamesBodyAndMass) {
  ChainSpec s = valid_chain();
  s.bodies[2].mass = -1.0;
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "bodies[2]");
  EXPECT_MESSAGE_HAS(msg, "mass");
}

TEST(Validation, NanMassNamesBodyAndMass) {
  ChainSpec s = valid_chain();
  s.bodies[1].mass = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "bodies[1]");
  EXPECT_MESSAGE_HAS(msg, "mass");
}

TEST(Validation, MasslessBodyWithInertiaIsRejected) {
  ChainSpec s = valid_chain();
  s.bodies[2].mass = 0.0;
  s.bodies[2].inertia = 0.1 * Matrix3::Identity();
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "bodies[2]");
  EXPECT_MESSAGE_HAS(msg, "inertia");
}

TEST(Validation, MismatchedJointAndBodyCountsAreRejected) {
  ChainSpec s = valid_chain();
  s.bodies.pop_back();
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "bodies");
  EXPECT_MESSAGE_HAS(msg, "4 joints");
  EXPECT_MESSAGE_HAS(msg, "3 bodies");
}

TEST(Validation, EmptyChainIsRejected) {
  const std::string msg =
      invalid_argument_message([] { ChainModel({}, {}, Vector3(0.0, 0.0, -9.81)); });
  EXPECT_MESSAGE_HAS(msg, "joints");
}

TEST(Validation, InvertedLimitsAreRejected) {
  ChainSpec s = valid_chain();
  s.joints[1].lower = 1.0;
  s.joints[1].upper = -1.0;
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "joints[1]");
  EXPECT_MESSAGE_HAS(msg, "limits");
}

TEST(Validation, NonRotationTipIsRejected) {
  ChainSpec s = valid_chain();
  s.tip = Pose(2.0 * Matrix3::Identity(), Vector3::Zero());
  const std::string msg = invalid_argument_message([&] { s.build(); });
  EXPECT_MESSAGE_HAS(msg, "tip");
}

TEST(Validation, AxesAreNormalised) {
  ChainSpec s = valid_chain();
  s.joints[0].axis = Vector3(0.0, 0.0, 5.0);
  s.joints[2].axis = Vector3(3.0, 4.0, 0.0);  // prismatic
  const ChainModel m = s.build();
  for (int k = 0; k < m.n; ++k) {
    EXPECT_NEAR(m.joint_specs[k].axis.norm(), 1.0, 1e-15) << "joint " << k;  // one division: ulps
    const double screw_axis = m.type[k] == JointType::revolute ? m.Y[k].head<3>().norm() : m.Y[k].tail<3>().norm();
    EXPECT_NEAR(screw_axis, 1.0, 1e-15) << "joint " << k;
  }
  EXPECT_LE((m.joint_specs[0].axis - Vector3::UnitZ()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((m.Y[2].tail<3>() - Vector3(0.6, 0.8, 0.0)).cwiseAbs().maxCoeff(), 1e-15);
  // and a revolute joint with a long axis vector still gives a rotation
  ChainData data(m);
  VectorXd q = VectorXd::Constant(m.n, 0.9);
  forward_kinematics(m, data, q);
  for (int k = 0; k < m.n; ++k)
    EXPECT_LE((data.C[k].R.transpose() * data.C[k].R - Matrix3::Identity()).cwiseAbs().maxCoeff(), 1e-14);
}

// --- PKM model validation

TEST(Validation, PkmLimbErrorsNameTheLimb) {
  GoughStewart gs = make_gough_stewart();
  gs.limbs[3].bodies[1].mass = -2.0;
  const std::string msg = invalid_argument_message([&] { gs.model(); });
  EXPECT_MESSAGE_HAS(msg, "limbs[3]");
  EXPECT_MESSAGE_HAS(msg, "bodies[1]");
  EXPECT_MESSAGE_HAS(msg, "mass");
}

TEST(Validation, PkmActuatorErrorsNameTheActuator) {
  GoughStewart gs = make_gough_stewart();
  gs.actuators[4].stiffness = 0.0;
  const std::string msg = invalid_argument_message([&] { gs.model(); });
  EXPECT_MESSAGE_HAS(msg, "actuators[4]");
  EXPECT_MESSAGE_HAS(msg, "stiffness");
}

TEST(Validation, PkmOpenLoopAtHomeIsRejected) {
  GoughStewart gs = make_gough_stewart();
  gs.limbs[2].attach = gs.p[2] + Vector3(0.0, 0.0, 0.05);  // not on the last joint's axis
  const std::string msg = invalid_argument_message([&] { gs.model(); });
  EXPECT_MESSAGE_HAS(msg, "limbs[2]");
  EXPECT_MESSAGE_HAS(msg, "attach");
}

TEST(Validation, PkmNonRotationPlatformHomeNamesThePlatform) {
  // pkm_model.hpp: "Throws std::invalid_argument naming limb, joint, body or actuator and the field"
  GoughStewart gs = make_gough_stewart();
  gs.platform.home.R = 1.5 * Matrix3::Identity();
  const std::string msg = invalid_argument_message([&] { gs.model(); });
  EXPECT_FALSE(msg.empty());
  EXPECT_MESSAGE_HAS(msg, "platform");
}

TEST(Validation, PkmNonFinitePlatformHomeNamesThePlatform) {
  GoughStewart gs = make_gough_stewart();
  gs.platform.home.R(0, 0) = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = invalid_argument_message([&] { gs.model(); });
  EXPECT_FALSE(msg.empty());
  EXPECT_MESSAGE_HAS(msg, "platform");
}

TEST(Validation, PkmWrongLimbCountIsRejected) {
  GoughStewart gs = make_gough_stewart();
  gs.limbs.pop_back();
  gs.actuators.pop_back();
  const std::string msg = invalid_argument_message([&] { gs.model(); });
  EXPECT_MESSAGE_HAS(msg, "limbs");
}

TEST(Validation, GoughStewartModelIsValidAndDetectedAsUps) {
  const GoughStewart gs = make_gough_stewart();
  const PkmModel model = gs.model();
  ASSERT_EQ(model.L, 6);
  for (int l = 0; l < 6; ++l) {
    EXPECT_TRUE(model.ups[l].valid) << "limb " << l;
    EXPECT_EQ(model.actuator_limb[l], l);
    EXPECT_EQ(model.actuator_joint[l], 2);
    EXPECT_LE((model.ups[l].base_center - gs.b[l]).norm(), 1e-12);  // line intersection: ulps
    EXPECT_LE((model.ups[l].platform_point - gs.p[l]).norm(), 1e-12);
    for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(gs.S_axes.col(a).dot(gs.d[l])), 0.95) << "S axis along leg";
  }
}

}  // namespace
}  // namespace seapkm_test
