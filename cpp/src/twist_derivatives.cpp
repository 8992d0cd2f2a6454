#include "seapkm/algorithm/twist_derivatives.hpp"

namespace seapkm {

namespace {

struct TwistState {
  Vector6 V, dV, d2V, d3V;  // of the previous body, in its frame
};

// One body of the forward recursion, specialised on the sparsity of its screw.
template <ScrewKind K>
inline void twist_step(const Vector6& X, const Pose& C, double q1, double q2, double q3, double q4, int order,
                       ChainData& data, int k, TwistState& s) noexcept {
  // the ground (k = 0) is at rest: its V, d2V, d3V are zero (dV carries gravity)
  const bool base = k == 0;
  Vector6& V = data.V[k];
  if (base)
    V.setZero();
  else
    V = Ad_inv_apply(C, s.V);
  add_screw<K>(V, X, q1);
  if (order >= 1) {
    Vector6& dV = data.dV[k];
    const Vector6 aV = ad_screw<K>(X, V);
    dV = Ad_inv_apply(C, s.dV) - q1 * aV;
    add_screw<K>(dV, X, q2);
    if (order >= 2) {
      Vector6& d2V = data.d2V[k];
      const Vector6 Ad_d2V_prev = base ? Vector6::Zero().eval() : Ad_inv_apply(C, s.d2V);
      d2V = Ad_d2V_prev - ad_screw<K>(X, q2 * V + 2.0 * q1 * dV + q1 * q1 * aV);
      add_screw<K>(d2V, X, q3);
      if (order >= 3) {
        Vector6& d3V = data.d3V[k];
        d3V = (base ? Vector6::Zero().eval() : Ad_inv_apply(C, s.d3V)) - q1 * ad_screw<K>(X, Ad_d2V_prev) -
              ad_screw<K>(X, q3 * V + 3.0 * q2 * dV + 2.0 * q1 * d2V + ad_screw<K>(X, q1 * q1 * dV + 2.0 * q1 * q2 * V));
        add_screw<K>(d3V, X, q4);
        s.d3V = d3V;
      }
      s.d2V = d2V;
    }
    s.dV = dV;
  }
  s.V = V;
}

}  // namespace

void twist_derivatives(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                       const ConstVectorRef& d2q, const ConstVectorRef& d3q, const ConstVectorRef& d4q,
                       int order, bool include_gravity) noexcept {
  twist_derivatives_partial(model, data, dq, d2q, d3q, d4q, order, include_gravity, model.n);
}

void twist_derivatives_partial(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                               const ConstVectorRef& d2q, const ConstVectorRef& d3q, const ConstVectorRef& d4q,
                               int order, bool include_gravity, int n_full) noexcept {
  // ground: at rest; gravity rides along as an apparent base acceleration
  TwistState s;
  s.V.setZero();
  s.dV.setZero();
  if (include_gravity) s.dV.tail<3>() = -model.gravity;
  s.d2V.setZero();
  s.d3V.setZero();

  for (int k = 0; k < model.n; ++k) {
    if (k == n_full) order = 0;  // the outer bodies: twists only
    const Pose& C = data.C_rel[k];  // pose of body k in body k-1: Ad_{C_k,k-1} = Ad_C^-1
    const Vector6& X = model.X[k];
    // the derivatives beyond the requested order are not read
    const double q1 = dq[k], q2 = order >= 1 ? d2q[k] : 0.0, q3 = order >= 2 ? d3q[k] : 0.0,
                 q4 = order >= 3 ? d4q[k] : 0.0;
    switch (model.screw_kind[k]) {
      case ScrewKind::rotation: twist_step<ScrewKind::rotation>(X, C, q1, q2, q3, q4, order, data, k, s); break;
      case ScrewKind::translation:
        twist_step<ScrewKind::translation>(X, C, q1, q2, q3, q4, order, data, k, s);
        break;
      default: twist_step<ScrewKind::general>(X, C, q1, q2, q3, q4, order, data, k, s); break;
    }
  }
}

}  // namespace seapkm
