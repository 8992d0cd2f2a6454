// Jacobian of the terminal body in its own frame, V_n = J dq with J_k = Ad_{C_n^-1 C_k} X_k, and its
// time derivatives up to third order by the Lie-bracket recursion (docs/theory.md section 3):
//   dJ_k = ad_{J_k} S_k,  d2J_k = ad_{dJ_k} S_k + ad_{J_k} dS_k,
//   d3J_k = ad_{d2J_k} S_k + 2 ad_{dJ_k} dS_k + ad_{J_k} d2S_k,   S_k = sum_{j>k} J_j dq_j.
#pragma once

#include "seapkm/algorithm/forward_kinematics.hpp"

namespace seapkm {

// Requires forward_kinematics(q) first. Fills data.J.
void terminal_jacobian(const ChainModel& model, ChainData& data) noexcept;

// Requires terminal_jacobian first. Fills dJ (order >= 1, needs dq), d2J (order >= 2, needs d2q),
// d3J (order 3, needs d3q). Inputs beyond the order are not read.
void jacobian_derivatives(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                          const ConstVectorRef& d2q, const ConstVectorRef& d3q, int order) noexcept;

// One order (1, 2 or 3) of jacobian_derivatives, for the inverse kinematics that needs dJ before
// d2q and d2J before d3q: call with order 1, 2, 3 in turn (each needs the results of the calls
// before it, kept in data.dJ.., data.S, data.dS). Same values as jacobian_derivatives, a third of
// its work over the three calls.
void jacobian_derivative_order(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                               const ConstVectorRef& d2q, const ConstVectorRef& d3q, int order) noexcept;

}  // namespace seapkm
