// util::format_g17 (util/decimal.h) prints what snprintf("%.17g") prints: over random bit
// patterns (subnormals, infinities and NaNs included), uniform values of the ranges a
// trace prints, integers and dyadic fractions (exact ties at the 18th digit), powers of
// ten and the ends of the fast path.
#include "relray/util/decimal.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <gtest/gtest.h>
#include <random>

namespace relray::util {
namespace {

void expect_printf(double v) {
  char a[40], b[40];
  *format_g17(a, v) = '\0';
  std::snprintf(b, sizeof b, "%.17g", v);
  ASSERT_STREQ(a, b) << "bits of the value: " << std::hexfloat << v;
}

TEST(Decimal, FormatG17IsPrintfsPercent17g) {
  std::mt19937_64 r(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 300000; ++i) {
    std::uint64_t bits = r();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    expect_printf(d);
    expect_printf(std::ldexp(double(r() >> 11), int(r() % 120) - 100));
    expect_printf(std::ldexp(double(r() >> (11 + r() % 50)), int(r() % 120) - 100));
    expect_printf(u(r));
    expect_printf(u(r) * 1e-5);
    expect_printf(u(r) * 1e15);
    expect_printf(double(std::int64_t(r() % 100000000)) / 1024.0);
  }
  for (int e = -80; e < 60; ++e)
    for (int m = 1; m < 300; ++m) {
      expect_printf(std::ldexp(double(m), e));
      expect_printf(m * std::pow(10.0, e % 23));
    }
  for (double v : {0.0,
                   -0.0,
                   1e-22,
                   std::nextafter(1e-22, 0.0),
                   1e16,
                   9007199254740992.0,
                   std::nextafter(9007199254740992.0, 0.0),
                   9999999999999998.0,
                   1e-4,
                   std::nextafter(1e-4, 0.0),
                   0.1,
                   0.5,
                   1.0,
                   2.0 / 3.0,
                   1e-5,
                   123456789012345678.0,
                   4.9e-324,
                   1.7976931348623157e308,
                   double(INFINITY),
                   -double(INFINITY),
                   double(NAN)})
    expect_printf(v);
}

} // namespace
} // namespace relray::util
