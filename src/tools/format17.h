// printf's "%.17g" of a double, exactly, for csv::write: the same bytes as
// std::to_chars(..., chars_format::general, 17), at a fraction of its cost
// for the numbers a trial holds (about 1e-11 to 1e17).
//
// x = m 2^e (m the 53-bit significand). With k = floor(log10 |x|) and
// s = 16 - k in [0, 27], x 10^s = m 5^s 2^(e+s), and m 5^s < 2^53 2^63 is an
// exact 128-bit integer: shifting it by e + s, rounding half to even on the
// shifted-out bits, gives the 17 significant digits exactly as printf
// rounds them. Every other double (zero, subnormals, other magnitudes,
// inf, nan) goes to std::to_chars. test/test_csv_format.cpp compares both
// with snprintf on millions of values.
#ifndef JK_TOOLS_FORMAT17_H
#define JK_TOOLS_FORMAT17_H

#include <charconv>
#include <cstdint>
#include <cstring>

namespace jk {
namespace csv {

// GCC's 128-bit integer (__extension__: -Wpedantic knows it is no ISO type)
__extension__ typedef unsigned __int128 Uint128;

// The room format17 needs at p: the longest result,
// "-2.2250738585072014e-308". Shorter ones are stored in whole words past
// their end, but within this.
constexpr int kFormat17Max = 24;

namespace detail {

// The 8 decimal digits of v < 10^8 as bytes 0-9, the first in the lowest
// byte (the order they are stored in, little-endian): split in 32-, 16-,
// then 8-bit lanes, each lane's quotient by a multiply and shift.
inline uint64_t digits8(uint32_t v) {
  const uint64_t abcd_efgh = v / 10000 | static_cast<uint64_t>(v % 10000) << 32;
  const uint64_t ab_ef = (abcd_efgh * 10486) >> 20 & 0x0000007f0000007full;  // / 100
  const uint64_t ab_cd_ef_gh = ab_ef | (abcd_efgh - 100 * ab_ef) << 16;
  const uint64_t tens = (ab_cd_ef_gh * 103) >> 10 & 0x000f000f000f000full;  // / 10
  return tens | (ab_cd_ef_gh - 10 * tens) << 8;
}

}  // namespace detail

// Writes x as "%.17g" at p (kFormat17Max chars of room, no NUL); returns
// the end.
inline char *format17(char *p, double x) {
  struct Pow5 {
    uint64_t v[28];  // 5^27 < 2^63
    constexpr Pow5() : v() {
      v[0] = 1;
      for (int s = 1; s < 28; s++) v[s] = 5 * v[s - 1];
    }
  };
  static constexpr Pow5 kPow5;
  constexpr uint64_t k1e8 = 100000000, k1e16 = k1e8 * k1e8, k1e17 = 10 * k1e16;
  constexpr uint64_t kZeros = 0x3030303030303030ull;  // "00000000"
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int biased = static_cast<int>(bits >> 52 & 0x7ff);
  if (biased == 0 || biased == 0x7ff)  // zero, subnormal, inf, nan
    return std::to_chars(p, p + kFormat17Max, x, std::chars_format::general, 17).ptr;
  const uint64_t m = (bits & ((1ull << 52) - 1)) | 1ull << 52;
  const int e = biased - 1075;
  // |x| in [2^b, 2^(b+1)), b = e + 52: floor(b log10 2) is k or k - 1
  int k = ((e + 52) * 78913) >> 18;
  uint64_t n = 0;  // the 17 digits: round(|x| 10^(16 - k)), in [1e16, 1e17]
  for (;;) {
    const int s = 16 - k;
    if (s < 0 || s > 27)
      return std::to_chars(p, p + kFormat17Max, x, std::chars_format::general, 17).ptr;
    const Uint128 v = static_cast<Uint128>(m) * kPow5.v[s];
    const int shift = -(e + s);
    // right shifts round half to even: + half - 1, + 1 more if the kept
    // part is odd (no branch: the bits are random)
    n = shift <= 0
            ? static_cast<uint64_t>(v << -shift)
            : static_cast<uint64_t>(
                  (v + (static_cast<Uint128>(1) << (shift - 1)) - 1 + (v >> shift & 1)) >> shift);
    if (n <= k1e17) break;
    k++;  // the estimate was one low: rounded again from x, never from n
  }
  // |x| within half a unit of 10^(k + 1): a power of ten whose estimate was
  // low (1000 is between 2^9 and 2^10, and floor(9 log10 2) = 2)
  if (n == k1e17) {
    n = k1e16;
    k++;
  }
  *p = '-';
  p += bits >> 63;
  // the first digit, and the other 16 as bytes of w (digit 1 lowest)
  const char first = static_cast<char>('0' + n / k1e16);
  const uint64_t w1 = detail::digits8(static_cast<uint32_t>(n / k1e8 % k1e8)),
                 w2 = detail::digits8(static_cast<uint32_t>(n % k1e8));
  // the last significant digit (0-16): %g drops trailing zeros
  const int last = w2 ? 16 - __builtin_clzll(w2) / 8 : w1 ? 8 - __builtin_clzll(w1) / 8 : 0;
  const Uint128 w =
      (w1 | static_cast<Uint128>(w2) << 64) + (kZeros | static_cast<Uint128>(kZeros) << 64);
  if (k == 16) {  // 17 digits, no point
    *p = first;
    std::memcpy(p + 1, &w, 16);
    return p + 17;
  }
  if (k >= 0 && k < 16) {  // ddd.ddd: the point after digit k
    *p = first;
    // digits 1..k, '.', then the rest, the last of them (shifted out of w
    // for k = 15) stored on its own
    const Uint128 low = k ? w & (~static_cast<Uint128>(0) >> (128 - 8 * k)) : 0;
    const Uint128 high = ((w >> 8 * k) << 8) << 8 * k;
    const Uint128 with_point = low | static_cast<Uint128>('.') << 8 * k | high;
    std::memcpy(p + 1, &with_point, 16);
    p[17] = static_cast<char>(w >> 120);
    return p + 1 + (last <= k ? k : last + 1);
  }
  if (k < 0 && k >= -4) {  // 0.000ddd
    std::memcpy(p, "0.000000", 8);
    p += 1 - k;
    *p = first;
    std::memcpy(p + 1, &w, 16);
    return p + last + 1;
  }
  p[0] = first;
  p[1] = '.';
  std::memcpy(p + 2, &w, 16);
  p += last ? last + 2 : 1;
  const int a = k < 0 ? -k : k;  // at most 17 here
  const char exponent[4] = {'e', k < 0 ? '-' : '+', static_cast<char>('0' + a / 10),
                            static_cast<char>('0' + a % 10)};
  std::memcpy(p, exponent, 4);
  return p + 4;
}

}  // namespace csv
}  // namespace jk

#endif
