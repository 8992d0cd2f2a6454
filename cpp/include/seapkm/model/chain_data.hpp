// Preallocated results and scratch of the serial-chain algorithms. Built once per model (and per
// thread); no algorithm allocates after construction.
#pragma once

#include <vector>

#include "seapkm/model/chain_model.hpp"

namespace seapkm {

using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

struct ChainData {
  explicit ChainData(const ChainModel& model);

  std::vector<Pose> C;        // [n] world pose of body k
  std::vector<Pose> C_rel;    // [n] pose of body k in body k-1's frame: B_k exp(X_k q_k)
  std::vector<Vector6> V;     // [n] body-fixed twist of body k
  std::vector<Vector6> dV;    // [n] its time derivative (+ apparent gravity (0; -R^T g) if requested)
  std::vector<Vector6> d2V;   // [n] second time derivative
  std::vector<Vector6> d3V;   // [n] third time derivative
  std::vector<Vector6> W;     // [n] wrench joint k transmits to body k, body frame k
  std::vector<Vector6> dW;    // [n] its time derivative
  std::vector<Vector6> d2W;   // [n] second time derivative
  Eigen::VectorXd Q;          // [n] joint generalised forces (inverse dynamics)
  Eigen::VectorXd dQ;         // [n] first time derivative
  Eigen::VectorXd d2Q;        // [n] second time derivative
  Matrix6X J;                 // [6 x n] Jacobian of the terminal body in its own frame: V_n = J dq
  Matrix6X dJ;                // [6 x n] time derivatives of J
  Matrix6X d2J;               // [6 x n]
  Matrix6X d3J;               // [6 x n]
  std::vector<Vector6> S;     // [n] scratch: suffix sums of J_j dq_j
  std::vector<Vector6> dS;    // [n] scratch
  std::vector<Vector6> d2S;   // [n] scratch
};

inline ChainData::ChainData(const ChainModel& model)
    : C(model.n), C_rel(model.n), V(model.n, Vector6::Zero()), dV(model.n, Vector6::Zero()),
      d2V(model.n, Vector6::Zero()), d3V(model.n, Vector6::Zero()), W(model.n, Vector6::Zero()),
      dW(model.n, Vector6::Zero()), d2W(model.n, Vector6::Zero()), Q(Eigen::VectorXd::Zero(model.n)),
      dQ(Eigen::VectorXd::Zero(model.n)), d2Q(Eigen::VectorXd::Zero(model.n)),
      J(Matrix6X::Zero(6, model.n)), dJ(Matrix6X::Zero(6, model.n)), d2J(Matrix6X::Zero(6, model.n)),
      d3J(Matrix6X::Zero(6, model.n)), S(model.n, Vector6::Zero()), dS(model.n, Vector6::Zero()),
      d2S(model.n, Vector6::Zero()) {}

}  // namespace seapkm
