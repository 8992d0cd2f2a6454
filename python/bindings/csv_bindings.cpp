// Fast text formatting of result tables: rows as CSV lines, each number as printf's "%.17g"
// would write it (the same characters as std::to_chars with precision 17, general format),
// formatted by seapkm::format_g17 (cpp/src/format_g17.cpp, several times faster than to_chars).
// The rows are split over threads (the GIL released) and the blocks kept in order: the same bytes
// for any thread count.
//
// _format_csv_rows(rows, threads): a (N, C) float64 array -> one bytes object.
// _CsvFormatter().format(columns, threads): the streamed writer of `seapkm solve`
// (python/seapkm/solve.py _CsvSink): C columns of N values each (1-D float64 arrays of any
// stride, so no column_stack copy) -> a list of uint8 arrays, the blocks of text in order. The
// blocks are buffers of the formatter that are reused by a later call once Python has released
// every array viewing them (no fresh memory, so no page faults, per chunk); they are never
// overwritten while viewed.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common.hpp"
#include "seapkm/io/format_g17.hpp"

namespace nb = nanobind;
using seapkm_py::InArray;

namespace {

struct TextBlock {
  std::unique_ptr<char[]> data;  // not zero-filled: only the written part is ever read
  size_t capacity = 0;
  size_t size = 0;
  void reserve(size_t n) {
    if (n <= capacity) return;
    data.reset(new char[n]);
    capacity = n;
  }
};

// The values of C columns: column j, row i at ptr[j][i * stride[j]].
struct Columns {
  std::vector<const double*> ptr;
  std::vector<int64_t> stride;
  size_t rows = 0;
};

void format_rows(const Columns& c, size_t begin, size_t end, TextBlock& out) {
  out.reserve((end - begin) * c.ptr.size() * size_t(seapkm::kFormatG17CellChars) +
              size_t(seapkm::kFormatG17BufferChars));
  char* p = seapkm::format_g17_csv_rows(c.ptr.data(), c.stride.data(), c.ptr.size(), begin, end, out.data.get());
  out.size = size_t(p - out.data.get());
}

size_t thread_count(int threads, size_t rows) {
  if (threads < 0) throw nb::value_error("threads: expected 0 (all cores) or a positive count");
  size_t n = threads > 0 ? size_t(threads) : std::max(1u, std::thread::hardware_concurrency());
  return std::max<size_t>(1, std::min(n, rows / 256));  // small tables: not worth a thread
}

// Formats the rows on n threads into blocks[0..n) (GIL released by the caller).
void format_blocks(const Columns& c, size_t n, TextBlock* const* blocks) {
  std::vector<std::thread> pool;
  for (size_t k = 1; k < n; ++k)
    pool.emplace_back(format_rows, std::cref(c), c.rows * k / n, c.rows * (k + 1) / n, std::ref(*blocks[k]));
  format_rows(c, 0, c.rows / n, *blocks[0]);
  for (std::thread& t : pool) t.join();
}

class CsvFormatter {
 public:
  CsvFormatter() {
#if defined(__GLIBC__)
    // glibc serves blocks above its mmap threshold (128 KiB at first) by fresh mmaps, so every
    // chunk's solver outputs (arrays of up to 6 MB) fault in fresh zeroed pages, unless a freed
    // mmapped block has raised the threshold (to its size, up to 32 MiB). The former CSV route
    // freed a 28 MB bytes object per chunk and so had the solver reuse its memory; this one keeps
    // its buffers, and frees one such block once instead (measured: 0.4 us per torso sample of
    // solver time, docs/performance.md "End to end").
    void* volatile block = std::malloc(size_t(31) << 20);
    std::free(block);
#endif
  }

  nb::list format(const std::vector<nb::ndarray<const double, nb::ndim<1>, nb::device::cpu>>& columns,
                  int threads) {
    Columns c;
    c.rows = columns.empty() ? 0 : columns[0].shape(0);
    for (const auto& a : columns) {
      if (a.shape(0) != c.rows) throw nb::value_error("columns: expected arrays of one length");
      c.ptr.push_back(a.data());
      c.stride.push_back(a.stride(0));
    }
    const size_t n = thread_count(threads, c.rows);
    // blocks no Python array views any more (only the pool holds them) are reused
    std::vector<std::shared_ptr<TextBlock>> use;
    for (const auto& b : pool_)
      if (use.size() < n && b.use_count() == 1) use.push_back(b);
    while (use.size() < n) {
      pool_.push_back(std::make_shared<TextBlock>());
      use.push_back(pool_.back());
    }
    std::vector<TextBlock*> raw;
    for (const auto& b : use) raw.push_back(b.get());
    {
      nb::gil_scoped_release release;
      format_blocks(c, n, raw.data());
    }
    nb::list out;
    for (const auto& b : use) {
      auto* keep = new std::shared_ptr<TextBlock>(b);
      nb::capsule owner(keep, [](void* p) noexcept { delete static_cast<std::shared_ptr<TextBlock>*>(p); });
      const size_t shape[1] = {b->size};
      out.append(nb::ndarray<nb::numpy, const uint8_t, nb::ndim<1>>(
          reinterpret_cast<const uint8_t*>(b->data.get()), 1, shape, owner));
    }
    // the pool keeps at most a few sets of blocks: drop unused surplus ones
    pool_.erase(std::remove_if(pool_.begin(), pool_.end(),
                               [&](const std::shared_ptr<TextBlock>& b) {
                                 return b.use_count() == 1 && pool_.size() > 4 * n &&
                                        std::find(use.begin(), use.end(), b) == use.end();
                               }),
                pool_.end());
    return out;
  }

 private:
  std::vector<std::shared_ptr<TextBlock>> pool_;
};

}  // namespace

void bind_csv(nb::module_& m) {
  m.def("_format_csv_rows", [](InArray a, int threads) {
    if (a.ndim() != 2) throw nb::value_error("expected a 2-D array of rows");
    const size_t n = thread_count(threads, a.shape(0));
    Columns c;
    c.rows = a.shape(0);
    for (size_t j = 0; j < a.shape(1); ++j) {
      c.ptr.push_back(a.data() + j);
      c.stride.push_back(int64_t(a.shape(1)));
    }
    std::vector<TextBlock> blocks(n);
    std::vector<TextBlock*> raw;
    for (TextBlock& b : blocks) raw.push_back(&b);
    {
      nb::gil_scoped_release release;
      format_blocks(c, n, raw.data());
    }
    size_t size = 0;
    for (const TextBlock& b : blocks) size += b.size;
    PyObject* out = PyBytes_FromStringAndSize(nullptr, Py_ssize_t(size));  // one copy of the blocks
    if (!out) throw nb::python_error();
    char* dst = PyBytes_AS_STRING(out);
    for (const TextBlock& b : blocks) dst = std::copy(b.data.get(), b.data.get() + b.size, dst);
    return nb::steal<nb::bytes>(out);
  }, nb::arg("rows"), nb::arg("threads") = 0);

  nb::class_<CsvFormatter>(m, "_CsvFormatter")
      .def(nb::init<>())
      .def("format", &CsvFormatter::format, nb::arg("columns"), nb::arg("threads") = 0);
}
