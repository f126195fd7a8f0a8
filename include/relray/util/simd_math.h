// exp and log in double precision as plain IEEE arithmetic (adds, multiplies, one division,
// integer shifts and masks on the bit patterns, selects): no table, no branch, no library
// call, so that a loop over arrays of them runs in SIMD lanes, and the same bits in every
// compilation (x86-64's baseline SSE2, AVX2 and AVX-512F clones of one loop, chosen at load
// time: util/simd.h), provided no product is fused into an FMA (CMakeLists.txt's
// -ffp-contract=off). (GCC turns their selects into SIMD blends only where comparisons may
// not trap: the file of such a loop is compiled with -fno-trapping-math, CMakeLists.txt.)
// For the batch of Planck observations (spectral/planck_table.h),
// where glibc's scalar exp and log were 10 % of a render.
//
// Both are fdlibm's algorithms (e_exp.c and e_log.c of fdlibm 5.3: the reductions and the
// minimax coefficients as published there, error < 1 ulp), with the branches replaced by
// selects. (fdlibm: Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
// Developed at SunPro, a Sun Microsystems, Inc. business. Permission to use, copy, modify,
// and distribute this software is freely granted, provided that this notice is preserved.)
//   exp: x = n ln2 + r, |r| <= ln2 / 2, n = rint(x / ln2) by the 1.5 * 2^52 rounding trick;
//        e^r = 1 + 2r / (R(r^2) - r) in fdlibm's form; 2^n applied as 2^n1 * 2^n2 with
//        n1 + n2 = n, both normal, so that overflow gives +inf and a result in the subnormal
//        range is rounded by the last product alone (y's own rounding aside). x > 709.78... gives
//        +inf, x < -745.13... gives 0, NaN gives NaN, +-inf give inf and 0.
//   log: x = 2^k m, m in [sqrt(2)/2, sqrt(2)), s = f / (2 + f), f = m - 1, and fdlibm's
//        polynomial in s^2; subnormal x are first scaled by 2^54. log(1) = 0 exactly,
//        log(+-0) = -inf, log(x < 0) = NaN, log(+inf) = +inf, log(NaN) = NaN.
// Tested against std::exp and std::log over the whole double range, including the
// overflow and underflow thresholds, subnormal arguments and results, and the special
// values: within kSimdMathUlps of glibc's (tests/util/simd_math_test.cpp).
#pragma once

#include <bit>
#include <cstdint>
#include <limits>

namespace relray::util {

// The stated bound of simd_exp and simd_log against glibc's exp and log, in units in the
// last place of glibc's result (of the subnormal grid below DBL_MIN).
inline constexpr int kSimdMathUlps = 1;

[[gnu::always_inline]] inline double simd_exp(double x) {
  constexpr double kInvLn2 = 1.44269504088896338700e+00;
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kP1 = 1.66666666666666019037e-01, kP2 = -2.77777777770155933842e-03,
                   kP3 = 6.61375632143793436117e-05, kP4 = -1.65339022054652515390e-06,
                   kP5 = 4.13813679705723846039e-08;
  constexpr double kRound = 0x1.8p52;         // adding it rounds to an integer (|v| < 2^51)
  constexpr double kBias = 0x1.8p52 + 1023.0; // its low mantissa bits then hold n + 1023
  constexpr double kOver = 7.09782712893383973096e+02, kUnder = -7.45133219101941108420e+02;
  // Clamped so that n stays within [-1076, 1025] (the result is then 0 or inf anyway);
  // NaN passes both comparisons and stays NaN.
  // (Every operand of a select is computed before it and no comparison is nested in one:
  // plain blends in SIMD lanes.)
  const bool below = (x < -746.0);
  const bool above = (x > 710.0);
  const double xl = below ? -746.0 : x;
  const double xc = above ? 710.0 : xl;
  const double n = (xc * kInvLn2 + kRound) - kRound;
  const double hi = xc - n * kLn2Hi, lo = n * kLn2Lo; // n * kLn2Hi is exact for |n| < 2^11
  const double r = hi - lo;
  const double t = r * r;
  const double c = r - t * (kP1 + t * (kP2 + t * (kP3 + t * (kP4 + t * kP5))));
  const double y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
  // 2^n1 2^n2, n2 = rint(n / 2), n1 = n - n2: both in [-538, 513], normal, exact powers.
  const double n2 = (n * 0.5 + kRound) - kRound;
  const double n1 = n - n2;
  const double s1 = std::bit_cast<double>(std::bit_cast<std::uint64_t>(n1 + kBias) << 52);
  const double s2 = std::bit_cast<double>(std::bit_cast<std::uint64_t>(n2 + kBias) << 52);
  const double v = (y * s1) * s2; // y s1 exact (normal); one rounding in the last product
  const bool over = x > kOver, under = x < kUnder, nan = x != x;
  const double quiet = x + x;
  const double big = over ? std::numeric_limits<double>::infinity() : v;
  const double res = under ? 0.0 : big;
  return nan ? quiet : res;
}

[[gnu::always_inline]] inline double simd_log(double x) {
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kLg1 = 6.666666666666735130e-01, kLg2 = 3.999999999940941908e-01,
                   kLg3 = 2.857142874366239149e-01, kLg4 = 2.222219843214978396e-01,
                   kLg5 = 1.818357216161805012e-01, kLg6 = 1.531383769920937332e-01,
                   kLg7 = 1.479819860511658591e-01;
  constexpr double kMin = 0x1p-1022, kSqrt2 = 1.41421356237309504880;
  constexpr std::uint64_t kMantissa = (std::uint64_t(1) << 52) - 1, kOne = 0x3ff0000000000000;
  constexpr std::uint64_t kTwo52 = 0x4330000000000000; // the bits of 2^52
  // Subnormals scaled into the normal range (exactly), their exponent lowered by 54.
  const bool sub = x < kMin;
  const double scaled = x * 0x1p54;
  const double xs = sub ? scaled : x;
  const double kadj = sub ? 1077.0 : 1023.0; // the bias, plus 54 for scaled subnormals
  const std::uint64_t b = std::bit_cast<std::uint64_t>(xs);
  // The biased exponent as a double: 2^52 + e (e < 2^11 in the low mantissa bits) - 2^52.
  const double e = std::bit_cast<double>(kTwo52 | (b >> 52)) - 0x1p52;
  const double m = std::bit_cast<double>((b & kMantissa) | kOne); // [1, 2)
  const bool upper = m > kSqrt2;
  const double half = m * 0.5, e1 = e + 1.0;
  const double mm = upper ? half : m; // exact
  const double k = (upper ? e1 : e) - kadj;
  const double f = mm - 1.0; // exact: mm in [sqrt(2)/2, sqrt(2))
  const double s = f / (2.0 + f);
  const double z = s * s, w = z * z;
  const double t1 = w * (kLg2 + w * (kLg4 + w * kLg6));
  const double t2 = z * (kLg1 + w * (kLg3 + w * (kLg5 + w * kLg7)));
  const double R = t2 + t1;
  const double hfsq = 0.5 * f * f;
  const double v = k * kLn2Hi - ((hfsq - (s * (hfsq + R) + k * kLn2Lo)) - f);
  // Special values: 0 -> -inf, negative -> NaN, +inf and NaN -> themselves.
  const bool is_zero = x == 0.0, is_neg = x < 0.0, is_inf = x == std::numeric_limits<double>::infinity(),
             nan = x != x;
  const double quiet = x + x;
  const double zero = is_zero ? -std::numeric_limits<double>::infinity() : v;
  const double neg = is_neg ? std::numeric_limits<double>::quiet_NaN() : zero;
  const double inf = is_inf ? x : neg;
  return nan ? quiet : inf;
}

} // namespace relray::util
