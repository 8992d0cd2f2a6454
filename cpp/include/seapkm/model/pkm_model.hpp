// Parallel kinematic manipulator: a platform joined to the ground by L limbs, each a serial chain
// whose terminal frame is the platform frame (the loop closure). Cutting the limbs at the platform
// gives a tree of L serial chains and the platform (docs/theory.md, sections 2 and 9).
//
// Scope: any number L >= 1 of limbs of 1..6 independent one-DOF joints; a platform with delta
// task coordinates, an ordered subset of (x, y, z, a, b, c); any joint may be actuated (n_a >= delta
// actuators in all, n_a > delta is redundant actuation, solved by the weighted minimum-norm rule).
// Out of scope: platforms whose motion is not one of these task subsets (3-RPS, 3-PRS with
// parasitic motion), which the topology checks reject.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "seapkm/model/chain_model.hpp"

namespace seapkm {

inline constexpr int kPlatformDof = 6;    // platform twists are 6-vectors
inline constexpr int kMaxLimbJoints = 6;  // more one-DOF joints cannot be independent
inline constexpr int kMaxActuators = 16;  // fixed capacity of the per-actuator vectors (no allocation)

// Per-actuator vectors: n_a entries, storage for kMaxActuators inline (never on the heap).
using ActuatorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxActuators, 1>;

// Names of the six task coordinates, index 0..5: translation along world x, y, z from home and
// rotations R_home Rx(a) Ry(b) Rz(c).
inline constexpr const char* kTaskNames[6] = {"x", "y", "z", "a", "b", "c"};

struct PlatformSpec {
  Pose home;                          // home pose of the platform frame, world
  double mass = 0.0;                  // kg
  Vector3 com = Vector3::Zero();      // platform frame
  Matrix3 inertia = Matrix3::Zero();  // about the centre of mass, platform axes
  std::vector<int> task = {0, 1, 2, 3, 4, 5};  // task coordinates: increasing indices into kTaskNames
};

struct LimbSpec {
  std::string name;
  std::vector<JointSpec> joints;      // base -> platform, world coordinates at home
  std::vector<BodySpec> bodies;       // body k moves with joint k, world coordinates at home
  std::vector<int> actuated_joints;   // indices of the actuated joints (any number, increasing)
  int actuated = -1;                  // shorthand for one actuated joint (used if actuated_joints is empty)
  std::optional<Vector3> attach;      // optional: platform-frame point on the last joint's axis
};

struct ActuatorSpec {
  double stiffness = 0.0;      // K: N/m (prismatic) or N m/rad (revolute)
  double motor_inertia = 0.0;  // M_m reflected to the joint side: kg or kg m^2
  double motor_damping = 0.0;  // D_m motor-side viscous damping: N s/m or N m s/rad
};

// How u is chosen when there are more actuators than task coordinates.
struct RedundancySpec {
  bool minimum_norm = false;    // minimise sum_i w_i u_i^2 subject to J_IK^T u = b
  std::vector<double> weights;  // w_i > 0 per actuator; empty = all 1
};

// Closed-form inverse kinematics data of a U-P-S limb (R R P R R R, U and S axes intersecting).
struct UpsGeometry {
  bool valid = false;
  Vector3 base_center = Vector3::Zero();      // U centre b, world
  Vector3 platform_point = Vector3::Zero();   // S centre s, platform frame
  double home_length = 0.0;                   // |s - b| at home
  Vector3 home_direction = Vector3::Zero();   // (s - b) / |s - b| at home, world
  double prismatic_sign = 1.0;                // +1 if the P axis points from b to s
  // The second solution of a two-axis subproblem from the first, without trigonometry
  // (docs/theory.md section 4, "The second branch"): where the two axes are perpendicular and the
  // turned vector is perpendicular to the second, the other U solution is (q1 + pi, u_phi - q2)
  // and the other S solution (q4 + pi, s_phi - q5, q6 + s_psi). Otherwise both are solved.
  bool u_mirror = false;
  double u_phi = 0.0;
  bool s_mirror = false;
  double s_phi = 0.0, s_psi = 0.0;
};

namespace lanes {
struct LaneModel;  // the six U-P-S limbs as SIMD lanes (cpp/src/ups_lanes.hpp)
}
namespace chain_lanes {
struct Model;  // limbs of fewer than six joints grouped into SIMD lanes (cpp/src/chain_lanes.hpp)
}

class PkmModel {
 public:
  // Validates everything, including the topology at home (model/pkm_topology.hpp); throws
  // std::invalid_argument with a one-line message naming the limb, joint, actuator, task
  // coordinate or field.
  PkmModel(const std::vector<LimbSpec>& limbs, const PlatformSpec& platform,
           const std::vector<ActuatorSpec>& actuators, const Vector3& gravity,
           const RedundancySpec& redundancy = RedundancySpec());

  int L = 0;                            // number of limbs
  int task_dof = 0;                     // delta, number of task coordinates
  int n_actuators = 0;                  // n_a
  std::vector<int> task_axes;           // [delta] indices into kTaskNames
  Vector3 gravity = Vector3::Zero();    // world, m/s^2
  std::vector<std::string> limb_names;  // [L]
  std::vector<ChainModel> limbs;        // [L] limb chains, tip frame = platform home pose
  std::vector<int> actuator_limb;       // [n_a] limb of actuator i (limb order, then joint order)
  std::vector<int> actuator_joint;      // [n_a] joint index of actuator i in its limb
  std::vector<int> limb_actuator_begin; // [L + 1] actuators of limb l: begin[l] .. begin[l + 1] - 1
  std::vector<UpsGeometry> ups;         // [L] closed-form IK data where the limb is U-P-S
  Pose platform_home;                   // world
  SpatialInertia platform_inertia;      // platform frame
  PlatformSpec platform_spec;
  ActuatorVector stiffness;             // [n_a] K
  ActuatorVector motor_inertia;         // [n_a] M_m
  ActuatorVector motor_damping;         // [n_a] D_m
  bool redundant = false;               // n_a > delta (weighted minimum-norm u)
  ActuatorVector actuator_weights;      // [n_a] w_i of the minimum-norm rule (1 if not redundant)
  // The hexapod case (delta = 6, n_a = 6): the actuation equations are solved in platform-twist
  // space, A u = b, without the task-chain Jacobian (docs/theory.md section 9).
  bool twist_space_square = false;
  std::vector<int> limb_dynamic_bodies;  // [L] 1 + index of the last limb body with mass (the outer
                                         //     massless bodies, e.g. of an S joint, are skipped)
  // The six limbs' constants as SIMD lanes (seapkm/algorithm/simd.hpp); null unless the model is a
  // hexapod of six U-P-S limbs of the same structure
  std::shared_ptr<const lanes::LaneModel> lane_model;
  // The limbs grouped by equal structure into SIMD lanes (cpp/src/chain_lanes.hpp); null for the
  // hexapod of six U-P-S limbs (lane_model), for more than 32 limbs or more than 4 limb structures
  std::shared_ptr<const chain_lanes::Model> chain_lane_model;
  ChainModel task_chain;  // massless P_x P_y P_z R_x R_y R_z chain: task coordinates -> platform motion
  // Directions the limbs leave free that no task coordinate describes, allowed because the
  // platform carries no inertia along them (e.g. the end pin of a five-bar): [k] twists at home,
  // platform frame. Informative only.
  std::vector<Vector6> massless_free_directions;
};

}  // namespace seapkm
