// Fast text formatting of result tables: the rows of a (N, C) float64 array as CSV lines, each
// number as printf's "%.17g" would write it (std::to_chars with precision 17, general format:
// the same characters, round-trip exact), about ten times faster than numpy.savetxt. Formatting
// costs about as much per sample as the solver (≈ 85 numbers of ≈ 0.12 µs), so the rows are split
// over threads (the GIL released) and the blocks joined in order: the same bytes for any count.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <algorithm>
#include <charconv>
#include <string>
#include <thread>
#include <vector>

#include "common.hpp"

namespace nb = nanobind;
using seapkm_py::InArray;

namespace {

void format_rows(const double* p, size_t begin, size_t end, size_t cols, std::string& out) {
  out.reserve((end - begin) * cols * 24);
  char buf[32];
  for (size_t i = begin; i < end; ++i) {
    for (size_t j = 0; j < cols; ++j) {
      const auto r = std::to_chars(buf, buf + sizeof buf, p[i * cols + j], std::chars_format::general, 17);
      out.append(buf, r.ptr);
      out.push_back(j + 1 < cols ? ',' : '\n');
    }
  }
}

}  // namespace

void bind_csv(nb::module_& m) {
  m.def("_format_csv_rows", [](InArray a, int threads) {
    if (a.ndim() != 2) throw nb::value_error("expected a 2-D array of rows");
    if (threads < 0) throw nb::value_error("threads: expected 0 (all cores) or a positive count");
    const size_t rows = a.shape(0), cols = a.shape(1);
    const double* p = a.data();
    size_t n = threads > 0 ? size_t(threads) : std::max(1u, std::thread::hardware_concurrency());
    n = std::max<size_t>(1, std::min(n, rows / 256));  // small tables: not worth a thread
    std::vector<std::string> blocks(n);
    {
      nb::gil_scoped_release release;
      std::vector<std::thread> pool;
      for (size_t k = 1; k < n; ++k)
        pool.emplace_back(format_rows, p, rows * k / n, rows * (k + 1) / n, cols, std::ref(blocks[k]));
      format_rows(p, 0, rows / n, cols, blocks[0]);
      for (std::thread& t : pool) t.join();
    }
    size_t size = 0;
    for (const std::string& b : blocks) size += b.size();
    PyObject* out = PyBytes_FromStringAndSize(nullptr, Py_ssize_t(size));  // one copy of the blocks
    if (!out) throw nb::python_error();
    char* dst = PyBytes_AS_STRING(out);
    for (const std::string& b : blocks) dst = std::copy(b.begin(), b.end(), dst);
    return nb::steal<nb::bytes>(out);
  }, nb::arg("rows"), nb::arg("threads") = 0);
}
