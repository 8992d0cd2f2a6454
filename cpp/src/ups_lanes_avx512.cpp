// The U-P-S lane kernel for AVX-512 (compiled with -mavx512f -mavx2 -mfma), 8 lanes per vector; selected at run time
// by ups_lanes.cpp (docs/performance.md "Limbs as SIMD lanes").
#define SEAPKM_LANES_W 8
#define SEAPKM_LANES_SOLVE solve_avx512
#define SEAPKM_LANES_ATAN2 atan2_avx512
#include "ups_lanes_kernel.inl"
