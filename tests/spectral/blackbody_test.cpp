// Planck and Rayleigh-Jeans spectral radiance (docs/physics.md section 3) against long double
// textbook evaluations (spectral_oracle.h), physical laws with independently known
// constants (Wien, Stefan-Boltzmann), and the limits: 0 rather than NaN where
// x = hc/(lambda k T) > 700, and the Rayleigh-Jeans limit at long wavelengths.
#include "relray/spectral/blackbody.h"
#include "support/spectral_oracle.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace {

namespace o = relray_test::spectral;
using relray::spectral::planck_radiance;
using relray::spectral::rayleigh_jeans_radiance;

struct Point {
  double lambda_m, T;
};

TEST(PlanckRadiance, MatchesLongDoubleTextbookFormula) {
  const Point pts[] = {{500e-9, 5778.0},  {555e-9, 6500.0}, {300e-9, 2800.0}, {830e-9, 1000.0},
                       {360e-9, 10000.0}, {10e-6, 300.0},   {1e-3, 2.725},    {2e-6, 1500.0},
                       {1e-7, 1e6},       {3.17e-9, 6500.0} /* x ~ 699, value ~1e-277 */};
  for (const Point& p : pts) {
    const long double expected = o::planck(p.lambda_m, p.T);
    const double got = planck_radiance(p.lambda_m, p.T);
    ASSERT_GT(expected, 0.0L);
    // Conditioning: B ~ exp(-x), and x = hc/(lambda k T) is necessarily rounded in double
    // (relative ~eps), which costs ~x eps relative in B (7e-14 at x ~ 699).
    const double x = double(o::kH * o::kC / (p.lambda_m * o::kK * p.T));
    const double tol = 1e-14 + 4 * x * std::numeric_limits<double>::epsilon();
    EXPECT_NEAR(got / double(expected), 1.0, tol) << p.lambda_m << " m, " << p.T << " K";
  }
}

// A few absolute anchors so that a constant typo in both code and oracle cannot hide:
// B(500 nm, 5778 K) = 2.6377e13 W sr^-1 m^-3 (well-known solar blackbody value).
TEST(PlanckRadiance, AbsoluteAnchor) { EXPECT_NEAR(planck_radiance(500e-9, 5778.0) / 2.6377e13, 1.0, 2e-4); }

// Wien's displacement law, b = 2.897771955e-3 m K (CODATA 2018): B has its maximum over
// lambda at b / T. Check that B at the peak exceeds B 0.1 % to either side.
TEST(PlanckRadiance, WienPeak) {
  const double b = 2.897771955e-3;
  for (double T : {300.0, 2800.0, 6500.0, 1e5}) {
    const double peak = planck_radiance(b / T, T);
    EXPECT_GT(peak, planck_radiance(b / T * 1.001, T)) << T;
    EXPECT_GT(peak, planck_radiance(b / T / 1.001, T)) << T;
  }
}

// Stefan-Boltzmann: integral of B over all wavelengths = sigma T^4 / pi, with
// sigma = 5.670374419e-8 W m^-2 K^-4 (CODATA 2018). Integrated in the test with Simpson's
// rule in ln(lambda) over 1e-9 .. 1 m (far beyond both tails at these T).
TEST(PlanckRadiance, StefanBoltzmann) {
  const long double sigma = 5.670374419e-8L, pi = std::numbers::pi_v<long double>;
  for (double T : {300.0, 2800.0, 6500.0}) {
    const int N = 20000; // even
    const long double a = std::log(1e-9L), bb = std::log(1.0L), h = (bb - a) / N;
    long double s = 0;
    for (int i = 0; i <= N; ++i) {
      const long double l = std::exp(a + h * i);
      const long double f = (long double)planck_radiance(double(l), T) * l; // d lambda = lambda d ln lambda
      s += f * ((i == 0 || i == N) ? 1 : (i % 2 ? 4 : 2));
    }
    s *= h / 3;
    const long double expected = sigma * std::pow((long double)T, 4.0L) / pi;
    EXPECT_NEAR(double(s / expected), 1.0, 1e-8) << T;
  }
}

// x > 700 (tiny lambda or tiny T): the value is 0, never NaN or inf. Non-positive inputs
// give 0 as documented.
TEST(PlanckRadiance, ZeroNotNanWhereExponentOverflows) {
  const Point pts[] = {
      {1e-9, 1.0},   {1e-300, 6500.0}, {500e-9, 1e-300}, {1e-12, 3.0}, {3.1e-9, 6500.0} /* x ~ 714 */,
      {500e-9, 1.0}, {4.9e-324, 1e4}};
  for (const Point& p : pts) {
    const double v = planck_radiance(p.lambda_m, p.T);
    EXPECT_EQ(v, 0.0) << p.lambda_m << " m, " << p.T << " K";
    EXPECT_FALSE(std::signbit(v));
  }
  EXPECT_EQ(planck_radiance(500e-9, 0.0), 0.0);
  EXPECT_EQ(planck_radiance(0.0, 6500.0), 0.0);
  EXPECT_EQ(planck_radiance(-1e-7, 6500.0), 0.0);
  EXPECT_EQ(planck_radiance(500e-9, -10.0), 0.0);
  // Monotone in T at fixed lambda, including across the x = 700 cut-off.
  double prev = 0.0;
  for (double T = 1.0; T < 1e7; T *= 1.5) {
    const double v = planck_radiance(1e-8, T);
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, prev) << T;
    prev = v;
  }
}

// Long wavelengths: B / RJ = x / expm1(x) -> 1 - x/2 (long double oracle), so B must be
// finite, positive, and approach 2 c k T lambda^-4.
TEST(PlanckRadiance, RayleighJeansLimitAtLongWavelengths) {
  for (double T : {3.0, 300.0, 6500.0, 1e5}) {
    for (double l : {1e-3, 1.0, 1e3, 1e10, 1e30}) {
      const long double x = o::kH * o::kC / ((long double)l * o::kK * T);
      const long double expected = o::rayleigh_jeans(l, T) * x / std::expm1(x);
      const double got = planck_radiance(l, T);
      ASSERT_TRUE(std::isfinite(got) && got > 0.0) << l << " m, " << T << " K";
      EXPECT_NEAR(got / double(expected), 1.0, 1e-14) << l << " m, " << T << " K";
      if (x < 1e-6L) {
        EXPECT_NEAR(got / rayleigh_jeans_radiance(l, T), 1.0, 1e-6);
      }
    }
  }
}

// docs/physics.md section 3: every spectrum must be defined for every lambda > 0 because the
// renderer evaluates lambda'/D (docs/physics.md section 2 promises eta up to ~700, where
// 1/D ~ 1e304). In the Rayleigh-Jeans regime the radiance 2ckT lambda^-4 is a normal
// double up to lambda ~ 1e74 m (T = 2800 K), so B must stay within rounding of it there,
// rather than dropping to 0 when the intermediate lambda^5 overflows (lambda > ~1.4e61 m).
// Fails today for 1e62 and 1e70, 1e72 m (returns 0); see the report in
// observed_extreme_test.cpp for the consequence (NaN tristimulus values).
TEST(PlanckRadiance, DefinedAtAstronomicalWavelengths) {
  for (double T : {2800.0, 6500.0}) {
    for (double l : {1e50, 1e60, 1e62, 1e70, 1e72}) {
      const long double expected = o::rayleigh_jeans(l, T); // x < 1e-60: B = RJ to 1e-60
      ASSERT_GT(expected, (long double)std::numeric_limits<double>::min());
      EXPECT_NEAR(planck_radiance(l, T) / double(expected), 1.0, 1e-14) << l << " m, " << T << " K";
    }
  }
}

TEST(RayleighJeansRadiance, MatchesClosedForm) {
  const Point pts[] = {{500e-9, 5778.0}, {1e-3, 3.0}, {1.0, 300.0}, {1e-7, 1e6}, {1e70, 6500.0}};
  for (const Point& p : pts)
    EXPECT_NEAR(rayleigh_jeans_radiance(p.lambda_m, p.T) / double(o::rayleigh_jeans(p.lambda_m, p.T)), 1.0,
                1e-15)
        << p.lambda_m;
  EXPECT_EQ(rayleigh_jeans_radiance(500e-9, 0.0), 0.0);
  EXPECT_EQ(rayleigh_jeans_radiance(0.0, 300.0), 0.0);
  // RJ always exceeds Planck (x / expm1(x) < 1) and the two meet at long wavelengths.
  EXPECT_GT(rayleigh_jeans_radiance(500e-9, 6500.0), planck_radiance(500e-9, 6500.0));
}

// The exact identity of docs/physics.md section 3 / oracle 5, pointwise:
// D^-5 B(lambda'/D, T) = B(lambda', T/D), for observer wavelengths across the CMF range.
TEST(PlanckRadiance, TemperatureDopplerIdentityPointwise) {
  for (double T : {2800.0, 6500.0}) {
    for (double D : {0.05, 0.3, 0.7, 1.0, 1.5, 3.0, 20.0}) {
      for (double lp = 360e-9; lp <= 830e-9; lp += 10e-9) {
        const double lhs = std::pow(D, -5.0) * planck_radiance(lp / D, T);
        const double rhs = planck_radiance(lp, T / D);
        const long double oracle = o::planck(lp, (long double)T / D);
        if (oracle < 1e-300L) continue; // deep Wien tail, both underflow
        EXPECT_NEAR(lhs / double(oracle), 1.0, 1e-13) << "T " << T << " D " << D << " l " << lp;
        EXPECT_NEAR(rhs / double(oracle), 1.0, 1e-13) << "T " << T << " D " << D << " l " << lp;
      }
    }
  }
}

} // namespace
