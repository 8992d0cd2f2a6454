#include "seapkm/algorithm/twist_derivatives.hpp"

namespace seapkm {

void twist_derivatives(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                       const ConstVectorRef& d2q, const ConstVectorRef& d3q, const ConstVectorRef& d4q,
                       int order, bool include_gravity) noexcept {
  twist_derivatives_partial(model, data, dq, d2q, d3q, d4q, order, include_gravity, model.n);
}

void twist_derivatives_partial(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                               const ConstVectorRef& d2q, const ConstVectorRef& d3q, const ConstVectorRef& d4q,
                               int order, bool include_gravity, int n_full) noexcept {
  // ground: at rest; gravity rides along as an apparent base acceleration
  Vector6 V_prev = Vector6::Zero();
  Vector6 dV_prev = Vector6::Zero();
  if (include_gravity) dV_prev.tail<3>() = -model.gravity;
  Vector6 d2V_prev = Vector6::Zero();
  Vector6 d3V_prev = Vector6::Zero();

  for (int k = 0; k < model.n; ++k) {
    if (k == n_full) order = 0;  // the outer bodies: twists only
    const Pose& C = data.C_rel[k];  // pose of body k in body k-1: Ad_{C_k,k-1} = Ad_C^-1
    const Vector6& X = model.X[k];
    const double q1 = dq[k];

    Vector6& V = data.V[k];
    V = Ad_inv_apply(C, V_prev) + X * q1;
    if (order >= 1) {
      Vector6& dV = data.dV[k];
      const double q2 = d2q[k];
      dV = Ad_inv_apply(C, dV_prev) + X * q2 - q1 * ad_apply(X, V);
      if (order >= 2) {
        Vector6& d2V = data.d2V[k];
        const double q3 = d3q[k];
        const Vector6 aV = ad_apply(X, V);
        const Vector6 Ad_d2V_prev = Ad_inv_apply(C, d2V_prev);
        d2V = Ad_d2V_prev + X * q3 - ad_apply(X, q2 * V + 2.0 * q1 * dV + q1 * q1 * aV);
        if (order >= 3) {
          const double q4 = d4q[k];
          data.d3V[k] = Ad_inv_apply(C, d3V_prev) + X * q4 - q1 * ad_apply(X, Ad_d2V_prev) -
                        ad_apply(X, q3 * V + 3.0 * q2 * dV + 2.0 * q1 * d2V +
                                        ad_apply(X, q1 * q1 * dV + 2.0 * q1 * q2 * V));
          d3V_prev = data.d3V[k];
        }
        d2V_prev = d2V;
      }
      dV_prev = dV;
    }
    V_prev = V;
  }
}

}  // namespace seapkm
