// The general-limb lane kernel for the target's baseline instruction set (SSE2 on x86-64), 2 lanes per vector; selected at
// run time by chain_lanes.cpp (docs/performance.md "Limbs as SIMD lanes", general models).
#define SEAPKM_CHAIN_LANES_W 2
#define SEAPKM_CHAIN_LANES_SOLVE solve_group_generic
#include "chain_lanes_kernel.inl"
