// util/simd_math.h's exp and log against glibc's over the whole double range: random
// arguments uniform in value and in bit pattern, the overflow and underflow thresholds of
// exp and the arguments next to them, results and arguments in the subnormal range, and
// the special values (+-0, +-inf, NaN, negative log arguments). Within kSimdMathUlps.
#include "relray/util/simd_math.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <vector>

namespace {

using relray::util::kSimdMathUlps;
using relray::util::simd_exp;
using relray::util::simd_log;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Distance in units in the last place (on the grid of doubles, subnormals included); NaN
// against NaN is 0, NaN against a number or numbers of opposite sign are "far".
std::int64_t ulps(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b) ? 0 : INT64_MAX;
  if (a == b) return 0;
  if (std::signbit(a) != std::signbit(b)) return INT64_MAX;
  const std::int64_t x = std::bit_cast<std::int64_t>(a), y = std::bit_cast<std::int64_t>(b);
  return x > y ? x - y : y - x;
}

// Arguments: uniform over [lo, hi], and around each of `near` the 64 doubles either side.
std::vector<double> arguments(double lo, double hi, int count, std::vector<double> near, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> x;
  for (int i = 0; i < count; ++i)
    x.push_back(u(rng));
  for (double c : near) {
    double v = c;
    for (int k = 0; k < 64; ++k)
      v = std::nextafter(v, -kInf);
    for (int k = 0; k < 129; ++k, v = std::nextafter(v, kInf))
      x.push_back(v);
  }
  return x;
}

TEST(SimdMath, ExpWithinItsUlpBoundOfGlibcEverywhere) {
  const double over = std::log(std::numeric_limits<double>::max()); // 709.78...
  const double under = -745.1332191019411;                          // below: 0
  const double sub = std::log(std::numeric_limits<double>::min());  // -708.39...: subnormal below
  std::vector<double> x =
      arguments(-760.0, 720.0, 2000000, {over, under, sub, 0.0, -1.0, 1.0, 0.5 * std::log(2.0)}, 1);
  const std::vector<double> subn = arguments(under, sub, 200000, {}, 2); // subnormal results
  x.insert(x.end(), subn.begin(), subn.end());
  // Small and subnormal arguments (exp = 1 + x to rounding), both signs.
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200000; ++i) {
    const double m = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    x.push_back(std::ldexp(m, -int(rng() % 1080)));
  }
  std::int64_t worst = 0;
  double at = 0.0;
  for (double v : x) {
    const std::int64_t d = ulps(simd_exp(v), std::exp(v));
    if (d > worst) {
      worst = d;
      at = v;
    }
  }
  EXPECT_LE(worst, kSimdMathUlps) << "at x = " << at;
  // Overflow to inf, underflow to 0, the smallest subnormal, special values.
  EXPECT_EQ(simd_exp(710.0), kInf);
  EXPECT_EQ(simd_exp(std::nextafter(over, kInf) + 1e-13), std::exp(std::nextafter(over, kInf) + 1e-13));
  EXPECT_EQ(simd_exp(1e308), kInf);
  EXPECT_EQ(simd_exp(kInf), kInf);
  EXPECT_EQ(simd_exp(-746.0), 0.0);
  EXPECT_EQ(simd_exp(-1e308), 0.0);
  EXPECT_EQ(simd_exp(-kInf), 0.0);
  EXPECT_EQ(simd_exp(-745.0), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(simd_exp(0.0), 1.0);
  EXPECT_EQ(simd_exp(-0.0), 1.0);
  EXPECT_TRUE(std::isnan(simd_exp(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(simd_exp(-std::numeric_limits<double>::quiet_NaN())));
}

TEST(SimdMath, LogWithinItsUlpBoundOfGlibcEverywhere) {
  std::vector<double> x;
  std::mt19937_64 rng(4);
  // Every positive double equally likely by bit pattern: all exponents, subnormals included.
  for (int i = 0; i < 2000000; ++i)
    x.push_back(std::bit_cast<double>(rng() >> 1));
  for (int i = 0; i < 200000; ++i) // subnormals alone
    x.push_back(std::bit_cast<double>(rng() >> 12));
  // Near 1 (the cancellation region) and around the reduction's switch at sqrt(2).
  const std::vector<double> near1 =
      arguments(0.5, 2.0, 1000000, {1.0, std::sqrt(2.0), std::sqrt(0.5), 2.0}, 5);
  x.insert(x.end(), near1.begin(), near1.end());
  for (int i = 0; i < 200000; ++i)
    x.push_back(1.0 + std::ldexp(std::uniform_real_distribution<double>(-1.0, 1.0)(rng), -int(rng() % 53)));
  for (double v : {std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
                   std::numeric_limits<double>::max(), 1e-300, 1e300})
    x.push_back(v);
  std::int64_t worst = 0;
  double at = 0.0;
  for (double v : x) {
    const std::int64_t d = ulps(simd_log(v), std::log(v));
    if (d > worst) {
      worst = d;
      at = v;
    }
  }
  EXPECT_LE(worst, kSimdMathUlps) << "at x = " << at;
  EXPECT_EQ(simd_log(1.0), 0.0); // exactly: D = 1 gives ln D = 0 (planck_table_batch.cpp)
  EXPECT_EQ(simd_log(0.0), -kInf);
  EXPECT_EQ(simd_log(-0.0), -kInf);
  EXPECT_EQ(simd_log(kInf), kInf);
  EXPECT_TRUE(std::isnan(simd_log(-1.0)));
  EXPECT_TRUE(std::isnan(simd_log(-std::numeric_limits<double>::denorm_min())));
  EXPECT_TRUE(std::isnan(simd_log(-kInf)));
  EXPECT_TRUE(std::isnan(simd_log(std::numeric_limits<double>::quiet_NaN())));
}

} // namespace
