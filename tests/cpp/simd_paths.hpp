// The SIMD paths the lane tests run every check on (test_simd_lanes.cpp, test_chain_lanes.cpp).
#pragma once

#include <vector>

#include "seapkm/algorithm/simd.hpp"

namespace seapkm::test {

// Restores the process-wide path when a test ends.
struct SimdPathGuard {
  SimdPath saved = simd_path();
  ~SimdPathGuard() { set_simd_path(saved); }
};

// Every lane path compiled in and supported by this CPU.
inline std::vector<SimdPath> supported_lane_paths() {
  std::vector<SimdPath> p;
  for (SimdPath s : {SimdPath::generic, SimdPath::avx2, SimdPath::avx512})
    if (simd_path_supported(s)) p.push_back(s);
  return p;
}

// The scalar route first (the reference), then every supported lane path.
inline std::vector<SimdPath> scalar_then_lane_paths() {
  std::vector<SimdPath> p = supported_lane_paths();
  p.insert(p.begin(), SimdPath::scalar);
  return p;
}

}  // namespace seapkm::test
