// Which route computes the limbs of a hexapod whose six limbs are U-P-S (docs/performance.md
// "Limbs as SIMD lanes"): the six limbs as SIMD lanes, compiled once per instruction set and
// chosen at run time, or the scalar per-limb route (every other model always takes it).
//
// The choice is process-wide: on first use the environment variable SEAPKM_SIMD
// (scalar | generic | sse2 | avx2 | avx512 | auto) or, unset or auto, the widest instruction set
// the CPU supports. A path the CPU lacks falls back to the best supported one. Both routes give
// the same results to rounding (tests/cpp/test_simd_lanes.cpp).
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

}  // namespace seapkm
