// Library-internal entry points of the general-limb lane route (chain_lanes.cpp;
// docs/performance.md "Limbs as SIMD lanes", general models).
#pragma once

#include <memory>

#include "chain_lanes.hpp"
#include "seapkm/algorithm/simd.hpp"  // uses_chain_lanes
#include "seapkm/model/pkm_data.hpp"

namespace seapkm {

// The lane groups of a model whose limbs all have fewer than six joints (limbs of equal joint
// count, bodies with mass and actuated joints share a group); null for every other model and for
// the hexapod of U-P-S limbs (which has its own lanes).
std::shared_ptr<const chain_lanes::Model> make_chain_lane_model(const PkmModel& model);

// One sample's limbs: the scalar position IK per limb, then everything after it in lanes; adds
// the limbs' J^+T Q to data.b, db, d2b and fills A, dA, d2A, theta... false: the path is scalar,
// the model has no groups, or some limb failed; data.q is then as before the call and the scalar
// route redoes the sample (and reports the failure).
bool solve_limbs_chain_lanes(const PkmModel& model, PkmData& data, const PkmOptions& options, bool full) noexcept;

// track_limb_positions' counterpart: every limb's position IK as solve_limbs_chain_lanes computes
// it, so that warm states tracked ahead (the threaded batch) are bitwise those of solving; false
// (data.q as before) if the path is scalar, the model has no groups or a limb fails.
bool chain_lanes_track_positions(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept;

}  // namespace seapkm
