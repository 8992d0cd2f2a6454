// The general-limb lane kernel for AVX2 + FMA (compiled with -mavx2 -mfma), 4 lanes per vector; selected at
// run time by chain_lanes.cpp (docs/performance.md "Limbs as SIMD lanes", general models).
#define SEAPKM_CHAIN_LANES_W 4
#define SEAPKM_CHAIN_LANES_SOLVE solve_group_avx2
#include "chain_lanes_kernel.inl"
