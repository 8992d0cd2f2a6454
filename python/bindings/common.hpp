// Helpers shared by the binding files: numpy arrays in and out.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstring>
#include <initializer_list>
#include <string>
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

// The shape of an input array, exactly, or a ValueError naming the argument.
inline void require_shape(const InArray& a, const char* name, std::initializer_list<long> shape) {
  bool ok = a.ndim() == shape.size();
  size_t k = 0;
  for (long n : shape) {
    if (ok && n >= 0 && long(a.shape(k)) != n) ok = false;
    ++k;
  }
  if (ok) return;
  std::string got = "(";
  for (size_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
  got += a.ndim() == 1 ? ",)" : ")";
  std::string want = "(";
  k = 0;
  for (long n : shape) want += (k++ ? ", " : "") + (n < 0 ? std::string("N") : std::to_string(n));
  want += ")";
  throw nb::value_error((std::string(name) + ": expected shape " + want + ", got " + got).c_str());
}

}  // namespace seapkm_py
