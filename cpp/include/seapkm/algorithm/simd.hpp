// Which route computes the limbs (docs/performance.md "Limbs as SIMD lanes"): SIMD lanes, one limb
// per lane, compiled once per instruction set and chosen at run time, or the scalar per-limb
// route. Two lane routes exist: the hexapod of six U-P-S limbs (closed-form IK in lanes) and the
// general one for every other model (limbs of equal structure grouped into lanes after a scalar
// position IK; at most 4 structures of at most 8 limbs each, else the scalar route).
//
// The choice is process-wide: on first use the environment variable SEAPKM_SIMD
// (scalar | generic | sse2 | avx2 | avx512 | auto) or, unset or auto, the widest instruction set
// the CPU supports. A path the CPU lacks falls back to the best supported one. The routes give
// the same results to rounding (tests/cpp/test_simd_lanes.cpp, tests/cpp/test_chain_lanes.cpp).
#pragma once

#include "seapkm/model/pkm_model.hpp"

namespace seapkm {

enum class SimdPath { scalar = 0, generic = 1, avx2 = 2, avx512 = 3 };

const char* to_string(SimdPath path) noexcept;
SimdPath simd_path() noexcept;                       // the path in use
bool simd_path_supported(SimdPath path) noexcept;   // compiled in and supported by this CPU
// Select a path for the whole process (tests, benchmarks); false (and no change) if unsupported.
// Not meant to be called while other threads solve.
bool set_simd_path(SimdPath path) noexcept;
// Whether the model's limbs take the lane route (six U-P-S limbs of the same structure, one
// actuated joint each, the hexapod's A u = b); false for every other model.
bool uses_simd_lanes(const PkmModel& model) noexcept;
// Whether the model's limbs take the general lanes; false for the U-P-S hexapod, which has its own,
// and for models of more than 4 limb structures or 8 limbs of one structure. Both say whether the model qualifies: with simd_path()
// scalar every model takes the scalar route.
bool uses_chain_lanes(const PkmModel& model) noexcept;

}  // namespace seapkm
