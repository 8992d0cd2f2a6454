// Body-fixed twists of all bodies and their time derivatives up to third order (forward recursion,
// docs/theory.md section 3), from d/dt Ad_{C_k,k-1} = -dq_k ad_{X_k} Ad_{C_k,k-1}.
#pragma once

#include "seapkm/algorithm/forward_kinematics.hpp"

namespace seapkm {

// Requires forward_kinematics(q) first. Fills V, dV, d2V, d3V; `order` in 0..3 is the highest twist
// derivative wanted (order 3 needs d4q; lower orders ignore the higher inputs). With
// include_gravity, the base has the apparent acceleration (0; -g), so dV.. carry gravity.
void twist_derivatives(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                       const ConstVectorRef& d2q, const ConstVectorRef& d3q, const ConstVectorRef& d4q,
                       int order, bool include_gravity) noexcept;

// As twist_derivatives for bodies 0..n_full-1; bodies n_full.. get V only (their dV.. are not
// written). The PKM solver uses it with n_full = 1 + the last body with mass, whose outer bodies
// carry no inertia and need no accelerations.
void twist_derivatives_partial(const ChainModel& model, ChainData& data, const ConstVectorRef& dq,
                               const ConstVectorRef& d2q, const ConstVectorRef& d3q, const ConstVectorRef& d4q,
                               int order, bool include_gravity, int n_full) noexcept;

}  // namespace seapkm
