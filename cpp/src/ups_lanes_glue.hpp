// Library-internal entry points of the lane route (ups_lanes.cpp; docs/performance.md
// "Limbs as SIMD lanes").
#pragma once

#include <memory>

#include "seapkm/model/pkm_data.hpp"
#include "ups_lanes.hpp"

namespace seapkm {

// The lane constants of a hexapod of six U-P-S limbs of the same structure; null otherwise.
std::shared_ptr<const lanes::LaneModel> make_lane_model(const PkmModel& model);

// One sample's limbs (IK to d4q, twists, wrenches, projections; adds the limbs' J^-T Q to
// data.b, db, d2b, fills A, dA, d2A, theta..) through the lane kernel of the selected path;
// full = false: what the u-only call needs (IK to d2q, b, A), as the scalar route computes it.
// false: the path is scalar, the model has no lanes, or a limb needs the scalar route (which
// then reports the failure); data.q and the assembly are untouched in that case.
bool solve_limbs_lanes(const PkmModel& model, PkmData& data, const PkmOptions& options, bool full) noexcept;

}  // namespace seapkm
