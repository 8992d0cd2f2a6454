#include "seapkm/algorithm/jacobian_derivatives.hpp"

namespace seapkm {

void terminal_jacobian(const ChainModel& model, ChainData& data) noexcept {
  // J_k = Ad_{C_n^-1 C_k} X_k = Ad_{C_n}^-1 (Ad_{C_k} X_k): the world screw of joint k from the
  // world poses of the forward kinematics, then expressed in the terminal frame n. For a screw
  // through the body origin, X = (e; 0), the world screw is (w; r_k x w) with w = R_k e, so
  // J_k = (R_n^T w; R_n^T ((r_k - r_n) x w)); no pose products or inverses are formed.
  const int n = model.n;
  const Pose& C_n = data.C[n - 1];
  data.J.col(n - 1) = model.X[n - 1];
  for (int k = n - 2; k >= 0; --k) {
    const Pose& C_k = data.C[k];
    const Vector6& X = model.X[k];
    Vector3 w, m;  // angular part and moment about the terminal origin, world axes
    if (model.screw_kind[k] == ScrewKind::rotation) {
      w.noalias() = C_k.R * X.head<3>();
      m = (C_k.r - C_n.r).cross(w);
    } else if (model.screw_kind[k] == ScrewKind::translation) {
      w.setZero();
      m.noalias() = C_k.R * X.tail<3>();
    } else {
      w.noalias() = C_k.R * X.head<3>();
      m.noalias() = C_k.R * X.tail<3>();
      m += (C_k.r - C_n.r).cross(w);
    }
    data.J.col(k).head<3>().noalias() = C_n.R.transpose() * w;
    data.J.col(k).tail<3>().noalias() = C_n.R.transpose() * m;
  }
}

void jacobian_derivatives(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                          const ConstVectorRef& d2q, const ConstVectorRef& d3q, int order) noexcept {
  Vector6 S = Vector6::Zero(), dS = Vector6::Zero(), d2S = Vector6::Zero();
  for (int k = model.n - 1; k >= 0; --k) {
    const Vector6 J = data.J.col(k);
    const Vector6 dJ = ad_apply(J, S);
    data.dJ.col(k) = dJ;
    if (order >= 2) {
      const Vector6 d2J = ad_apply(dJ, S) + ad_apply(J, dS);
      data.d2J.col(k) = d2J;
      if (order >= 3) {
        data.d3J.col(k) = ad_apply(d2J, S) + 2.0 * ad_apply(dJ, dS) + ad_apply(J, d2S);
        d2S += d2J * dq[k] + 2.0 * dJ * d2q[k] + J * d3q[k];
      }
      dS += dJ * dq[k] + J * d2q[k];
    }
    S += J * dq[k];
  }
}

void jacobian_derivative_order(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                               const ConstVectorRef& d2q, const ConstVectorRef& d3q, int order) noexcept {
  // the same sums as jacobian_derivatives, one order per call; the suffix sums S_k, dS_k of the
  // lower orders are kept in data.S, data.dS
  Vector6 T = Vector6::Zero();  // suffix sum of this order, over j > k
  for (int k = model.n - 1; k >= 0; --k) {
    const Vector6 J = data.J.col(k);
    if (k == model.n - 1) {
      // the terminal joint's column is constant in the terminal frame (its suffix sums are zero)
      if (order == 1) {
        data.S[k].setZero();
        data.dJ.col(k).setZero();
        T = J * dq[k];
      } else if (order == 2) {
        data.dS[k].setZero();
        data.d2J.col(k).setZero();
        T = J * d2q[k];
      } else {
        data.d2S[k].setZero();
        data.d3J.col(k).setZero();
        T = J * d3q[k];
      }
      continue;
    }
    if (order == 1) {
      data.S[k] = T;
      const Vector6 dJ = ad_apply(J, T);
      data.dJ.col(k) = dJ;
      T += J * dq[k];
    } else if (order == 2) {
      data.dS[k] = T;
      const Vector6 dJ = data.dJ.col(k);
      const Vector6 d2J = ad_apply(dJ, data.S[k]) + ad_apply(J, T);
      data.d2J.col(k) = d2J;
      T += dJ * dq[k] + J * d2q[k];
    } else {
      data.d2S[k] = T;
      const Vector6 dJ = data.dJ.col(k);
      const Vector6 d2J = data.d2J.col(k);
      data.d3J.col(k) = ad_apply(d2J, data.S[k]) + 2.0 * ad_apply(dJ, data.dS[k]) + ad_apply(J, T);
      T += d2J * dq[k] + 2.0 * dJ * d2q[k] + J * d3q[k];
    }
  }
}

}  // namespace seapkm
