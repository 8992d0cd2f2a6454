// "%.17g" of a double, exactly as printf and std::to_chars(general, 17) write it.
//
// A finite nonzero v is m 2^e (m < 2^53). Normalised to mn 2^en with the top bit of the 64-bit
// mn set, its leading bit is b = en + 63 and its decimal exponent is E0 = floor(b log10 2) or
// E0 + 1, so x = v 10^k with k = 16 - E0 lies in [10^16, 2 10^17). The table (generated with
// exact integers by format_g17_table.py) holds 10^k = (P + f) 2^B with a 128-bit P, 0 <= f < 1.
// mn P is a 192-bit product; its top 128 bits T are taken, so that the true x lies in
// [T, T + 2) units of 2^-s, s = -(en + B) - 64 (69..75 fraction bits): the dropped low word of
// mn P is below one unit, mn f below another. Rounding x (or x / 10 when x >= 10^17) to an
// integer then needs only the fraction against one half, and is decided unless the fraction is
// within those two units of the half: then (a true tie of the 17th digit, for one; otherwise
// about 2^-68 of the values) std::to_chars decides. The 17 digits are emitted two at a time and
// laid out by the %g rules: the exponent form when the decimal exponent X < -4 or X >= 17,
// otherwise fixed notation; trailing zeros of the fraction and a bare point removed; the exponent
// with a sign and at least two digits.
#include "seapkm/io/format_g17.hpp"

#include <charconv>
#include <cstdint>
#include <cstring>
#if defined(__SSE2__) && !defined(SEAPKM_FORMAT_G17_SCALAR)  // the macro: the portable path, for testing
#include <emmintrin.h>
#endif

namespace seapkm {
namespace format_g17_detail {

struct Pow10 {
  std::uint64_t hi, lo;
  int shift;
};
#include "format_g17_table.inl"

using u128 = unsigned __int128;
constexpr std::uint64_t kE16 = 10000000000000000ull;
constexpr std::uint64_t kE17 = 100000000000000000ull;

inline void put2(char* p, std::uint32_t v) {  // v < 100
  p[0] = char('0' + v / 10);
  p[1] = char('0' + v % 10);
}

// The eight decimal digits of v < 10^8 as byte values 0..9, the first digit in the lowest byte
// (so that a little-endian store writes them in reading order): v splits into two 4-digit
// halves in 32-bit lanes, each into two 2-digit quarters in 16-bit lanes, each into two digits
// in bytes, the divisions by 100 and 10 done in all lanes at once by multiplying with
// 2^20 / 100 and 2^10 / 10 rounded up (exact for lane values below 10^4 and 100).
inline std::uint64_t digits8(std::uint32_t v) {
  std::uint64_t x = (v / 10000) | (std::uint64_t(v % 10000) << 32);
  std::uint64_t q = ((x * 10486) >> 20) & 0x0000007f0000007full;
  x = q | ((x - q * 100) << 16);
  q = ((x * 103) >> 10) & 0x000f000f000f000full;
  return q | ((x - q * 10) << 8);
}

// digits8 of a and of b at once (a, b < 10^8), in the two 64-bit halves of an SSE2 register,
// and how many of the 16 digits are trailing zeros:
// the 4-digit halves by a multiply with 2^45 / 10^4 rounded up (exact below 2^32), then the same
// lane splits as digits8 with 16-bit multiplies (the high half of g 5243 >> 3 is g / 100 below
// 10^4, of y 6554 is y / 10 below 100).
inline int digits16(std::uint32_t a, std::uint32_t b, std::uint64_t& wa, std::uint64_t& wb) {
#if defined(__SSE2__) && !defined(SEAPKM_FORMAT_G17_SCALAR)  // the macro: the portable path, for testing
  const __m128i v = _mm_set_epi64x(b, a);
  const __m128i q4 = _mm_srli_epi64(_mm_mul_epu32(v, _mm_set1_epi32(int(3518437209u))), 45);
  const __m128i r4 = _mm_sub_epi32(v, _mm_mul_epu32(q4, _mm_set1_epi32(10000)));
  const __m128i g = _mm_or_si128(q4, _mm_slli_epi64(r4, 32));  // 32-bit lanes: 4-digit groups
  const __m128i q2 = _mm_srli_epi16(_mm_mulhi_epu16(g, _mm_set1_epi16(5243)), 3);
  const __m128i r2 = _mm_sub_epi16(g, _mm_mullo_epi16(q2, _mm_set1_epi16(100)));
  const __m128i y = _mm_or_si128(q2, _mm_slli_epi32(r2, 16));  // 16-bit lanes: 2-digit pairs
  const __m128i q1 = _mm_mulhi_epu16(y, _mm_set1_epi16(6554));
  const __m128i r1 = _mm_sub_epi16(y, _mm_mullo_epi16(q1, _mm_set1_epi16(10)));
  const __m128i w = _mm_or_si128(q1, _mm_slli_epi16(r1, 8));  // bytes: one digit each
  wa = std::uint64_t(_mm_cvtsi128_si64(w));
  wb = std::uint64_t(_mm_cvtsi128_si64(_mm_unpackhi_epi64(w, w)));
  // bit i set: digit i is 0; the trailing zeros are the set bits from bit 15 down
  const unsigned zero = unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(w, _mm_setzero_si128())));
  return __builtin_clz(~(zero << 16));  // 16 when all are 0 (the low half of ~ is all ones)
#else
  wa = digits8(a);
  wb = digits8(b);
  return wb != 0 ? __builtin_clzll(wb) / 8 : wa != 0 ? 8 + __builtin_clzll(wa) / 8 : 16;
#endif
}

inline void store8(char* p, std::uint64_t w) {  // the bytes of w, lowest first
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  std::memcpy(p, &w, 8);
#else
  for (int i = 0; i < 8; ++i) p[i] = char(w >> (8 * i));
#endif
}

__attribute__((noinline)) char* fallback(double v, char* out) {
  return std::to_chars(out, out + kFormatG17MaxChars, v, std::chars_format::general, 17).ptr;
}

__attribute__((always_inline)) inline char* format(double v, char* out) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const std::uint64_t fraction = bits & ((std::uint64_t(1) << 52) - 1);
  const int biased = int(bits >> 52) & 0x7ff;
  if (biased == 0x7ff || (biased == 0 && fraction == 0)) return fallback(v, out);  // inf, nan, +-0
  const bool normal = biased != 0;  // else subnormal: no implicit bit, the exponent of biased 1
  const std::uint64_t m = fraction | (std::uint64_t(normal) << 52);
  const int e = (normal ? biased : 1) - 1075;
  const int lz = __builtin_clzll(m);
  const std::uint64_t mn = m << lz;
  const int en = e - lz;
  const int e0 = ((en + 63) * 78913) >> 18;  // floor((en + 63) log10 2), checked by the generator
  const Pow10& p = kPow10[16 - e0 - kPow10Min];
  // T = top 128 of the 192 bits of mn P (no overflow: mn P.hi <= (2^64 - 1)^2)
  const u128 t = u128(mn) * p.hi + ((u128(mn) * p.lo) >> 64);
  const std::uint64_t t_hi = std::uint64_t(t >> 64), t_lo = std::uint64_t(t);
  // x = T 2^-s, s = 64 + r, r in [5, 11]: the integer part is t_hi >> r, the fraction the low r
  // bits of t_hi and all of t_lo
  const int r = -(en + p.shift) - 128;
  const std::uint64_t ip = t_hi >> r;
  std::uint64_t frac_hi = t_hi & ((std::uint64_t(1) << r) - 1);
  // 18 digits (x >= 10^17, E0 one too low): round x / 10 instead, whose fraction is
  // (ip mod 10 + x - ip) / 10; chosen without a branch (it is taken about a third of the time)
  const bool big = ip >= kE17;
  const std::uint64_t tenth = ip / 10;
  std::uint64_t d = big ? tenth : ip;
  frac_hi += big ? (ip - tenth * 10) << r : 0;
  int exp10 = e0 + int(big);
  // round half: fraction (frac_hi, t_lo) in units of 2^-s against h = 2^(s-1) (or 5 2^s for the
  // 18-digit case); the true x lies in [T, T + 2) units, so h - 1 and h cannot be decided
  const std::uint64_t h = big ? std::uint64_t(5) << r : std::uint64_t(1) << (r - 1);
  const u128 frac = (u128(frac_hi) << 64) | t_lo, half = u128(h) << 64;
  if (frac - (half - 1) < 2) return fallback(v, out);  // frac is half - 1 or half
  d += frac > half;
  if (d == kE17) {
    d = kE16;
    ++exp10;
  }

  // the 17 digits: c0, then the words w1 (digits 1..8) and w2 (9..16), '0' not yet added
  const std::uint64_t upper = d / 100000000;  // the first nine digits
  const std::uint32_t c0 = std::uint32_t(upper / 100000000);
  std::uint64_t w1, w2;
  // significant digits, trailing zeros dropped (c0 > 0)
  const int n = 17 - digits16(std::uint32_t(upper - std::uint64_t(c0) * 100000000),
                              std::uint32_t(d - upper * 100000000), w1, w2);
  constexpr std::uint64_t kZeros = 0x3030303030303030ull;  // '0' in every byte
  const char first = char('0' + c0);
  *out = '-';
  out += bits >> 63;
  if (exp10 < -4 || exp10 >= 17) {  // d.ddde+XX
    out[0] = first;
    out[1] = '.';
    store8(out + 2, w1 | kZeros);
    store8(out + 10, w2 | kZeros);
    out += n > 1 ? n + 1 : 1;
    std::uint32_t a = std::uint32_t(exp10 < 0 ? -exp10 : exp10);
    out[0] = 'e';
    out[1] = exp10 < 0 ? '-' : '+';
    if (a >= 100) {
      out[2] = char('0' + a / 100);
      put2(out + 3, a % 100);
      return out + 5;
    }
    put2(out + 2, a);
    return out + 4;
  }
  if (exp10 < 0) {  // 0.000ddd: one to four zeros before the digits
    const int zeros = -exp10 - 1;  // after the point: 0 .. 3
    store8(out, kZeros);
    out[1] = '.';
    out += 2 + zeros;
    out[0] = first;
    store8(out + 1, w1 | kZeros);
    store8(out + 9, w2 | kZeros);
    return out + n;
  }
  // ddd.ddd: the first digit, then A = digits 1..8 and B = digits 9..16 with the point after
  // `whole` digits: put into the word (A or B) it falls in by masks and shifts, no branch
  const int whole = exp10 + 1;  // 1 .. 17
  const std::uint64_t a = w1 | kZeros, b = w2 | kZeros;
  out[0] = first;
  if (whole == 17) {
    store8(out + 1, a);
    store8(out + 9, b);
    return out + 17;
  }
  const int k = whole - 1;   // digits of A:B before the point, 0 .. 15
  const bool in_a = k < 8;
  const int j = k & 7;       // ... of the word the point falls in
  const std::uint64_t word = in_a ? a : b;
  const std::uint64_t upto = ~std::uint64_t(0) >> (56 - 8 * j);  // bytes 0 .. j
  const std::uint64_t dotted = (word & (upto >> 8)) | (std::uint64_t('.') << (8 * j)) | ((word << 8) & ~upto);
  store8(out + 1, in_a ? dotted : a);
  store8(out + 9, in_a ? (a >> 56) | (b << 8) : dotted);
  out[17] = char(b >> 56);
  return out + (n > whole ? n + 1 : whole);
}

}  // namespace format_g17_detail

char* format_g17(double v, char* out) { return format_g17_detail::format(v, out); }

char* format_g17_csv_rows(const double* const* columns, const std::int64_t* strides, std::size_t n_columns,
                          std::size_t begin, std::size_t end, char* out) {
  if (n_columns == 0) return out;
  for (std::size_t i = begin; i < end; ++i) {
    for (std::size_t j = 0; j < n_columns; ++j) {
      out = format_g17_detail::format(columns[j][std::int64_t(i) * strides[j]], out);
      *out++ = ',';
    }
    out[-1] = '\n';
  }
  return out;
}

}  // namespace seapkm
