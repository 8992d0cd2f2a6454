// Mechanisms beyond the hexapod for the C++ tests, built here so the tests need no files: a planar
// 3-RRR (task x, y, c) or its redundant 4-RRR sibling, a five-bar with a massless end pin (task
// x, y) and a Delta 3-RUU (task x, y, z), with task trajectories of the model's coordinates.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "test_helpers.hpp"

namespace seapkm_test {

struct GeneralModel {
  std::string name;
  std::vector<seapkm::LimbSpec> limbs;
  seapkm::PlatformSpec platform;
  std::vector<seapkm::ActuatorSpec> actuators;
  seapkm::RedundancySpec redundancy;
  Vector3 gravity = Vector3::Zero();
  Vector6 amplitude = Vector6::Zero();  // of a sinusoid per task coordinate (rows of the task)
  seapkm::PkmModel model() const { return seapkm::PkmModel(limbs, platform, actuators, gravity, redundancy); }
};

inline seapkm::JointSpec revolute(const Vector3& axis, const Vector3& point) {
  seapkm::JointSpec j;
  j.type = JointType::revolute;
  j.axis = axis.normalized();
  j.point = point;
  return j;
}

// A slender rod of mass m from a to b (inertia about its centre, world axes).
inline seapkm::BodySpec rod(double m, const Vector3& a, const Vector3& b) {
  seapkm::BodySpec body;
  body.mass = m;
  body.com = 0.5 * (a + b);
  const Vector3 d = b - a;
  const double len = d.norm();
  const Vector3 e = d / len;
  body.inertia = m * len * len / 12.0 * (Matrix3::Identity() - e * e.transpose()) + 1e-6 * m * Matrix3::Identity();
  return body;
}

inline seapkm::ActuatorSpec sea(double K, double Mm, double Dm) {
  seapkm::ActuatorSpec a;
  a.stiffness = K;
  a.motor_inertia = Mm;
  a.motor_damping = Dm;
  return a;
}

// Elbow of a two-link arm from base b to end p (links l1, l2) in the xy plane, bent to `side`.
inline Vector3 planar_elbow(const Vector3& b, const Vector3& p, double l1, double l2, double side) {
  const Vector3 d = p - b;
  const double D = d.norm();
  const double a = (l1 * l1 - l2 * l2 + D * D) / (2.0 * D);
  const double h = std::sqrt(l1 * l1 - a * a);
  const Vector3 e = d / D, n(-e.y(), e.x(), 0.0);
  return b + a * e + side * h * n;
}

// A planar R-R-R limb in the xy plane, base b (actuated), elbow e, platform joint p: a proximal
// and a distal rod, the platform-side body massless.
inline seapkm::LimbSpec planar_rrr_limb(int index, const Vector3& b, const Vector3& e, const Vector3& p) {
  const Vector3 z = Vector3::UnitZ();
  seapkm::LimbSpec limb;
  limb.name = "limb" + std::to_string(index + 1);
  limb.joints = {revolute(z, b), revolute(z, e), revolute(z, p)};
  limb.bodies = {rod(0.25, b, e), rod(0.15, e, p), seapkm::BodySpec()};
  limb.actuated_joints = {0};
  return limb;
}

// Planar n-RRR in a vertical plane (xy, gravity -y): actuated base revolutes, task x, y, c;
// n = 4 is redundant (weighted minimum-norm with the given weights, empty = all 1).
inline GeneralModel make_planar_nrrr(int n = 3, std::vector<double> weights = {}) {
  GeneralModel g;
  g.name = "planar_" + std::to_string(n) + "rrr";
  g.gravity = Vector3(0.0, -9.81, 0.0);
  g.platform.home = Pose(Matrix3::Identity(), Vector3(0.0, 0.0, 0.0));
  g.platform.mass = 0.5;
  g.platform.inertia = Vector3(1e-3, 1e-3, 2e-3).asDiagonal();
  g.platform.com = Vector3(0.004, -0.003, 0.0);
  g.platform.task = {0, 1, 5};
  for (int i = 0; i < n; ++i) {
    const double phi = kPi / 2 + 2.0 * kPi * i / n;
    const Vector3 b(0.25 * std::cos(phi), 0.25 * std::sin(phi), 0.0);
    const Vector3 p(0.06 * std::cos(phi), 0.06 * std::sin(phi), 0.0);
    g.limbs.push_back(planar_rrr_limb(i, b, planar_elbow(b, p, 0.14, 0.14, 1.0), p));
    g.actuators.push_back(sea(50.0 + 10.0 * i, 0.02, 0.1 * i));
  }
  if (n > 3) {
    g.redundancy.minimum_norm = true;
    g.redundancy.weights = weights;
  }
  g.amplitude << 0.02, 0.015, 0.2, 0, 0, 0;
  return g;
}

// Planar five-bar in a vertical plane: two actuated base revolutes, a massless end pin, task x, y.
inline GeneralModel make_five_bar() {
  GeneralModel g;
  g.name = "five_bar";
  g.gravity = Vector3(0.0, -9.81, 0.0);
  g.platform.home = Pose(Matrix3::Identity(), Vector3(0.0, 0.26, 0.0));
  g.platform.task = {0, 1};  // massless platform (mass 0): free to turn about its pin
  for (int i = 0; i < 2; ++i) {
    const double s = i == 0 ? -1.0 : 1.0;
    const Vector3 b(0.075 * s, 0.0, 0.0), p = g.platform.home.r;
    g.limbs.push_back(planar_rrr_limb(i, b, planar_elbow(b, p, 0.16, 0.22, -s), p));
    g.actuators.push_back(sea(40.0, 0.01, 0.05));
  }
  g.amplitude << 0.03, 0.02, 0, 0, 0, 0;
  return g;
}

// Delta 3-RUU: actuated base revolutes tangent to the base circle, a U at the elbow and a U at
// the platform whose middle axes are parallel and normal to the forearm, task x, y, z.
inline GeneralModel make_delta() {
  GeneralModel g;
  g.name = "delta";
  g.gravity = Vector3(0.0, 0.0, -9.81);
  const double R = 0.2, r = 0.05, la = 0.25, lf = 0.55, tilt = 25.0 * kPi / 180.0;
  const double D = R + la * std::cos(tilt) - r;
  const double h = la * std::sin(tilt) + std::sqrt(lf * lf - D * D);
  g.platform.home = Pose(Matrix3::Identity(), Vector3(0.0, 0.0, -h));
  g.platform.mass = 0.4;
  g.platform.inertia = Vector3(2.5e-4, 2.5e-4, 5e-4).asDiagonal();
  g.platform.task = {0, 1, 2};
  for (int i = 0; i < 3; ++i) {
    const double phi = 2.0 * kPi * i / 3.0;
    const Vector3 radial(std::cos(phi), std::sin(phi), 0.0), t(-std::sin(phi), std::cos(phi), 0.0);
    const Vector3 b = R * radial;
    const Vector3 e = b + la * (std::cos(tilt) * radial - std::sin(tilt) * Vector3::UnitZ());
    const Vector3 p = g.platform.home.r + r * radial;
    const Vector3 n = t.cross((p - e).normalized()).normalized();
    seapkm::LimbSpec limb;
    limb.name = "arm" + std::to_string(i + 1);
    limb.joints = {revolute(t, b), revolute(t, e), revolute(n, e), revolute(n, p), revolute(t, p)};
    limb.bodies = {rod(0.35, b, e), seapkm::BodySpec(), rod(0.16, e, p), seapkm::BodySpec(), seapkm::BodySpec()};
    limb.actuated_joints = {0};
    g.limbs.push_back(limb);
    g.actuators.push_back(sea(300.0, 0.05, 0.2));
  }
  g.amplitude << 0.05, 0.04, 0.03, 0, 0, 0;
  return g;
}

inline std::vector<GeneralModel> general_models() {
  return {make_planar_nrrr(3), make_five_bar(), make_delta(), make_planar_nrrr(4, {1.0, 2.0, 0.5, 4.0})};
}

// x_i(t) = amp_i sin(w_i t + phi_i) for the model's task coordinates (rows 0..delta-1).
// (rows of coordinates outside the model's task get amplitude 0)
struct GeneralTrajectory : TaskTrajectory {
  GeneralTrajectory(const GeneralModel& g, Rng& rng) {
    for (int k = 0; k < 6; ++k) {
      amp[k] = g.amplitude[k] * rng.uniform(0.7, 1.0);
      w[k] = rng.uniform(2.0, 5.0);
      phi[k] = rng.uniform(-kPi, kPi);
    }
  }
};

}  // namespace seapkm_test
