// One double as printf's "%.17g" writes it (the same characters as std::to_chars(first, last, v,
// std::chars_format::general, 17)), about five times faster: the CSV writer of `seapkm solve`
// (python/bindings/csv_bindings.cpp) formats every result with it. Algorithm in
// cpp/src/format_g17.cpp; tests/cpp/test_format_g17.cpp compares it byte for byte with both.
#pragma once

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

}  // namespace seapkm
