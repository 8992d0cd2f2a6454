// Parallel kinematic manipulator: a platform joined to the ground by L limbs, each a serial chain
// whose terminal frame is the platform frame (the loop closure). Cutting the limbs at the platform
// gives a tree of L serial chains and the platform (algorithm.md section 2).
//
// Scope: spatial PKM with 6 limbs of 6 one-DOF joints each and one actuated joint per limb, so
// every limb Jacobian and the actuator matrix are square 6x6.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "seapkm/model/chain_model.hpp"

namespace seapkm {

inline constexpr int kPlatformDof = 6;

struct PlatformSpec {
  Pose home;                          // home pose of the platform frame, world
  double mass = 0.0;                  // kg
  Vector3 com = Vector3::Zero();      // platform frame
  Matrix3 inertia = Matrix3::Zero();  // about the centre of mass, platform axes
};

struct LimbSpec {
  std::string name;
  std::vector<JointSpec> joints;      // base -> platform, world coordinates at home
  std::vector<BodySpec> bodies;       // body k moves with joint k, world coordinates at home
  int actuated = -1;                  // index of the actuated joint
  std::optional<Vector3> attach;      // optional: platform-frame point on the last joint's axis
};

struct ActuatorSpec {
  double stiffness = 0.0;      // K: N/m (prismatic) or N m/rad (revolute)
  double motor_inertia = 0.0;  // M_m reflected to the joint side: kg or kg m^2
  double motor_damping = 0.0;  // D_m motor-side viscous damping: N s/m or N m s/rad
};

// Closed-form inverse kinematics data of a U-P-S limb (R R P R R R, U and S axes intersecting).
struct UpsGeometry {
  bool valid = false;
  Vector3 base_center = Vector3::Zero();      // U centre b, world
  Vector3 platform_point = Vector3::Zero();   // S centre s, platform frame
  double home_length = 0.0;                   // |s - b| at home
  Vector3 home_direction = Vector3::Zero();   // (s - b) / |s - b| at home, world
  double prismatic_sign = 1.0;                // +1 if the P axis points from b to s
};

class PkmModel {
 public:
  // Throws std::invalid_argument naming limb, joint, body or actuator and the field.
  PkmModel(const std::vector<LimbSpec>& limbs, const PlatformSpec& platform,
           const std::vector<ActuatorSpec>& actuators, const Vector3& gravity);

  int L = 0;                            // number of limbs (= actuators = 6)
  Vector3 gravity = Vector3::Zero();    // world, m/s^2
  std::vector<std::string> limb_names;  // [L]
  std::vector<ChainModel> limbs;        // [L] limb chains, tip frame = platform home pose
  std::vector<int> actuated;            // [L] actuated joint index per limb
  std::vector<UpsGeometry> ups;         // [L] closed-form IK data where the limb is U-P-S
  Pose platform_home;                   // world
  SpatialInertia platform_inertia;      // platform frame
  PlatformSpec platform_spec;
  Vector6 stiffness = Vector6::Zero();      // [L] K
  Vector6 motor_inertia = Vector6::Zero();  // [L] M_m
  Vector6 motor_damping = Vector6::Zero();  // [L] D_m
  std::vector<int> limb_dynamic_bodies;  // [L] 1 + index of the last limb body with mass (the outer
                                         //     massless bodies, e.g. of an S joint, are skipped)
  ChainModel task_chain;  // massless P_x P_y P_z R_x R_y R_z chain: task coordinates -> platform motion
};

}  // namespace seapkm
