// "%.17g" of results.csv: seapkm::format_g17_csv_rows against std::to_chars(general, 17) on the
// same table (CPU time of this thread, best of 5), and a check that both give the same bytes.
//   cmake -S . -B build/bench -DSEAPKM_BUILD_BENCHMARKS=ON && cmake --build build/bench --target seapkm_bench_format_g17
//   build/bench/benchmarks/seapkm_bench_format_g17 [rows]
// The table: 74 columns (as the torso's results.csv) of uniform values in [-0.3, 0.7) times
// 10^-4 .. 10^4 by column, so every layout of %g occurs.
#include <time.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "seapkm/io/format_g17.hpp"

namespace {

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  const size_t rows = argc > 1 ? size_t(std::atol(argv[1])) : 100000, cols = 74;
  std::mt19937_64 rng(1);
  std::vector<double> a(rows * cols);
  for (size_t j = 0; j < cols; ++j) {
    const double scale = std::pow(10.0, int(j % 9) - 4);
    for (size_t i = 0; i < rows; ++i) a[i * cols + j] = (std::ldexp(double(rng() >> 11), -53) - 0.3) * scale;
  }
  std::vector<const double*> ptr;
  std::vector<std::int64_t> stride;
  for (size_t j = 0; j < cols; ++j) {
    ptr.push_back(a.data() + j);
    stride.push_back(std::int64_t(cols));
  }
  std::vector<char> fast(rows * cols * seapkm::kFormatG17CellChars + seapkm::kFormatG17BufferChars);
  std::vector<char> ref(fast.size());
  double t_fast = 1e30, t_ref = 1e30;
  size_t n_fast = 0, n_ref = 0;
  for (int round = 0; round < 5; ++round) {
    double t0 = cpu_seconds();
    n_fast = size_t(seapkm::format_g17_csv_rows(ptr.data(), stride.data(), cols, 0, rows, fast.data()) - fast.data());
    double t1 = cpu_seconds();
    char* p = ref.data();
    for (size_t i = 0; i < rows; ++i) {
      for (size_t j = 0; j < cols; ++j) {
        p = std::to_chars(p, p + 32, a[i * cols + j], std::chars_format::general, 17).ptr;
        *p++ = j + 1 < cols ? ',' : '\n';
      }
    }
    double t2 = cpu_seconds();
    n_ref = size_t(p - ref.data());
    t_fast = std::min(t_fast, t1 - t0);
    t_ref = std::min(t_ref, t2 - t1);
  }
  const bool same = n_fast == n_ref && std::memcmp(fast.data(), ref.data(), n_fast) == 0;
  const double numbers = double(rows * cols);
  std::printf("%zu numbers, %zu bytes: format_g17 %.2f ns per number, std::to_chars %.2f ns (%.2fx), %s\n",
              rows * cols, n_fast, 1e9 * t_fast / numbers, 1e9 * t_ref / numbers, t_ref / t_fast,
              same ? "the same bytes" : "DIFFERENT BYTES");
  return same ? 0 : 1;
}
