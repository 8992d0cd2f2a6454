// Fast text formatting of result tables: the rows of a (N, C) float64 array as CSV lines, each
// number as printf's "%.17g" would write it (std::to_chars with precision 17, general format:
// the same characters, round-trip exact), about ten times faster than numpy.savetxt.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <charconv>
#include <string>

#include "common.hpp"

namespace nb = nanobind;
using seapkm_py::InArray;

void bind_csv(nb::module_& m) {
  m.def("_format_csv_rows", [](InArray a) {
    if (a.ndim() != 2) throw nb::value_error("expected a 2-D array of rows");
    const size_t rows = a.shape(0), cols = a.shape(1);
    std::string out;
    out.reserve(rows * cols * 24);
    char buf[32];
    const double* p = a.data();
    for (size_t i = 0; i < rows; ++i) {
      for (size_t j = 0; j < cols; ++j) {
        const auto r = std::to_chars(buf, buf + sizeof buf, p[i * cols + j], std::chars_format::general, 17);
        out.append(buf, r.ptr);
        out.push_back(j + 1 < cols ? ',' : '\n');
      }
    }
    return nb::bytes(out.data(), out.size());
  }, nb::arg("rows"));
}
