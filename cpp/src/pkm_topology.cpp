#include "seapkm/model/pkm_topology.hpp"

#include "input_error.hpp"

#include <Eigen/SVD>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "seapkm/algorithm/jacobian_derivatives.hpp"
#include "seapkm/algorithm/twist_derivatives.hpp"

namespace seapkm {

namespace {

constexpr double kRankTolerance = 1e-8;  // relative to the largest singular value
constexpr double kRangeTolerance = 1e-8;  // residual of a unit screw outside a range

using MatrixX = Eigen::MatrixXd;

using detail::fail;

std::string limb_where(const PkmModel& m, int l) { return "limbs[" + std::to_string(l) + "] (" + m.limb_names[l] + ")"; }

// Terminal Jacobian of a chain at q = 0 (home), platform frame.
MatrixX home_jacobian(const ChainModel& chain) {
  ChainData data(chain);
  forward_kinematics(chain, data, Eigen::VectorXd::Zero(chain.n));
  terminal_jacobian(chain, data);
  return data.J;
}

// Orthonormal basis of the null space of M (columns), relative tolerance on singular values.
MatrixX null_space(const MatrixX& M) {
  Eigen::JacobiSVD<MatrixX> svd(M, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  const double smax = s.size() ? std::max(s[0], 1e-300) : 1.0;
  int rank = 0;
  for (int i = 0; i < s.size(); ++i)
    if (s[i] > kRankTolerance * std::max(smax, 1.0)) ++rank;
  return svd.matrixV().rightCols(M.cols() - rank);
}

int rank_of(const MatrixX& M) {
  if (M.cols() == 0) return 0;
  Eigen::JacobiSVD<MatrixX> svd(M);
  const auto& s = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < s.size(); ++i)
    if (s[i] > kRankTolerance * std::max(s[0], 1.0)) ++rank;
  return rank;
}

// Words for a platform twist xi (platform frame at home): a rotation axis or a translation, world.
std::string describe_twist(const PkmModel& m, const Vector6& xi) {
  const Matrix3& R = m.platform_home.R;
  const Vector3 w = R * xi.head<3>(), v = R * xi.tail<3>();
  char buf[200];
  if (w.norm() > 1e-9 * std::max(1.0, v.norm())) {
    // body twist (w_b; v_b): the axis passes through p = r + R (w_b x v_b) / |w_b|^2
    const Vector3 p = m.platform_home.r + R * (xi.head<3>().cross(xi.tail<3>()) / xi.head<3>().squaredNorm());
    const Vector3 e = w.normalized();
    std::snprintf(buf, sizeof buf, "rotate about the axis (%.3g, %.3g, %.3g) through (%.4g, %.4g, %.4g) m", e.x(),
                  e.y(), e.z(), p.x(), p.y(), p.z());
  } else {
    const Vector3 e = v.normalized();
    std::snprintf(buf, sizeof buf, "translate along (%.3g, %.3g, %.3g)", e.x(), e.y(), e.z());
  }
  return buf;
}

// Rows M_k V_k(xi) of every body k of a limb for the platform twist xi (6 columns): the limb's
// momentum along a platform motion, zero where that motion moves no limb mass.
MatrixX limb_momentum_map(const ChainModel& chain, const MatrixX& J_plus) {
  ChainData data(chain);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(chain.n);
  forward_kinematics(chain, data, zero);
  MatrixX map = MatrixX::Zero(6 * chain.n, 6);
  for (int c = 0; c < 6; ++c) {
    const Eigen::VectorXd dq = J_plus.col(c);
    twist_derivatives(chain, data, dq, zero, zero, zero, 0, false);
    for (int k = 0; k < chain.n; ++k) map.block(6 * k, c, 6, 1) = chain.M[k].apply(data.V[k]);
  }
  return map;
}

// Second-order consistency at home along the task velocity dx (dx^(2) = 0): the limb's rate
// equation J d2q = dV_p - dJ dq must have a right-hand side in range(J). Mechanisms whose platform
// drifts off the task coordinates at second order (3-RPS, 3-PRS: parasitic motion) fail here.
double second_order_residual(const PkmModel& m, int l, const MatrixX& J, const MatrixX& J_plus,
                             const Eigen::VectorXd& dx_full) {
  ChainData task(m.task_chain);
  const Eigen::VectorXd zero6 = Eigen::VectorXd::Zero(6);
  forward_kinematics(m.task_chain, task, zero6);
  terminal_jacobian(m.task_chain, task);
  jacobian_derivatives(m.task_chain, task, dx_full, zero6, zero6, 1);
  const Eigen::VectorXd V = task.J * dx_full;
  const Eigen::VectorXd dV = task.dJ * dx_full;  // d/dt (J dx) with d2x = 0
  const ChainModel& chain = m.limbs[l];
  ChainData data(chain);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(chain.n);
  forward_kinematics(chain, data, zero);
  terminal_jacobian(chain, data);
  const Eigen::VectorXd dq = J_plus * V;
  jacobian_derivatives(chain, data, dq, zero, zero, 1);
  const Eigen::VectorXd rhs = dV - data.dJ * dq;
  return (rhs - J * (J_plus * rhs)).norm() / std::max(rhs.norm() + V.squaredNorm(), 1e-300);
}

}  // namespace

std::vector<Vector6> check_topology(const PkmModel& m) {
  const int nt = m.task_dof;
  // task screws at home: the task chain's Jacobian at x = 0, columns of the task coordinates
  const MatrixX J_task = home_jacobian(m.task_chain);
  MatrixX H(6, nt);
  for (int i = 0; i < nt; ++i) H.col(i) = J_task.col(m.task_axes[i]);

  MatrixX projectors(6 * m.L, 6);       // stacked I - J_l J_l^+
  MatrixX JIK(m.n_actuators, nt);
  MatrixX momentum(6, 6);  // platform and limb bodies: M xi and M_k V_k(xi)
  momentum = m.platform_inertia.matrix();
  for (int l = 0; l < m.L; ++l) {
    const MatrixX J = home_jacobian(m.limbs[l]);
    const int n = static_cast<int>(J.cols());
    const int r = rank_of(J);
    if (r < n) {
      std::ostringstream s;
      s << "the " << n << " joints are not independent at home (Jacobian rank " << r
        << "): remove or re-orient a joint";
      fail(limb_where(m, l) + ".joints", s.str());
    }
    const MatrixX J_plus = (J.transpose() * J).ldlt().solve(J.transpose());  // n x 6
    const MatrixX P = MatrixX::Identity(6, 6) - J * J_plus;
    projectors.middleRows(6 * l, 6) = P;
    for (int i = 0; i < nt; ++i) {
      const double residual = (P * H.col(i)).norm() / H.col(i).norm();
      if (residual > kRangeTolerance) {
        std::ostringstream s;
        s << "cannot follow task coordinate '" << kTaskNames[m.task_axes[i]] << "' at home (residual " << residual
          << " outside the range of the limb Jacobian): its joints do not allow that platform motion; remove the "
             "coordinate from platform.task or change the limb (platforms with parasitic motion, e.g. 3-RPS or "
             "3-PRS, are not supported)";
        fail(limb_where(m, l), s.str());
      }
    }
    // second order, along every task direction and every pair of them
    for (int i = 0; i < nt; ++i)
      for (int j = i; j < nt; ++j) {
        Eigen::VectorXd dx = Eigen::VectorXd::Zero(6);
        dx[m.task_axes[i]] += 1.0;
        dx[m.task_axes[j]] += 1.0;
        const double residual = second_order_residual(m, l, J, J_plus, dx);
        if (residual > 1e-7) {
          std::ostringstream s;
          s << "cannot follow a motion along task coordinates '" << kTaskNames[m.task_axes[i]] << "' and '"
            << kTaskNames[m.task_axes[j]] << "' beyond first order at home (relative residual " << residual
            << " of its acceleration equation): the platform would leave the task coordinates (parasitic "
               "motion, as in 3-RPS or 3-PRS mechanisms, is not supported)";
          fail(limb_where(m, l), s.str());
        }
      }
    const MatrixX limb_map = limb_momentum_map(m.limbs[l], J_plus);
    momentum.conservativeResize(momentum.rows() + limb_map.rows(), 6);
    momentum.bottomRows(limb_map.rows()) = limb_map;
    const MatrixX G = J_plus * H;  // dq_l / dx
    for (int i = m.limb_actuator_begin[l]; i < m.limb_actuator_begin[l + 1]; ++i)
      JIK.row(i) = G.row(m.actuator_joint[i]);
  }

  // 3. locking the actuators fixes the platform
  {
    Eigen::JacobiSVD<MatrixX> svd(JIK, Eigen::ComputeFullV);
    const auto& s = svd.singularValues();
    const double smin = s[nt - 1], smax = s[0];
    if (!(smin > kRankTolerance * smax)) {
      const Eigen::VectorXd dir = svd.matrixV().col(nt - 1);
      std::ostringstream msg;
      msg << "locking the actuated joints does not fix the platform: it stays free along the task direction (";
      for (int i = 0; i < nt; ++i) {
        char buf[48];
        std::snprintf(buf, sizeof buf, "%s%s %.3g", i ? ", " : "", kTaskNames[m.task_axes[i]], dir[i]);
        msg << buf;
      }
      msg << ") (actuator Jacobian J_IK singular at home, condition number " << (smin > 0 ? smax / smin : INFINITY)
          << "); actuate another joint";
      fail("actuators", msg.str());
    }
  }

  // 4. no freedom beyond the task coordinates, except where the platform carries no inertia
  const MatrixX free_all = null_space(projectors);  // basis of the intersection of the limb ranges
  std::vector<Vector6> massless;
  if (free_all.cols() > nt) {
    MatrixX with_inertia(projectors.rows() + momentum.rows(), 6);
    with_inertia << projectors, momentum;
    const MatrixX free_massless = null_space(with_inertia);
    MatrixX spanned(6, nt + free_massless.cols());
    spanned << H, free_massless;
    if (rank_of(spanned) < free_all.cols()) {
      // a free direction outside span(H) + massless freedom: the part of the basis orthogonal to it
      Eigen::JacobiSVD<MatrixX> svd(spanned, Eigen::ComputeFullU);
      const int r = rank_of(spanned);
      const MatrixX Uc = svd.matrixU().rightCols(6 - r);
      const MatrixX comp = Uc * (Uc.transpose() * free_all);
      Eigen::JacobiSVD<MatrixX> svd2(comp, Eigen::ComputeFullU);
      const Vector6 xi = svd2.matrixU().col(0);
      fail("platform.task", "the limbs leave the platform free to " + describe_twist(m, xi) +
                                " (world, at home), a motion no task coordinate describes and along which the "
                                "platform or a limb body has inertia: add the coordinate to platform.task or constrain it");
    }
    for (int k = 0; k < free_massless.cols(); ++k) {
      // keep the massless directions that span(H) does not already contain
      MatrixX test(6, nt + 1);
      test << H, free_massless.col(k);
      if (rank_of(test) > nt) massless.push_back(free_massless.col(k));
    }
  }
  return massless;
}

}  // namespace seapkm
