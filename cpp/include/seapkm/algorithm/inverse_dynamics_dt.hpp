// Recursive Newton-Euler inverse dynamics of a serial chain and its first and second time
// derivatives, body-fixed (docs/theory.md sections 5 and 6; Mueller, Kumar, Kordik, RA-L 2023).
//   W_k  = Ad_{C_k+1,k}^T W_k+1 + M_k dV_k - ad_{V_k}^T M_k V_k,    Q_k = X_k^T W_k
// and the derivatives from d/dt Ad_{C_k+1,k}^T = -dq_k+1 Ad^T ad_{X_k+1}^T.
#pragma once

#include "seapkm/algorithm/twist_derivatives.hpp"

namespace seapkm {

// The tip wrench is the wrench the terminal body exerts on its environment, in the terminal
// body's frame (minus an external wrench acting on it), with its time derivatives.
struct TipWrench {
  Vector6 W = Vector6::Zero();
  Vector6 dW = Vector6::Zero();
  Vector6 d2W = Vector6::Zero();
};

// Backward pass only. Requires forward_kinematics and twist_derivatives (with gravity) up to
// order + 1 (order 0: Q; 1: dQ; 2: d2Q). Fills W.., Q..
void inverse_dynamics_backward(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                               const ConstVectorRef& d2q, const TipWrench& tip, int order) noexcept;

// As inverse_dynamics_backward for a chain whose bodies n_full.. are massless and whose tip
// wrench is zero (`tip` is then applied at body n_full - 1): their W.., Q.. are set to zero without
// transporting anything, and their dV.. are not read (see twist_derivatives_partial).
void inverse_dynamics_backward_free_tip(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                                        const ConstVectorRef& d2q, const TipWrench& tip, int order,
                                        int n_full) noexcept;

// Full pass: forward kinematics, twists to third order (with gravity), backward pass to second
// order. Q, dQ, d2Q in data. q..d4q are [n].
void inverse_dynamics_dt(const ChainModel& model, ChainData& data, const ConstVectorRef& q,
                         const ConstVectorRef& dq, const ConstVectorRef& d2q, const ConstVectorRef& d3q,
                         const ConstVectorRef& d4q, const TipWrench& tip = TipWrench()) noexcept;

}  // namespace seapkm
