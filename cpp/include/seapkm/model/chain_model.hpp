// Serial chain model: one-DOF joints described in the home configuration, world coordinates.
//
// Body k moves with joint k. Body frames are chosen by the model: body k's frame has world
// orientation at home and its origin on joint k's axis (revolute) or at the previous body's origin
// (prismatic); the terminal body's frame is the tip frame when one is given. The model is built
// once, validated, and never written by an algorithm.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "seapkm/lie/adjoint.hpp"
#include "seapkm/lie/inertia.hpp"

namespace seapkm {

enum class JointType { revolute, prismatic };

// Accepted physical ranges of model parameters (docs/formats.md): larger values are input errors.
inline constexpr double kMaxMass = 1e6;      // kg
inline constexpr double kMaxInertia = 1e6;   // kg m^2
inline constexpr double kMaxLength = 1e3;    // m, any coordinate of a point
inline constexpr double kMaxGravity = 1e3;   // m/s^2

struct JointSpec {
  JointType type = JointType::revolute;
  Vector3 axis = Vector3::UnitZ();   // direction, world, at home (normalised by the model)
  Vector3 point = Vector3::Zero();   // a point on the axis, world, at home (revolute only)
  double lower = -std::numeric_limits<double>::infinity();  // joint limits, rad or m
  double upper = std::numeric_limits<double>::infinity();
};

struct BodySpec {
  double mass = 0.0;                      // kg; 0 = massless body
  Vector3 com = Vector3::Zero();          // centre of mass, world, at home
  Matrix3 inertia = Matrix3::Zero();      // about the centre of mass, world axes, at home
};

class ChainModel {
 public:
  // Throws std::invalid_argument naming the joint or body index and the field.
  ChainModel(const std::vector<JointSpec>& joints, const std::vector<BodySpec>& bodies,
             const Vector3& gravity, const std::optional<Pose>& tip_home = std::nullopt);

  int n = 0;                               // number of joints (= bodies)
  Vector3 gravity = Vector3::Zero();       // world, m/s^2
  std::vector<JointType> type;             // [n]
  std::vector<Vector6> Y;                  // [n] joint screws, world, at home
  std::vector<Pose> A;                     // [n] home pose of body frame k, world
  std::vector<Pose> B;                     // [n] A_{k-1}^-1 A_k (A_{-1} = identity), constant
  std::vector<Vector6> X;                  // [n] joint screws, body-fixed: Ad_{A_k}^-1 Y_k
  std::vector<char> B_is_translation;      // [n] B_k has identity rotation (all but a tip frame)
  std::vector<ScrewKind> screw_kind;       // [n] sparsity of X_k: (e; 0), (0; e) or general (a tip frame)
  std::vector<SpatialInertia> M;           // [n] body inertia in the body frame
  std::vector<double> lower, upper;        // [n] joint limits
  std::vector<JointSpec> joint_specs;      // [n] as given (axis normalised)
  std::vector<BodySpec> body_specs;        // [n] as given

  bool massless(int k) const noexcept { return M[k].is_zero(); }
  const Pose& tip_home() const noexcept { return A[n - 1]; }
};

// Validate a body's mass properties; throws std::invalid_argument with `where` as prefix.
void validate_body(const BodySpec& body, const std::string& where);

}  // namespace seapkm
