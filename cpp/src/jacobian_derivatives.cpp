#include "seapkm/algorithm/jacobian_derivatives.hpp"

namespace seapkm {

void terminal_jacobian(const ChainModel& model, ChainData& data) noexcept {
  // G = C_n^-1 C_k, walked from the tip to the base
  Pose G;
  for (int k = model.n - 1; k >= 0; --k) {
    data.J.col(k) = Ad_apply(G, model.X[k]);
    G = G * data.C_rel[k].inverse();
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
