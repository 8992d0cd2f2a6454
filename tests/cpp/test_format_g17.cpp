// seapkm::format_g17 (cpp/src/format_g17.cpp), the "%.17g" of results.csv, byte for byte
// against std::to_chars(general, 17) and glibc's snprintf("%.17g"): every power of two and of
// ten and their neighbours, subnormals, the extremes, zeros, infinities and NaNs, exact ties of
// the 17th digit (where the fast path must hand over) and their neighbours, 10^7 random bit
// patterns, random reals of every layout (exponent form, fixed with 1..17 digits before the
// point, 0.000ddd) and random short decimals (trailing zeros).
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "seapkm/io/format_g17.hpp"

namespace {

struct Checker {
  long checked = 0, failed = 0;
  bool with_printf;  // snprintf is ~5x slower than to_chars: the bulk runs compare to_chars only

  explicit Checker(bool printf_too) : with_printf(printf_too) {}

  void operator()(double v) {
    char got[seapkm::kFormatG17BufferChars + 8];
    std::memset(got, 'x', sizeof got);
    char* end = seapkm::format_g17(v, got);
    const std::string mine(got, end);
    char ref[64];
    const auto r = std::to_chars(ref, ref + sizeof ref, v, std::chars_format::general, 17);
    const std::string want(ref, r.ptr);
    bool ok = mine == want && end - got <= seapkm::kFormatG17MaxChars;
    std::string want_printf;
    if (with_printf) {
      char pf[64];
      std::snprintf(pf, sizeof pf, "%.17g", v);
      want_printf = pf;
      ok = ok && mine == want_printf;
    }
    // nothing past the buffer the header promises
    for (size_t i = seapkm::kFormatG17BufferChars; i < sizeof got; ++i) ok = ok && got[i] == 'x';
    ++checked;
    if (!ok && failed++ < 20) {
      std::uint64_t bits;
      std::memcpy(&bits, &v, 8);
      ADD_FAILURE() << "bits 0x" << std::hex << bits << ": format_g17 \"" << mine << "\", to_chars \"" << want
                    << "\"" << (with_printf ? ", printf \"" + want_printf + "\"" : std::string());
    }
  }

  // v and its neighbours 1..3 ulp either side
  void around(double v) {
    (*this)(v);
    double up = v, down = v;
    for (int i = 0; i < 3; ++i) {
      up = std::nextafter(up, std::numeric_limits<double>::infinity());
      down = std::nextafter(down, -std::numeric_limits<double>::infinity());
      (*this)(up);
      (*this)(down);
    }
  }
};

double from_bits(std::uint64_t b) {
  double v;
  std::memcpy(&v, &b, 8);
  return v;
}

TEST(FormatG17, SpecialValues) {
  Checker check(true);
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {0.0, -0.0, inf, -inf, std::numeric_limits<double>::quiet_NaN(),
                   -std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::signaling_NaN(),
                   std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::min(), -std::numeric_limits<double>::min(),
                   std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min(),
                   std::numeric_limits<double>::epsilon(), 1.0, -1.0, 0.1, 0.5, 1e-5, 1e-4, 1e16, 1e17,
                   123456789012345678.0, 9007199254740993.0, 0.30000000000000004})
    check.around(v);
  // what results.csv has always held for these (std::to_chars): kept
  char buf[seapkm::kFormatG17BufferChars];
  EXPECT_EQ(std::string(buf, seapkm::format_g17(0.0, buf)), "0");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(-0.0, buf)), "-0");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(inf, buf)), "inf");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(-inf, buf)), "-inf");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(std::numeric_limits<double>::quiet_NaN(), buf)), "nan");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(-std::numeric_limits<double>::quiet_NaN(), buf)), "-nan");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(-2.2250738585072014e-308, buf)), "-2.2250738585072014e-308");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(0.1, buf)), "0.10000000000000001");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(1e-5, buf)), "1.0000000000000001e-05");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(1e17, buf)), "1e+17");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(1e16, buf)), "10000000000000000");
  EXPECT_EQ(check.failed, 0);
}

TEST(FormatG17, PowersOfTwoAndTenAndNeighbours) {
  Checker check(true);
  for (int e = -1074; e <= 1023; ++e) {
    check.around(std::ldexp(1.0, e));
    check.around(-std::ldexp(1.0, e));
  }
  for (int k = -323; k <= 308; ++k) {  // the double nearest 10^k, as strtod reads "1e<k>"
    const double v = std::strtod(("1e" + std::to_string(k)).c_str(), nullptr);
    check.around(v);
    check.around(-v);
    // and the largest double below the next power: 9.99..e<k>
    check.around(std::strtod(("9.99999999999999999e" + std::to_string(k)).c_str(), nullptr));
  }
  EXPECT_GT(check.checked, 30000);
  EXPECT_EQ(check.failed, 0);
}

TEST(FormatG17, Subnormals) {
  Checker check(true);
  std::mt19937_64 rng(17);
  for (std::uint64_t m = 1; m < 4096; ++m) check(from_bits(m));
  for (int i = 0; i < 50000; ++i) check(from_bits(rng() & ((std::uint64_t(1) << 52) - 1)));
  for (int i = 0; i < 1000; ++i) check.around(from_bits((rng() & ((std::uint64_t(1) << 52) - 1)) | (1ull << 63)));
  check.around(from_bits((std::uint64_t(1) << 52) - 1));  // the largest subnormal
  EXPECT_EQ(check.failed, 0);
}

TEST(FormatG17, TiesOfTheSeventeenthDigit) {
  // m 2^-q with m odd is exactly m 5^q 10^-q: with m 5^q of 18 digits (its last digit a 5) the
  // value is halfway between two 17-digit decimals, rounded half to even by printf and to_chars;
  // the fast path cannot see that from its 128-bit product and must hand over.
  Checker check(true);
  std::mt19937_64 rng(5);
  int ties = 0;
  for (int q = 2; q <= 24; ++q) {
    std::uint64_t p5 = 1;
    for (int i = 0; i < q; ++i) p5 *= 5;
    // m in [10^17 / 5^q, 10^18 / 5^q), below 2^53
    const double lo = 1e17 / double(p5), hi = std::min(1e18 / double(p5), 9007199254740991.0);
    if (lo >= hi) continue;
    for (int i = 0; i < 400; ++i) {
      std::uint64_t m = std::uint64_t(lo + (hi - lo) * std::ldexp(double(rng() >> 11), -53)) | 1;
      if (double(m) < lo || double(m) >= hi) continue;
      for (int scale : {0, -300, -100, -40, 40, 100, 300}) {  // the same digits at other exponents
        const double v = std::ldexp(double(m), -q + scale);
        if (scale == 0) ++ties;
        check.around(v);
        check.around(-v);
      }
    }
  }
  EXPECT_GT(ties, 5000);
  // half to even at a tie, down and up: 2^50 + 0.25 and + 0.75 (18 digits ending in 5)
  char buf[seapkm::kFormatG17BufferChars];
  EXPECT_EQ(std::string(buf, seapkm::format_g17(1125899906842624.25, buf)), "1125899906842624.2");
  EXPECT_EQ(std::string(buf, seapkm::format_g17(1125899906842624.75, buf)), "1125899906842624.8");
  EXPECT_EQ(check.failed, 0);
}

TEST(FormatG17, RandomBitPatterns) {
  Checker check(false);
  std::mt19937_64 rng(2026);
  for (int i = 0; i < 10000000; ++i) check(from_bits(rng()));
  Checker with_printf(true);
  for (int i = 0; i < 300000; ++i) with_printf(from_bits(rng()));
  EXPECT_EQ(check.failed + with_printf.failed, 0);
}

TEST(FormatG17, RandomRealsOfEveryLayout) {
  // the decimal exponent from -7 to 19 covers the exponent form on both sides, fixed notation
  // with 1..17 digits before the point and 0.0ddd .. 0.0000ddd
  Checker check(false);
  std::mt19937_64 rng(99);
  for (int i = 0; i < 2000000; ++i) {
    const double mant = 1.0 + 9.0 * std::ldexp(double(rng() >> 11), -53);
    const int k = int(rng() % 27) - 7;
    double v = mant * std::pow(10.0, k);
    if (rng() & 1) v = -v;
    check(v);
  }
  EXPECT_EQ(check.failed, 0);
}

TEST(FormatG17, RandomNiceDecimals) {
  // short decimals ("0.25", "-1.5e-7", "120"): the nearest double has 17 digits like 0.25 or
  // 1.4999999999999999e-07, trailing zeros dropped in both notations
  Checker check(false);
  Checker with_printf(true);
  std::mt19937_64 rng(7);
  char text[64];
  for (int i = 0; i < 1000000; ++i) {
    const int digits = 1 + int(rng() % 17);
    std::uint64_t n = rng() % 100000000000000000ull;
    for (int d = digits; d < 17; ++d) n /= 10;
    const int exp = int(rng() % 60) - 30;
    std::snprintf(text, sizeof text, "%s%llue%d", (rng() & 1) ? "-" : "", static_cast<unsigned long long>(n), exp);
    const double v = std::strtod(text, nullptr);
    check(v);
    if (i % 10 == 0) with_printf(v);
  }
  EXPECT_EQ(check.failed + with_printf.failed, 0);
}

}  // namespace
