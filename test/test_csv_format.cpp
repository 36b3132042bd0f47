// csv::format17 (src/tools/format17.h) against snprintf's "%.17g", the
// contract of every number jk_analyze writes: random doubles of every
// kind, and the cases where an exact formatter goes wrong (ties in the
// 18th digit, powers of ten and their neighbours, rounding up to a power
// of ten, the ends of its fast range).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "format17.h"

namespace {

std::string printf17(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// format17's result; "overrun" if it stored past its kFormat17Max bytes
std::string format17(double x) {
  char buf[jk::csv::kFormat17Max + 16];
  std::memset(buf, '#', sizeof buf);
  const char *end = jk::csv::format17(buf, x);
  for (std::size_t i = jk::csv::kFormat17Max; i < sizeof buf; i++)
    if (buf[i] != '#') return "overrun";
  return std::string(static_cast<const char *>(buf), end);
}

double from_bits(uint64_t b) {
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

// Checks x and -x, and their neighbours `around` steps either side;
// returns the number of mismatches (the first few are printed).
int check(double x, int around = 0) {
  static int reported = 0;
  int bad = 0;
  for (double sign : {1.0, -1.0}) {
    double y = sign * x;
    for (int i = 0; i < around; i++) y = std::nextafter(y, -INFINITY);
    for (int i = 0; i <= 2 * around; i++, y = std::nextafter(y, INFINITY)) {
      if (!std::isfinite(y)) continue;
      const std::string want = printf17(y), got = format17(y);
      if (want == got) continue;
      bad++;
      if (reported++ < 10) ADD_FAILURE() << want << " formatted as " << got;
    }
  }
  return bad;
}

TEST(Format17, UniformBitPatterns) {
  std::mt19937_64 rng(1);
  int bad = 0;
  for (int i = 0; i < 500000; i++) bad += check(from_bits(rng()));
  EXPECT_EQ(bad, 0);
}

// every binade from 2^-45 (below the fast range) to 2^62 (above it)
TEST(Format17, RandomValuesOfEveryMagnitude) {
  std::mt19937_64 rng(2);
  int bad = 0;
  for (int i = 0; i < 1000000; i++) {
    const uint64_t mantissa = rng() >> 12;
    const uint64_t biased = 1023 - 45 + rng() % 108;
    bad += check(from_bits(biased << 52 | mantissa));
  }
  EXPECT_EQ(bad, 0);
}

// short decimals and integers, as trials hold them (times k / 1000, "0.25")
TEST(Format17, DecimalsAndIntegers) {
  std::mt19937_64 rng(3);
  int bad = 0;
  for (int k = 0; k < 200000; k++) bad += check(k / 1000.0) + check(k);
  for (int i = 0; i < 200000; i++) {
    bad += check(static_cast<double>(rng() >> (11 + rng() % 53)));  // integers up to 2^53
    bad += check(static_cast<double>(rng() % 100000) * std::pow(10.0, int(rng() % 30) - 15));
  }
  EXPECT_EQ(bad, 0);
}

// a * 2^-b with a odd and a 5^b of 18 digits: its 18th significant digit is
// an exact 5 (a tie, to even); and its neighbours
TEST(Format17, TiesInThe18thDigit) {
  std::mt19937_64 rng(4);
  int bad = 0, ties = 0;
  jk::csv::Uint128 pow5 = 1;
  for (int b = 1; b <= 25; b++) {
    pow5 *= 5;
    const jk::csv::Uint128 lo = (static_cast<jk::csv::Uint128>(100000000000000000ull) + pow5 - 1) /
                                pow5,
                           hi = static_cast<jk::csv::Uint128>(999999999999999999ull) / pow5;
    const uint64_t top = 1ull << 53;
    if (lo >= top) continue;
    const uint64_t a0 = static_cast<uint64_t>(lo),
                   a1 = static_cast<uint64_t>(hi < top ? hi : top - 1);
    for (int i = 0; i < 4000; i++) {
      const uint64_t a = (a0 + rng() % (a1 - a0 + 1)) | 1;
      if (a > a1) continue;
      bad += check(std::ldexp(static_cast<double>(a), -b), 2);
      ties++;
    }
  }
  EXPECT_GT(ties, 50000);
  EXPECT_EQ(bad, 0);
}

// powers of ten, values rounding up to one (9.99999999999999999e-5), and
// powers of two (the exponent estimate's steps), with their neighbours
TEST(Format17, PowersAndTheirNeighbours) {
  int bad = 0;
  for (int j = -30; j <= 30; j++) {
    char text[64];
    std::snprintf(text, sizeof text, "1e%d", j);
    bad += check(std::strtod(text, nullptr), 40);
    for (const char *nines : {"9.99999999999999999e%d", "9.9999999999999999e%d",
                              "9.99999999999999995e%d", "9.9999999999999995e%d"}) {
      std::snprintf(text, sizeof text, nines, j);
      bad += check(std::strtod(text, nullptr), 4);
    }
  }
  for (int b = -1074; b <= 1023; b++) bad += check(std::ldexp(1.0, b), 4);
  EXPECT_EQ(bad, 0);
}

TEST(Format17, SpecialValues) {
  const double lim[] = {0.0,
                        std::numeric_limits<double>::min(),
                        std::numeric_limits<double>::denorm_min(),
                        std::numeric_limits<double>::max(),
                        std::numeric_limits<double>::epsilon(),
                        1e-11,
                        1e17,
                        0.1,
                        0.3,
                        1.0 / 3,
                        2.0 / 3,
                        M_PI};
  int bad = 0;
  for (double x : lim) bad += check(x, 8);
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(format17(-0.0), "-0");
  EXPECT_EQ(format17(1e-5), "1.0000000000000001e-05");
  EXPECT_EQ(format17(123456.0), "123456");
}

// Not a pass/fail figure: ns per number, format17 and to_chars, on values
// like jk_analyze's (printed for the record).
TEST(Format17, Speed) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-500, 500);
  std::vector<double> x(200000);
  for (double &v : x) v = u(rng);
  std::vector<char> out(x.size() * jk::csv::kFormat17Max);
  const auto time = [&](auto f) {
    const auto t0 = std::chrono::steady_clock::now();
    char *p = out.data();
    for (double v : x) p = f(p, v);
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / x.size();
  };
  const auto fast = [](char *p, double v) { return jk::csv::format17(p, v); };
  const auto std_ = [](char *p, double v) {
    return std::to_chars(p, p + jk::csv::kFormat17Max, v, std::chars_format::general, 17).ptr;
  };
  double best_fast = 1e9, best_std = 1e9;
  for (int r = 0; r < 5; r++) {
    best_fast = std::min(best_fast, time(fast));
    best_std = std::min(best_std, time(std_));
  }
  std::printf("format17 %.1f ns per number, std::to_chars %.1f ns\n", best_fast, best_std);
  RecordProperty("format17_ns", std::to_string(best_fast));
  RecordProperty("to_chars_ns", std::to_string(best_std));
}

}  // namespace
