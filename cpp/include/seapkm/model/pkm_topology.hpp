// Load-time checks of a PKM's topology at home (docs/theory.md section 9), in the platform frame:
//  1. every limb's joints are independent: J_l (6 x n_l) has full column rank;
//  2. every task screw (column of the task-chain Jacobian H) lies in range(J_l) for every limb:
//     each limb can follow every task motion (mechanisms with parasitic motion fail here);
//  3. the actuator Jacobian J_IK (n_a x delta, rows of J_l^+ H at actuated joints) has rank delta:
//     locking the actuators fixes the platform in the task coordinates;
//  4. the limbs leave the platform no freedom beyond span(H), except along directions where the
//     platform carries no inertia (M_p xi = 0: the end pin of a five-bar turning about itself).
// Relative tolerance 1e-8 on singular values and residuals (models are given to ~1e-12).
#pragma once

#include <vector>

#include "seapkm/model/pkm_model.hpp"

namespace seapkm {

// Throws std::invalid_argument (one line, naming the limb, task coordinate or direction) on the
// first failed check; returns the massless free directions of check 4 (platform frame).
std::vector<Vector6> check_topology(const PkmModel& model);

}  // namespace seapkm
