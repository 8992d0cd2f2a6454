// The U-P-S lane kernel for the target's baseline instruction set (SSE2 on x86-64), 2 lanes per vector; selected at run time
// by ups_lanes.cpp (docs/performance.md "Limbs as SIMD lanes").
#define SEAPKM_LANES_W 2
#define SEAPKM_LANES_SOLVE solve_generic
#define SEAPKM_LANES_ATAN2 atan2_generic
#include "ups_lanes_kernel.inl"
