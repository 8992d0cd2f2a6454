#include "seapkm/model/chain_model.hpp"

#include "input_error.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace seapkm {

namespace {

bool finite(const Vector3& v) { return v.allFinite(); }

using detail::fail;

}  // namespace

void validate_body(const BodySpec& body, const std::string& where) {
  if (!std::isfinite(body.mass)) fail(where + ".mass", "not a finite number");
  if (body.mass < 0.0) fail(where + ".mass", "negative mass");
  // physical ranges (docs/formats.md): beyond them products of masses, lengths and the rates of a
  // trajectory overflow or lose all precision long before a result could mean anything
  if (body.mass > kMaxMass) fail(where + ".mass", "above " + std::to_string(int(kMaxMass)) + " kg");
  if (!finite(body.com)) fail(where + ".com", "not finite");
  if (body.com.cwiseAbs().maxCoeff() > kMaxLength) fail(where + ".com", "farther than 1000 m from the origin");
  if (!body.inertia.allFinite()) fail(where + ".inertia", "not finite");
  if (body.inertia.cwiseAbs().maxCoeff() > kMaxInertia) fail(where + ".inertia", "above 1e6 kg m^2");
  const Matrix3& I = body.inertia;
  const double scale = std::max(1.0, I.cwiseAbs().maxCoeff());
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) fail(where + ".inertia", "not symmetric");
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(0.5 * (I + I.transpose()));
  const Vector3 p = eig.eigenvalues();  // principal moments, ascending
  const double tol = 1e-9 * scale;
  if (p.minCoeff() < -tol) {
    std::ostringstream s;
    s << "not positive semidefinite (smallest principal moment " << p.minCoeff() << ")";
    fail(where + ".inertia", s.str());
  }
  // each principal moment at most the sum of the other two
  if (p(2) > p(0) + p(1) + tol) {
    std::ostringstream s;
    s << "violates the triangle inequality (principal moments " << p(0) << ", " << p(1) << ", " << p(2)
      << ")";
    fail(where + ".inertia", s.str());
  }
  if (body.mass == 0.0 && p.maxCoeff() > tol) fail(where + ".inertia", "nonzero inertia on a massless body");
}

ChainModel::ChainModel(const std::vector<JointSpec>& joints, const std::vector<BodySpec>& bodies,
                       const Vector3& gravity_, const std::optional<Pose>& tip_home_)
    : gravity(gravity_) {
  if (joints.empty()) fail("joints", "a chain needs at least one joint");
  if (joints.size() != bodies.size()) {
    std::ostringstream s;
    s << "expected one body per joint (" << joints.size() << " joints, " << bodies.size() << " bodies)";
    fail("bodies", s.str());
  }
  if (!gravity.allFinite()) fail("gravity", "not finite");
  if (gravity.norm() > kMaxGravity) fail("gravity", "above 1000 m/s^2");
  n = static_cast<int>(joints.size());
  type.resize(n);
  Y.resize(n);
  A.resize(n);
  B.resize(n);
  X.resize(n);
  M.resize(n);
  lower.resize(n);
  upper.resize(n);
  joint_specs = joints;
  body_specs = bodies;

  for (int k = 0; k < n; ++k) {
    const std::string where = "joints[" + std::to_string(k) + "]";
    JointSpec& j = joint_specs[k];
    if (!finite(j.axis)) fail(where + ".axis", "not finite");
    const double norm = j.axis.norm();
    if (norm < 1e-9) fail(where + ".axis", "zero-length axis");
    j.axis /= norm;
    if (j.type == JointType::revolute && !finite(j.point)) fail(where + ".point", "not finite");
    if (j.type == JointType::revolute && j.point.cwiseAbs().maxCoeff() > kMaxLength)
      fail(where + ".point", "farther than 1000 m from the origin");
    if (std::isnan(j.lower) || std::isnan(j.upper)) fail(where + ".limits", "NaN limit");
    if (j.lower > j.upper) fail(where + ".limits", "lower limit above upper limit");
    if (j.lower > 0.0 || j.upper < 0.0) fail(where + ".limits", "the home configuration (0) is outside the limits");
    type[k] = j.type;
    lower[k] = j.lower;
    upper[k] = j.upper;
    if (j.type == JointType::revolute) {
      Y[k] << j.axis, j.point.cross(j.axis);
    } else {
      Y[k] << Vector3::Zero(), j.axis;
    }
    validate_body(bodies[k], "bodies[" + std::to_string(k) + "]");
  }

  // body frames: world orientation, origin on the joint axis (revolute) or inherited (prismatic)
  Vector3 origin = Vector3::Zero();
  for (int k = 0; k < n; ++k) {
    if (type[k] == JointType::revolute) {
      // the point on the axis closest to the given point keeps numbers small
      origin = joint_specs[k].point;
    }
    A[k] = Pose(Matrix3::Identity(), origin);
  }
  if (tip_home_) {
    if (!tip_home_->R.allFinite() || !tip_home_->r.allFinite()) fail("tip", "not finite");
    const Matrix3 RtR = tip_home_->R.transpose() * tip_home_->R;
    if ((RtR - Matrix3::Identity()).cwiseAbs().maxCoeff() > 1e-9 || tip_home_->R.determinant() < 0.0)
      fail("tip", "orientation is not a rotation matrix");
    A[n - 1] = *tip_home_;
  }
  for (int k = 0; k < n; ++k) {
    B[k] = (k == 0 ? Pose() : A[k - 1].inverse()) * A[k];
    B_is_translation.push_back(B[k].R == Matrix3::Identity());
    X[k] = Ad_inv_apply(A[k], Y[k]);
    // body frames with the origin on the axis make the screw sparse: the recursions use it
    screw_kind.push_back(X[k].tail<3>().isZero(0.0)   ? ScrewKind::rotation
                         : X[k].head<3>().isZero(0.0) ? ScrewKind::translation
                                                      : ScrewKind::general);
    const BodySpec& b = bodies[k];
    // body data are world at home: express in body frame k
    const Pose Ainv = A[k].inverse();
    M[k] = SpatialInertia::from_com(b.mass, Ainv.act(b.com), A[k].R.transpose() * b.inertia * A[k].R);
  }
}

}  // namespace seapkm
