// Shared helpers of the C++ test suite: seeded random models, smooth trajectories, finite
// differences, reference implementations written independently of the library (Rodrigues in long
// double, a Taylor-series matrix exponential, rotations about lines), and the 6-UPS Gough-Stewart
// platform used by the PKM tests.
//
// Nothing here calls the library's Lie-group code: the references must be able to disagree with it.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "seapkm/algorithm/actuator_forces.hpp"
#include "seapkm/algorithm/forward_kinematics.hpp"
#include "seapkm/algorithm/inverse_dynamics_dt.hpp"
#include "seapkm/algorithm/jacobian_derivatives.hpp"
#include "seapkm/algorithm/limb_inverse_kinematics.hpp"
#include "seapkm/algorithm/platform_motion.hpp"
#include "seapkm/algorithm/twist_derivatives.hpp"
#include "seapkm/lie/adjoint.hpp"
#include "seapkm/lie/inertia.hpp"
#include "seapkm/lie/se3.hpp"
#include "seapkm/model/chain_data.hpp"
#include "seapkm/model/chain_model.hpp"
#include "seapkm/model/pkm_data.hpp"
#include "seapkm/model/pkm_model.hpp"

namespace seapkm_test {

using seapkm::BodySpec;
using seapkm::JointSpec;
using seapkm::JointType;
using seapkm::Matrix3;
using seapkm::Matrix4;
using seapkm::Matrix6;
using seapkm::Pose;
using seapkm::Vector3;
using seapkm::Vector6;
using Eigen::VectorXd;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// ------------------------------------------------------------------------------------------------
// Randomness (always seeded by the caller)

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(gen); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(gen); }
  bool bernoulli(double p) { return uniform(0.0, 1.0) < p; }
  Vector3 vec(double a, double b) { return Vector3(uniform(a, b), uniform(a, b), uniform(a, b)); }
  Vector6 vec6(double a, double b) {
    Vector6 v;
    for (int i = 0; i < 6; ++i) v[i] = uniform(a, b);
    return v;
  }
  Vector3 unit_vector() {
    Vector3 v;
    do {
      v = Vector3(normal(), normal(), normal());
    } while (v.norm() < 1e-3);
    return v.normalized();
  }
  // uniformly distributed rotation from a normalised Gaussian quaternion (no library Lie code)
  Matrix3 rotation() {
    Eigen::Quaterniond quat(normal(), normal(), normal(), normal());
    quat.normalize();
    return quat.toRotationMatrix();
  }
  Pose pose(double pos_range) { return Pose(rotation(), vec(-pos_range, pos_range)); }
};

// ------------------------------------------------------------------------------------------------
// Independent Lie-group references

inline Matrix3 skew_ref(const Vector3& a) {
  Matrix3 S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

inline Matrix4 hat4(const Vector6& X) {
  Matrix4 H = Matrix4::Zero();
  H.topLeftCorner<3, 3>() = skew_ref(X.head<3>());
  H.topRightCorner<3, 1>() = X.tail<3>();
  return H;
}

// (omega; v) of a 4x4 matrix in se(3) (the skew part is symmetrised)
inline Vector6 vee4(const Matrix4& H) {
  Vector6 X;
  X << 0.5 * (H(2, 1) - H(1, 2)), 0.5 * (H(0, 2) - H(2, 0)), 0.5 * (H(1, 0) - H(0, 1)), H(0, 3), H(1, 3), H(2, 3);
  return X;
}

inline Matrix4 pose_matrix(const Pose& C) {
  Matrix4 T = Matrix4::Identity();
  T.topLeftCorner<3, 3>() = C.R;
  T.topRightCorner<3, 1>() = C.r;
  return T;
}

inline Pose pose_from_matrix(const Matrix4& T) {
  return Pose(T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>());
}

using Matrix4L = Eigen::Matrix<long double, 4, 4>;
using Matrix3L = Eigen::Matrix<long double, 3, 3>;

// Matrix exponential of a 4x4 matrix: Taylor series in long double with scaling and squaring.
inline Matrix4L expm_taylor_ld(const Matrix4L& A) {
  const long double norm = A.cwiseAbs().rowwise().sum().maxCoeff();
  int s = 0;
  long double scale = 1.0L;
  while (norm * scale > 0.25L) {
    scale *= 0.5L;
    ++s;
  }
  const Matrix4L B = A * scale;
  Matrix4L E = Matrix4L::Identity(), term = Matrix4L::Identity();
  for (int k = 1; k <= 30; ++k) {  // 0.25^30 / 30! is far below long double epsilon
    term = (term * B) / static_cast<long double>(k);
    E += term;
  }
  for (int i = 0; i < s; ++i) E = E * E;
  return E;
}

inline Pose exp_se3_reference(const Vector6& X) {
  const Matrix4L E = expm_taylor_ld(hat4(X).cast<long double>());
  return pose_from_matrix(E.cast<double>());
}

// Rodrigues in long double with 1 - cos = 2 sin^2(theta / 2) (no cancellation at small angles).
inline Matrix3 rodrigues_ld(const Vector3& w) {
  const Eigen::Matrix<long double, 3, 1> wl = w.cast<long double>();
  const long double theta = std::sqrt(wl.squaredNorm());
  Matrix3L W;
  W << 0.0L, -wl.z(), wl.y(), wl.z(), 0.0L, -wl.x(), -wl.y(), wl.x(), 0.0L;
  if (theta == 0.0L) return Matrix3::Identity();
  const long double a = std::sin(theta) / theta;
  const long double half = std::sin(theta / 2.0L) / theta;
  const long double b = 2.0L * half * half;  // (1 - cos theta) / theta^2
  const Matrix3L R = Matrix3L::Identity() + a * W + b * W * W;
  return R.cast<double>();
}

// Rigid motion of a one-DOF joint from first principles: rotation by q about the line through p
// along unit e (x -> R (x - p) + p), or translation by e q.
inline Pose joint_motion_reference(JointType type, const Vector3& e, const Vector3& p, double q) {
  if (type == JointType::prismatic) return Pose(Matrix3::Identity(), e * q);
  const Matrix3 E = skew_ref(e);
  const Matrix3 R = Matrix3::Identity() + std::sin(q) * E + (1.0 - std::cos(q)) * E * E;
  return Pose(R, p - R * p);
}

inline double pose_error(const Pose& A, const Pose& B) {
  return std::max((A.R - B.R).cwiseAbs().maxCoeff(), (A.r - B.r).cwiseAbs().maxCoeff());
}

// ------------------------------------------------------------------------------------------------
// Error bookkeeping

// max-norm error relative to max(1, |ref|): absolute for small references, relative for large ones
template <class A, class B>
double rel_err(const A& a, const B& ref) {
  const double scale = std::max(1.0, static_cast<double>(ref.cwiseAbs().maxCoeff()));
  return static_cast<double>((a - ref).cwiseAbs().maxCoeff()) / scale;
}
inline double rel_err_scalar(double a, double ref) { return std::abs(a - ref) / std::max(1.0, std::abs(ref)); }

// Builds a context message with operator<<.
struct Describe {
  std::ostringstream os;
  Describe() { os.precision(17); }
  template <class T>
  Describe& operator<<(const T& x) {
    os << x;
    return *this;
  }
  std::string str() const { return os.str(); }
};

// Tracks the worst error of a property over many samples, with the context of the worst sample;
// at the end of its scope it prints the worst error and the tolerance and EXPECTs worst <= tol
// (one failure per property, not one per sample). NaN counts as a failure.
struct Worst {
  std::string name;
  double tol;
  double worst = 0.0;
  std::string where;
  bool checked = false;
  Worst(std::string n, double t) : name(std::move(n)), tol(t) {}
  Worst(const Worst&) = delete;
  Worst& operator=(const Worst&) = delete;
  void add(double err) {
    add(err, [] { return std::string(); });
  }
  template <class F>
  void add(double err, F&& context) {
    if (std::isnan(worst)) return;
    if (std::isnan(err) || err > worst) {
      worst = err;
      where = context();
    }
  }
  ~Worst() {
    std::printf("[worst] %-58s %.3e  (tol %.1e)\n", name.c_str(), worst, tol);
    EXPECT_LE(worst, tol) << name << (where.empty() ? "" : ", worst at: ") << where;
  }
};

// ------------------------------------------------------------------------------------------------
// Finite differences: fourth-order central stencil
//   f'(t) ~ (f(t-2h) - 8 f(t-h) + 8 f(t+h) - f(t+2h)) / (12 h),  truncation error h^4 f^(5) / 30.

template <class F>
auto central_diff(F&& f, double t, double h) -> decltype(f(t)) {
  using R = decltype(f(t));
  const R fm2 = f(t - 2.0 * h), fm1 = f(t - h), fp1 = f(t + h), fp2 = f(t + 2.0 * h);
  return R((fm2 - 8.0 * fm1 + 8.0 * fp1 - fp2) / (12.0 * h));
}

// ------------------------------------------------------------------------------------------------
// Random serial chains

struct ChainSpec {
  std::vector<JointSpec> joints;
  std::vector<BodySpec> bodies;
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);
  std::optional<Pose> tip;
  seapkm::ChainModel build() const { return seapkm::ChainModel(joints, bodies, gravity, tip); }
};

// a physically valid inertia about the centre of mass: principal moments obeying the triangle
// inequality, random principal axes
inline Matrix3 random_inertia(Rng& rng, double scale) {
  const double p1 = rng.uniform(0.2, 1.0) * scale, p2 = rng.uniform(0.2, 1.0) * scale;
  const double p3 = rng.uniform(std::abs(p1 - p2), p1 + p2);
  const Matrix3 Q = rng.rotation();
  return Q * Vector3(p1, p2, p3).asDiagonal() * Q.transpose();
}

inline ChainSpec random_chain_spec(Rng& rng, int n, double massless_probability = 0.25,
                                   bool random_tip = false) {
  ChainSpec s;
  for (int k = 0; k < n; ++k) {
    JointSpec j;
    j.type = rng.bernoulli(0.3) ? JointType::prismatic : JointType::revolute;
    j.axis = rng.unit_vector() * rng.uniform(0.5, 2.0);  // not unit: the model normalises
    j.point = rng.vec(-0.6, 0.6) + Vector3(0.0, 0.0, 0.3 * k);
    s.joints.push_back(j);
    BodySpec b;
    if (!rng.bernoulli(massless_probability)) {
      b.mass = rng.uniform(0.2, 3.0);
      b.com = j.point + rng.vec(-0.3, 0.3);
      b.inertia = random_inertia(rng, 0.05 * b.mass);
    }
    s.bodies.push_back(b);
  }
  if (random_tip) s.tip = Pose(rng.rotation(), rng.vec(-0.5, 0.5) + Vector3(0.0, 0.0, 0.3 * n));
  return s;
}

// World screw of a joint spec from its definition (unit axis; revolute (e; p x e), prismatic (0; e)).
inline Vector6 screw_from_spec(const JointSpec& j) {
  const Vector3 e = j.axis.normalized();
  Vector6 Y;
  if (j.type == JointType::revolute)
    Y << e, j.point.cross(e);
  else
    Y << Vector3::Zero(), e;
  return Y;
}

// ------------------------------------------------------------------------------------------------
// Smooth joint trajectories q_k(t) = a_k sin(w_k t + phi_k) with analytic derivatives

struct JointTrajectory {
  VectorXd a, w, phi;
  JointTrajectory() = default;
  JointTrajectory(Rng& rng, int n, double amp_lo, double amp_hi, double w_lo, double w_hi)
      : a(n), w(n), phi(n) {
    for (int k = 0; k < n; ++k) {
      a[k] = rng.uniform(amp_lo, amp_hi);
      w[k] = rng.uniform(w_lo, w_hi);
      phi[k] = rng.uniform(-kPi, kPi);
    }
  }
  // d-th time derivative
  VectorXd operator()(int d, double t) const {
    VectorXd q(a.size());
    for (int k = 0; k < a.size(); ++k) {
      const double arg = w[k] * t + phi[k] + 0.5 * kPi * d;  // d/dt sin = sin(. + pi/2)
      q[k] = a[k] * std::pow(w[k], d) * std::sin(arg);
    }
    return q;
  }
};

// ------------------------------------------------------------------------------------------------
// Energy of one rigid body from its pose and body twist, from the body spec (world at home) and the
// home pose of the body frame; no SpatialInertia involved.
//   KE = 1/2 m |v + w x c|^2 + 1/2 w^T I_c w  (body frame),  PE = -m g . c_world
inline double body_energy(const BodySpec& b, const Pose& A_home, const Pose& C, const Vector6& V,
                          const Vector3& g) {
  if (b.mass == 0.0) return 0.0;
  const Vector3 c = A_home.R.transpose() * (b.com - A_home.r);       // COM, body frame
  const Matrix3 Ic = A_home.R.transpose() * b.inertia * A_home.R;    // about COM, body axes
  const Vector3 w = V.head<3>();
  const Vector3 vc = V.tail<3>() + w.cross(c);
  const double ke = 0.5 * b.mass * vc.squaredNorm() + 0.5 * w.dot(Ic * w);
  const Vector3 c_world = C.R * c + C.r;
  return ke - b.mass * g.dot(c_world);
}

// ------------------------------------------------------------------------------------------------
// 6-UPS Gough-Stewart platform
//
// Base anchors on a circle of radius 0.3 m at (0, 120, 240) -/+ 15 deg, z = 0; platform anchors on
// a circle of radius 0.2 m at (60, 180, 300) +/- 15 deg, home z = 0.5. Limb 2k runs from base angle
// 120k - 15 to platform angle 120k - 45, limb 2k+1 from 120k + 15 to 120k + 45.
// Joints: R about u1 = normalized(d x z) through b, R about u2 = normalized(d x u1) through b,
// P along d (actuated), three R through s along the columns of a fixed rotated frame.

struct GoughStewartOptions {
  double damping = 0.0;
  double stroke_lower = -kInf, stroke_upper = kInf;  // prismatic limits, m
  double platform_mass = 10.0;
  bool lump_platform_into_limb0 = false;  // platform inertia carried by limb 0's terminal body
  double prismatic_tilt = 0.0;  // rad: tilt the P axis off the leg (about u1): no longer U-P-S,
                                // so the solver must use Newton instead of the closed form
};

struct GoughStewart {
  std::array<Vector3, 6> b;   // base anchors, world
  std::array<Vector3, 6> p;   // platform anchors (S centres), platform frame
  std::array<Vector3, 6> d;   // leg directions at home, world
  Pose home;
  Matrix3 S_axes;             // columns: S joint axes (world, at home)
  std::vector<seapkm::LimbSpec> limbs;
  seapkm::PlatformSpec platform;
  std::vector<seapkm::ActuatorSpec> actuators;
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);
  seapkm::PkmModel model() const { return seapkm::PkmModel(limbs, platform, actuators, gravity); }
};

inline Matrix3 cylinder_inertia(double m, double radius, double length, const Vector3& axis) {
  const double ia = 0.5 * m * radius * radius;
  const double it = m * (3.0 * radius * radius + length * length) / 12.0;
  return it * Matrix3::Identity() + (ia - it) * axis * axis.transpose();
}

inline GoughStewart make_gough_stewart(const GoughStewartOptions& opt = GoughStewartOptions()) {
  GoughStewart gs;
  gs.home = Pose(Matrix3::Identity(), Vector3(0.0, 0.0, 0.5));
  const double deg = kPi / 180.0;
  // S axes: the world frame rotated so that no axis is along any leg
  const Eigen::AngleAxisd r1(0.7, Vector3::UnitZ()), r2(0.9, Vector3::UnitY()), r3(0.5, Vector3::UnitX());
  gs.S_axes = (r1 * r2 * r3).toRotationMatrix();
  for (int i = 0; i < 6; ++i) {
    const int k = i / 2;
    const double sgn = (i % 2 == 0) ? -1.0 : 1.0;
    const double ab = (120.0 * k + sgn * 15.0) * deg;
    const double ap = (120.0 * k + sgn * 45.0) * deg;
    gs.b[i] = Vector3(0.3 * std::cos(ab), 0.3 * std::sin(ab), 0.0);
    gs.p[i] = Vector3(0.2 * std::cos(ap), 0.2 * std::sin(ap), 0.0);
    const Vector3 s = gs.home.R * gs.p[i] + gs.home.r;
    const Vector3 d = (s - gs.b[i]).normalized();
    gs.d[i] = d;
    const Vector3 u1 = d.cross(Vector3::UnitZ()).normalized();
    const Vector3 u2 = d.cross(u1).normalized();

    seapkm::LimbSpec limb;
    limb.name = "leg" + std::to_string(i + 1);
    limb.actuated = 2;
    std::vector<JointSpec>& J = limb.joints;
    J.resize(6);
    J[0].type = JointType::revolute, J[0].axis = u1, J[0].point = gs.b[i];
    J[1].type = JointType::revolute, J[1].axis = u2, J[1].point = gs.b[i];
    J[2].type = JointType::prismatic, J[2].point = gs.b[i];
    J[2].axis = Eigen::AngleAxisd(opt.prismatic_tilt, u1).toRotationMatrix() * d;
    J[2].lower = opt.stroke_lower, J[2].upper = opt.stroke_upper;
    for (int a = 0; a < 3; ++a) {
      J[3 + a].type = JointType::revolute;
      J[3 + a].axis = gs.S_axes.col(a);
      J[3 + a].point = s;
    }
    limb.bodies.resize(6);
    // body 0 (between the U axes): massless; body 1: cylinder; body 2: rod; body 3: small ball
    limb.bodies[1].mass = 1.5;
    limb.bodies[1].com = gs.b[i] + 0.15 * d;
    limb.bodies[1].inertia = cylinder_inertia(1.5, 0.03, 0.3, d);
    limb.bodies[2].mass = 0.8;
    limb.bodies[2].com = s - 0.15 * d;
    limb.bodies[2].inertia = cylinder_inertia(0.8, 0.01, 0.3, d);
    limb.bodies[3].mass = 0.05;
    limb.bodies[3].com = s;
    limb.bodies[3].inertia = 1e-5 * Matrix3::Identity();
    limb.attach = gs.p[i];
    gs.limbs.push_back(limb);

    seapkm::ActuatorSpec act;
    act.stiffness = 5e4;
    act.motor_inertia = 100.0;
    act.motor_damping = opt.damping;
    gs.actuators.push_back(act);
  }
  gs.platform.home = gs.home;
  gs.platform.mass = opt.platform_mass;
  gs.platform.com = Vector3(0.01, -0.005, 0.02);
  gs.platform.inertia = Vector3(0.12, 0.14, 0.2).asDiagonal();
  if (opt.lump_platform_into_limb0) {
    // the same rigid body, now the terminal body of limb 0 (body specs are world at home)
    BodySpec& t = gs.limbs[0].bodies[5];
    t.mass = gs.platform.mass;
    t.com = gs.home.R * gs.platform.com + gs.home.r;
    t.inertia = gs.home.R * gs.platform.inertia * gs.home.R.transpose();
    gs.platform.mass = 0.0;
    gs.platform.com.setZero();
    gs.platform.inertia.setZero();
  }
  return gs;
}

// Task trajectory x_k(t) = amp_k sin(w_k t + phi_k): 0.02 m for x, y, z and 0.1 rad for a, b, c.
struct TaskTrajectory {
  Vector6 amp, w, phi;
  TaskTrajectory() = default;  // for trajectories that draw their own amp, w, phi
  explicit TaskTrajectory(Rng& rng, double w_lo = 2.0, double w_hi = 5.0) {
    for (int k = 0; k < 6; ++k) {
      amp[k] = (k < 3 ? 0.02 : 0.1) * rng.uniform(0.5, 1.0);
      w[k] = rng.uniform(w_lo, w_hi);
      phi[k] = rng.uniform(-kPi, kPi);
    }
  }
  seapkm::TaskDerivatives operator()(double t) const {
    seapkm::TaskDerivatives x;
    for (int d = 0; d < 5; ++d)
      for (int k = 0; k < 6; ++k) x(k, d) = amp[k] * std::pow(w[k], d) * std::sin(w[k] * t + phi[k] + 0.5 * kPi * d);
    return x;
  }
};

// Platform pose of task coordinates from the definition: r = r_home + (x, y, z),
// R = R_home Rx(a) Ry(b) Rz(c) (Eigen's AngleAxis, not the library's rot_x..).
inline Pose task_pose_reference(const Pose& home, const Vector6& x) {
  const Eigen::AngleAxisd ra(x[3], Vector3::UnitX()), rb(x[4], Vector3::UnitY()), rc(x[5], Vector3::UnitZ());
  return Pose(home.R * (ra * rb * rc).toRotationMatrix(), home.r + x.head<3>());
}

// Total energy of the PKM from a solved sample: limb bodies (PkmData::limb[l].C, .V) + platform.
inline double pkm_energy(const seapkm::PkmModel& model, const GoughStewart& gs, const seapkm::PkmData& data) {
  double E = 0.0;
  for (int l = 0; l < model.L; ++l)
    for (int k = 0; k < model.limbs[l].n; ++k)
      E += body_energy(gs.limbs[l].bodies[k], model.limbs[l].A[k], data.limb[l].C[k], data.limb[l].V[k],
                       model.gravity);
  BodySpec pb{gs.platform.mass, gs.platform.com, gs.platform.inertia};
  E += body_energy(pb, Pose(), data.C_p, data.V_p, model.gravity);  // platform data are in its frame
  return E;
}

}  // namespace seapkm_test
