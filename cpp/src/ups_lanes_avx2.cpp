// The U-P-S lane kernel for AVX2 + FMA (compiled with -mavx2 -mfma), 4 lanes per vector; selected at run time
// by ups_lanes.cpp (docs/performance.md "Limbs as SIMD lanes").
#define SEAPKM_LANES_W 4
#define SEAPKM_LANES_SOLVE solve_avx2
#define SEAPKM_LANES_ATAN2 atan2_avx2
#include "ups_lanes_kernel.inl"
