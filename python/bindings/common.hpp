// Helpers shared by the binding files: numpy arrays in and out.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstring>
#include <initializer_list>
#include <vector>

namespace seapkm_py {

namespace nb = nanobind;

using InArray = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;
using OutArray = nb::ndarray<nb::numpy, double>;

// A new zero-filled numpy float64 array owning its memory.
inline OutArray new_array(std::initializer_list<size_t> shape) {
  size_t size = 1;
  for (size_t s : shape) size *= s;
  double* buf = new double[size == 0 ? 1 : size]();
  nb::capsule owner(buf, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return OutArray(buf, shape.size(), shape.begin(), owner);
}

}  // namespace seapkm_py
