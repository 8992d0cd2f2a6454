#include "seapkm/algorithm/inverse_dynamics_dt.hpp"

namespace seapkm {

namespace {

// Joint forces of body k and its wrenches carried to body k-1, specialised on the screw's sparsity.
template <ScrewKind K>
inline void joint_and_transport(const ChainModel& model, ChainData& data, int k, const Vector6& X,
                                const ConstVectorRef& dq, const ConstVectorRef& d2q, int order, Vector6& W_out,
                                Vector6& dW_out, Vector6& d2W_out) noexcept {
  (void)model;
  const Vector6& W = data.W[k];
  const Vector6& dW = data.dW[k];
  const Vector6& d2W = data.d2W[k];
  data.Q[k] = screw_dot<K>(X, W);
  if (order >= 1) data.dQ[k] = screw_dot<K>(X, dW);
  if (order >= 2) data.d2Q[k] = screw_dot<K>(X, d2W);
  if (k == 0) return;
  // transport to body k-1: T = Ad_{C_k,k-1}^T = Ad_{C_rel}^-T, and d/dt T = -dq_k T ad_{X_k}^T
  const Pose& C = data.C_rel[k];
  const double q1 = dq[k];
  if (order >= 2) {
    const double q2 = d2q[k];
    const Vector6 aW = ad_dual_screw<K>(X, W);
    const Vector6 adW = ad_dual_screw<K>(X, dW);
    d2W_out = Ad_inv_transpose_apply(C, d2W - 2.0 * q1 * adW + q1 * q1 * ad_dual_screw<K>(X, aW) - q2 * aW);
  }
  if (order >= 1) dW_out = Ad_inv_transpose_apply(C, dW - q1 * ad_dual_screw<K>(X, W));
  W_out = Ad_inv_transpose_apply(C, W);
}

}  // namespace

void inverse_dynamics_backward(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                               const ConstVectorRef& d2q, const TipWrench& tip, int order) noexcept {
  inverse_dynamics_backward_free_tip(model, data, dq, d2q, tip, order, model.n);
}

void inverse_dynamics_backward_free_tip(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                                        const ConstVectorRef& d2q, const TipWrench& tip, int order,
                                        int n_full) noexcept {
  // bodies n_full.. are massless with no wrench at the tip: they transmit nothing
  for (int k = model.n - 1; k >= n_full; --k) {
    data.W[k].setZero();
    data.Q[k] = 0.0;
    if (order >= 1) {
      data.dW[k].setZero();
      data.dQ[k] = 0.0;
    }
    if (order >= 2) {
      data.d2W[k].setZero();
      data.d2Q[k] = 0.0;
    }
  }
  // wrench arriving from the outboard side, in the current body's frame
  Vector6 W_out = tip.W, dW_out = tip.dW, d2W_out = tip.d2W;
  for (int k = n_full - 1; k >= 0; --k) {
    Vector6& W = data.W[k];
    Vector6& dW = data.dW[k];
    Vector6& d2W = data.d2W[k];
    W = W_out;
    if (order >= 1) dW = dW_out;
    if (order >= 2) d2W = d2W_out;

    // this body's Newton-Euler wrench and its derivatives; massless bodies add nothing
    if (!model.massless(k)) {
      const SpatialInertia& M = model.M[k];
      const Vector6& V = data.V[k];
      const Vector6& dV = data.dV[k];
      const Vector6 MV = M.apply(V);
      const Vector6 MdV = M.apply(dV);
      W += MdV - ad_dual_apply(V, MV);
      if (order >= 1) {
        const Vector6& d2V = data.d2V[k];
        const Vector6 Md2V = M.apply(d2V);
        dW += Md2V - ad_dual_apply(V, MdV) - ad_dual_apply(dV, MV);
        if (order >= 2) {
          d2W += M.apply(data.d3V[k]) - ad_dual_apply(V, Md2V) - 2.0 * ad_dual_apply(dV, MdV) -
                 ad_dual_apply(d2V, MV);
        }
      }
    }
    const Vector6& X = model.X[k];
    switch (model.screw_kind[k]) {
      case ScrewKind::rotation:
        joint_and_transport<ScrewKind::rotation>(model, data, k, X, dq, d2q, order, W_out, dW_out, d2W_out);
        break;
      case ScrewKind::translation:
        joint_and_transport<ScrewKind::translation>(model, data, k, X, dq, d2q, order, W_out, dW_out, d2W_out);
        break;
      default:
        joint_and_transport<ScrewKind::general>(model, data, k, X, dq, d2q, order, W_out, dW_out, d2W_out);
        break;
    }
  }
}

void inverse_dynamics_dt(const ChainModel& model, ChainData& data, const ConstVectorRef& q,
                         const ConstVectorRef& dq, const ConstVectorRef& d2q, const ConstVectorRef& d3q,
                         const ConstVectorRef& d4q, const TipWrench& tip) noexcept {
  forward_kinematics(model, data, q);
  twist_derivatives(model, data, dq, d2q, d3q, d4q, 3, true);
  inverse_dynamics_backward(model, data, dq, d2q, tip, 2);
}

}  // namespace seapkm
