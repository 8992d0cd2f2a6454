// Position IK of one limb for the general-limb lanes (chain_position_ik.cpp): limbs of fewer than
// six joints by their own Gauss-Newton, six-joint and U-P-S limbs by the scalar route's.
#pragma once

#include "seapkm/model/pkm_data.hpp"

namespace seapkm {

// From data.q's column l to data.C_p; on success data.q's column, the limb's poses
// and terminal Jacobian are set. false (data.q untouched): not converged, out of reach, a joint
// limit or a singular step; the caller then hands the sample to the scalar route.
bool chain_lanes_position_ik(const PkmModel& model, PkmData& data, int l, const PkmOptions& options) noexcept;

}  // namespace seapkm
