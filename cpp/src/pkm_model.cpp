#include "seapkm/model/pkm_model.hpp"

#include "input_error.hpp"

#include <algorithm>
#include "seapkm/algorithm/limb_inverse_kinematics.hpp"
#include "seapkm/model/pkm_topology.hpp"
#include "chain_lanes_glue.hpp"
#include "ups_lanes_glue.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace seapkm {

namespace {

using detail::fail;

// The platform's home pose, checked before anything is built from it.
const Pose& validated_home(const Pose& home) {
  if (!home.r.allFinite()) fail("platform.position", "not finite");
  const Matrix3 RtR = home.R.transpose() * home.R;
  if (!home.R.allFinite() || (RtR - Matrix3::Identity()).cwiseAbs().maxCoeff() > 1e-9 || home.R.determinant() < 0.0)
    fail("platform.rpy", "home orientation is not a rotation");
  return home;
}

// The virtual chain whose joint values are the task coordinates (x, y, z, a, b, c):
// C_p = Trans(p0 + (x, y, z)) R_home Rx(a) Ry(b) Rz(c).
ChainModel make_task_chain(const Pose& home) {
  std::vector<JointSpec> joints(6);
  for (int k = 0; k < 3; ++k) {
    joints[k].type = JointType::prismatic;
    joints[k].axis = Vector3::Unit(k);
    joints[3 + k].type = JointType::revolute;
    joints[3 + k].axis = home.R.col(k);
    joints[3 + k].point = home.r;
  }
  return ChainModel(joints, std::vector<BodySpec>(6), Vector3::Zero(), home);
}

// distance between two lines (p1 + s e1, p2 + t e2) and the midpoint of the common perpendicular
double line_distance(const Vector3& p1, const Vector3& e1, const Vector3& p2, const Vector3& e2,
                     Vector3* midpoint) {
  const Vector3 n = e1.cross(e2);
  const double nn = n.squaredNorm();
  if (nn < 1e-12) return (p2 - p1).cross(e1).norm();  // parallel
  const Vector3 d = p2 - p1;
  const double s = d.cross(e2).dot(n) / nn;
  const double t = d.cross(e1).dot(n) / nn;
  const Vector3 a = p1 + s * e1, b = p2 + t * e2;
  *midpoint = 0.5 * (a + b);
  return (a - b).norm();
}

// The platform point a limb's last joints hold in place: the centre of a final spherical joint
// (three revolute axes through one point) or universal joint (two), where the limb's point of
// attachment is unique. Empty when the limb ends in a single revolute or a prismatic joint (then
// only the axis is determined). Tolerance 1e-9 m: the axes of a model are exact to its input.
std::optional<Vector3> terminal_joint_centre(const std::vector<JointSpec>& joints) {
  const int n = static_cast<int>(joints.size());
  if (n < 2 || joints[n - 1].type != JointType::revolute || joints[n - 2].type != JointType::revolute)
    return std::nullopt;
  const JointSpec& a = joints[n - 2];
  const JointSpec& b = joints[n - 1];
  if (a.axis.normalized().cross(b.axis.normalized()).squaredNorm() < 1e-12) return std::nullopt;  // parallel
  Vector3 centre;
  if (!(line_distance(a.point, a.axis.normalized(), b.point, b.axis.normalized(), &centre) <= 1e-9))
    return std::nullopt;
  return centre;
}

UpsGeometry detect_ups(const ChainModel& chain, const Pose& platform_home) {
  UpsGeometry g;
  if (chain.n != 6) return g;
  const JointType R = JointType::revolute, P = JointType::prismatic;
  const JointType pattern[6] = {R, R, P, R, R, R};
  for (int k = 0; k < 6; ++k)
    if (chain.type[k] != pattern[k]) return g;
  const auto& j = chain.joint_specs;
  const double tol = 1e-9;
  Vector3 b, s, s2;
  if (line_distance(j[0].point, j[0].axis, j[1].point, j[1].axis, &b) > tol) return g;
  if (j[0].axis.cross(j[1].axis).norm() < 1e-6) return g;
  if (line_distance(j[3].point, j[3].axis, j[4].point, j[4].axis, &s) > tol) return g;
  if (line_distance(j[4].point, j[4].axis, j[5].point, j[5].axis, &s2) > tol) return g;
  if ((s - s2).norm() > tol) return g;
  const Vector3 leg = s - b;
  const double len = leg.norm();
  if (len < 1e-6) return g;
  const Vector3 d = leg / len;
  if (d.cross(j[2].axis).norm() > 1e-9) return g;  // the P axis must lie along the leg
  g.valid = true;
  g.base_center = b;
  g.platform_point = platform_home.inverse().act(s);
  g.home_length = len;
  g.home_direction = d;
  g.prismatic_sign = d.dot(j[2].axis) > 0.0 ? 1.0 : -1.0;
  set_ups_second_branches(j, g);
  return g;
}

}  // namespace

PkmModel::PkmModel(const std::vector<LimbSpec>& limb_specs, const PlatformSpec& platform,
                   const std::vector<ActuatorSpec>& actuators, const Vector3& gravity_,
                   const RedundancySpec& redundancy)
    : gravity(gravity_), platform_home(platform.home), platform_spec(platform),
      task_chain(make_task_chain(validated_home(platform.home))) {
  if (!gravity.allFinite()) fail("gravity", "not finite");
  if (gravity.norm() > kMaxGravity) fail("gravity", "above 1000 m/s^2");
  if (platform.home.r.cwiseAbs().maxCoeff() > kMaxLength) fail("platform.position", "farther than 1000 m from the origin");
  // task coordinates: an ordered, non-empty subset of x y z a b c
  task_axes = platform.task;
  if (task_axes.empty()) fail("platform.task", "expected at least one task coordinate of x, y, z, a, b, c");
  for (size_t i = 0; i < task_axes.size(); ++i) {
    if (task_axes[i] < 0 || task_axes[i] > 5) fail("platform.task", "unknown task coordinate index " + std::to_string(task_axes[i]));
    if (i > 0 && task_axes[i] <= task_axes[i - 1])
      fail("platform.task", "task coordinates must be distinct and in the order x, y, z, a, b, c");
  }
  task_dof = static_cast<int>(task_axes.size());
  if (limb_specs.empty()) fail("limbs", "expected at least one limb");
  {
    BodySpec body{platform.mass, platform.com, platform.inertia};
    validate_body(body, "platform");
    platform_inertia = SpatialInertia::from_com(platform.mass, platform.com, platform.inertia);
  }
  L = static_cast<int>(limb_specs.size());
  limbs.reserve(L);
  limb_actuator_begin.push_back(0);
  for (int l = 0; l < L; ++l) {
    const LimbSpec& spec = limb_specs[l];
    const std::string where = "limbs[" + std::to_string(l) + "]";
    limb_names.push_back(spec.name.empty() ? "limb" + std::to_string(l + 1) : spec.name);
    const int n = static_cast<int>(spec.joints.size());
    if (n < 1) fail(where + ".joints", "expected at least one joint");
    if (n > kMaxLimbJoints) {
      std::ostringstream s;
      s << n << " one-DOF joints cannot be independent (a limb moves its platform in 6 dimensions at most)";
      fail(where + ".joints", s.str());
    }
    try {
      limbs.emplace_back(spec.joints, spec.bodies, gravity, platform.home);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + "." + e.what());
    }
    std::vector<int> act = spec.actuated_joints;
    if (act.empty() && spec.actuated >= 0) act.push_back(spec.actuated);
    for (size_t i = 0; i < act.size(); ++i) {
      if (act[i] < 0 || act[i] >= n)
        fail(where + ".joints", "actuated joint index " + std::to_string(act[i]) + " out of range");
      if (i > 0 && act[i] <= act[i - 1]) fail(where + ".joints", "actuated joint indices must be increasing");
      actuator_limb.push_back(l);
      actuator_joint.push_back(act[i]);
    }
    limb_actuator_begin.push_back(static_cast<int>(actuator_limb.size()));
    // loop closure: an optional platform attachment point must be the centre of a final
    // spherical/universal joint, or lie on the last revolute's axis, at home (docs/formats.md)
    if (spec.attach) {
      const JointSpec& last = limbs.back().joint_specs.back();
      const Vector3 p = platform.home.act(*spec.attach);
      if (const std::optional<Vector3> centre = terminal_joint_centre(limbs.back().joint_specs)) {
        const double dist = (p - *centre).norm();
        if (!(dist <= 1e-6)) {
          std::ostringstream s;
          s << "the limb does not close at home: attachment point is " << dist
            << " m from the centre of the limb's final spherical/universal joint at [" << (*centre)(0) << ", "
            << (*centre)(1) << ", " << (*centre)(2) << "] (world; tolerance 1e-6 m)";
          fail(where + ".attach", s.str());
        }
      } else {
        const double dist =
            last.type == JointType::revolute ? (p - last.point).cross(last.axis.normalized()).norm() : 0.0;
        if (!(dist <= 1e-6)) {
          std::ostringstream s;
          s << "the limb does not close at home: attachment point is " << dist
            << " m from the last joint's axis (tolerance 1e-6 m)";
          fail(where + ".attach", s.str());
        }
      }
    }
    ups.push_back(detect_ups(limbs.back(), platform.home));
    {
      const ChainModel& c = limbs.back();
      int n_full = c.n;
      while (n_full > 0 && c.massless(n_full - 1)) --n_full;
      limb_dynamic_bodies.push_back(n_full);
    }
  }
  n_actuators = static_cast<int>(actuator_limb.size());
  {
    std::ostringstream s;
    if (n_actuators < task_dof) {
      s << "under-actuated: " << n_actuators << " actuated joint(s) for " << task_dof
        << " task coordinate(s); mark at least " << task_dof << " joints 'actuated: true'";
      fail("limbs", s.str());
    }
    if (n_actuators > kMaxActuators) {
      s << n_actuators << " actuated joints, at most " << kMaxActuators << " are supported";
      fail("limbs", s.str());
    }
    if (static_cast<int>(actuators.size()) != n_actuators) {
      s << "expected one entry per actuated joint (" << n_actuators << ", in limb order then joint order), got "
        << actuators.size();
      fail("actuators", s.str());
    }
  }
  redundant = n_actuators > task_dof;
  if (redundant && !redundancy.minimum_norm) {
    std::ostringstream s;
    s << "redundant actuation (" << n_actuators << " actuators for " << task_dof
      << " task coordinates) needs a rule for u: add 'redundancy: minimum-norm' (and optionally 'weights')";
    fail("actuators", s.str());
  }
  if (!redundant && redundancy.minimum_norm) {
    std::ostringstream s;
    s << "the model is not redundantly actuated (" << n_actuators << " actuators, " << task_dof
      << " task coordinates): remove 'redundancy'";
    fail("actuators.redundancy", s.str());
  }
  if (!redundancy.weights.empty() && !redundant) fail("actuators.weights", "only for a redundantly actuated model");
  if (!redundancy.weights.empty() && static_cast<int>(redundancy.weights.size()) != n_actuators) {
    std::ostringstream s;
    s << "expected one weight per actuator (" << n_actuators << "), got " << redundancy.weights.size();
    fail("actuators.weights", s.str());
  }
  stiffness.resize(n_actuators);
  motor_inertia.resize(n_actuators);
  motor_damping.resize(n_actuators);
  actuator_weights = ActuatorVector::Ones(n_actuators);
  for (int i = 0; i < n_actuators; ++i) {
    const ActuatorSpec& a = actuators[i];
    const std::string aw = "actuators[" + std::to_string(i) + "]";
    // ranges: K in (0, 1e12], M_m in (0, 1e9], D_m in [0, 1e12] (docs/formats.md)
    if (!(a.stiffness > 0.0) || !(a.stiffness <= 1e12)) fail(aw + ".stiffness", "must be positive and at most 1e12");
    if (!(a.motor_inertia > 0.0) || !(a.motor_inertia <= 1e9))
      fail(aw + ".motor_inertia", "must be positive and at most 1e9");
    if (!(a.motor_damping >= 0.0) || !(a.motor_damping <= 1e12))
      fail(aw + ".motor_damping", "must be non-negative and at most 1e12");
    stiffness[i] = a.stiffness;
    motor_inertia[i] = a.motor_inertia;
    motor_damping[i] = a.motor_damping;
    if (!redundancy.weights.empty()) {
      const double w = redundancy.weights[i];
      if (!(w > 0.0) || !std::isfinite(w))
        fail("actuators.weights[" + std::to_string(i) + "]", "must be positive and finite");
      actuator_weights[i] = w;
    }
  }
  twist_space_square = task_dof == kPlatformDof && n_actuators == kPlatformDof;
  massless_free_directions = check_topology(*this);
  lane_model = make_lane_model(*this);
  chain_lane_model = make_chain_lane_model(*this);
}

}  // namespace seapkm
