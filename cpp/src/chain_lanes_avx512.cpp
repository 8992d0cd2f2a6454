// The general-limb lane kernel for AVX-512 (compiled with -mavx512f -mavx2 -mfma), 8 lanes per vector; selected at
// run time by chain_lanes.cpp (docs/performance.md "Limbs as SIMD lanes", general models).
#define SEAPKM_CHAIN_LANES_W 8
#define SEAPKM_CHAIN_LANES_SOLVE solve_group_avx512
#include "chain_lanes_kernel.inl"
