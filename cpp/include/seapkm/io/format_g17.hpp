// One double as printf's "%.17g" writes it (the same characters as std::to_chars(first, last, v,
// std::chars_format::general, 17)), about five times faster: the CSV writer of `seapkm solve`
// (python/bindings/csv_bindings.cpp) formats every result with it. Algorithm in
// cpp/src/format_g17.cpp; tests/cpp/test_format_g17.cpp compares it byte for byte with both.
#pragma once

#include <cstddef>
#include <cstdint>

namespace seapkm {

// The longest output: "-2.2250738585072014e-308", 24 characters.
constexpr int kFormatG17MaxChars = 24;
// The room format_g17 needs at out: it copies fixed-size blocks and may write scratch bytes
// past the end it returns (never past out + kFormatG17BufferChars).
constexpr int kFormatG17BufferChars = 48;

// Writes v at out (no terminating NUL; at most kFormatG17MaxChars characters) and returns the
// end; out must have room for kFormatG17BufferChars characters.
// Zero, infinities and NaN are written as std::to_chars writes them ("0", "-0", "inf", "-inf",
// "nan", "-nan").
char* format_g17(double v, char* out);

// Characters per CSV cell at most: a number and its separator.
constexpr int kFormatG17CellChars = kFormatG17MaxChars + 1;

// Rows begin..end of a table given by columns (row i of column j at columns[j][i * strides[j]])
// as CSV lines at out: the values as format_g17 writes them, ',' between them, '\n' after each
// row (nothing at all when n_columns is 0). Returns the end; out must have room for
// (end - begin) * n_columns * kFormatG17CellChars + kFormatG17BufferChars characters.
char* format_g17_csv_rows(const double* const* columns, const std::int64_t* strides, std::size_t n_columns,
                          std::size_t begin, std::size_t end, char* out);

}  // namespace seapkm
