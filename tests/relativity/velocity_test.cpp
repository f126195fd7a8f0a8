// Velocity factories (docs/physics.md section 1): every input form converts to (eta, n), and
// 1 - beta is never formed by subtraction. Expected values come from closed forms or
// from long double evaluations of the textbook formulas, never from relray itself.
#include "relray/relativity/velocity.h"

#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace {

using relray::relativity::Velocity;
using relray::relativity::VelocityError;

constexpr double kEps = std::numeric_limits<double>::epsilon();
const glm::dvec3 kX(1.0, 0.0, 0.0);

void expect_rel(double got, long double expected, double tol, const char* what) {
  const long double err = std::abs((static_cast<long double>(got) - expected) / expected);
  EXPECT_LE(static_cast<double>(err), tol)
      << what << ": got " << got << ", expected " << static_cast<double>(expected);
}

// beta 0.6 <-> gamma 1.25 <-> u = gamma beta 0.75 <-> eta = atanh(0.6) = ln 2: the 3-4-5
// triangle makes every quantity exact, so all four factories must agree to a few ulp.
TEST(VelocityFactories, ThreeFourFiveTriangleAgreesAcrossFactories) {
  const long double eta = std::log(2.0L); // atanh(0.6) = 0.5 ln(1.6 / 0.4) = ln 2
  const Velocity vs[] = {Velocity::from_beta(0.6, kX), Velocity::from_gamma(1.25, kX),
                         Velocity::from_proper_velocity(0.75, kX), Velocity::from_rapidity(double(eta), kX),
                         Velocity::from_proper_velocity_vector(glm::dvec3(0.75, 0.0, 0.0))};
  for (const Velocity& v : vs) {
    expect_rel(v.rapidity(), eta, 4 * kEps, "eta");
    expect_rel(v.beta(), 0.6L, 4 * kEps, "beta");
    expect_rel(v.gamma(), 1.25L, 4 * kEps, "gamma");
    expect_rel(v.gamma_beta(), 0.75L, 4 * kEps, "gamma beta");
    expect_rel(v.one_minus_beta(), 0.4L, 4 * kEps, "1 - beta");
    EXPECT_EQ(v.direction(), kX);
    EXPECT_NEAR(v.beta_vector().x, 0.6, 4 * kEps);
    EXPECT_NEAR(v.proper_velocity().x, 0.75, 4 * kEps);
    EXPECT_FALSE(v.at_rest());
  }
}

TEST(VelocityFactories, DirectionIsNormalisedAndVectorFormSplitsMagnitude) {
  // u = (0.45, 0, 0.6): |u| = 0.75 (3-4-5 again), n = (0.6, 0, 0.8).
  const Velocity v = Velocity::from_proper_velocity_vector(glm::dvec3(0.45, 0.0, 0.6));
  expect_rel(v.gamma_beta(), 0.75L, 4 * kEps, "|u|");
  EXPECT_NEAR(v.direction().x, 0.6, 4 * kEps);
  EXPECT_NEAR(v.direction().z, 0.8, 4 * kEps);
  // An unnormalised direction argument is only a direction.
  const Velocity w = Velocity::from_beta(0.6, glm::dvec3(0.0, -7.0, 0.0));
  EXPECT_NEAR(w.direction().y, -1.0, kEps);
  // Tiny and huge but finite direction inputs normalise without under/overflow.
  const Velocity t = Velocity::from_beta(0.5, glm::dvec3(3e-310, 4e-310, 0.0));
  EXPECT_NEAR(t.direction().x, 0.6, 4 * kEps);
  EXPECT_NEAR(t.direction().y, 0.8, 4 * kEps);
  const Velocity h = Velocity::from_beta(0.5, glm::dvec3(1e308, 1e308, 0.0));
  EXPECT_NEAR(h.direction().x, std::sqrt(0.5), 4 * kEps);
  EXPECT_TRUE(Velocity::from_proper_velocity_vector(glm::dvec3(0.0)).at_rest());
  EXPECT_TRUE(Velocity().at_rest());
  EXPECT_EQ(Velocity().beta(), 0.0);
  EXPECT_EQ(Velocity().gamma(), 1.0);
}

// beta close to 1: eta = atanh(beta) must be accurate (long double reference with the
// exact double 1 - b), and one_minus_beta must reproduce 1 - b, i.e. 1.5e-9 up to the
// representation error of 0.9999999985 itself (~1e-16 absolute, 7e-8 relative).
TEST(VelocityFactories, BetaCloseToOneKeepsRapidityAndOneMinusBeta) {
  const double b = 0.9999999985;
  const long double bl = b;
  const long double eta = 0.5L * std::log((1.0L + bl) / (1.0L - bl));
  const Velocity v = Velocity::from_beta(b, kX);
  expect_rel(v.rapidity(), eta, 2e-15, "eta");
  // 1 - b of the double b is exact in long double (and in double, by Sterbenz).
  expect_rel(v.one_minus_beta(), 1.0L - bl, 1e-13, "1 - beta vs exact 1 - b");
  expect_rel(v.one_minus_beta(), 1.5e-9L, 1e-7, "1 - beta vs 1.5e-9");
  expect_rel(v.gamma(), 1.0L / std::sqrt((1.0L - bl) * (1.0L + bl)), 1e-13, "gamma");
  expect_rel(v.beta(), bl, kEps, "beta");
}

// Small speeds: no cancellation either (eta ~ beta).
TEST(VelocityFactories, SmallSpeedsAreAccurate) {
  const Velocity v = Velocity::from_beta(1e-10, kX);
  expect_rel(v.rapidity(), std::atanh(1e-10L), 2 * kEps, "eta");
  const long double g = 1.0L + 1e-12L;
  const Velocity w = Velocity::from_gamma(double(g), kX);
  // acosh of the double nearest 1 + 1e-12, via log1p in long double.
  const long double gd = double(g);
  const long double eta = std::log1p((gd - 1.0L) + std::sqrt((gd - 1.0L) * (gd + 1.0L)));
  expect_rel(w.rapidity(), eta, 1e-14, "eta from gamma near 1");
  expect_rel(Velocity::from_proper_velocity(1e-9, kX).rapidity(), std::asinh(1e-9L), 2 * kEps, "eta from u");
}

TEST(VelocityFactories, LargeGammaAndProperVelocity) {
  for (double g : {2.0, 10.0, 1e5, 1e8, 1.0000001e8, 1e10, 1e300}) {
    const long double gl = g;
    const long double eta = std::log(gl + std::sqrt((gl - 1.0L) * (gl + 1.0L)));
    expect_rel(Velocity::from_gamma(g, kX).rapidity(), eta, 4 * kEps, "eta from gamma");
  }
  for (double u : {0.5, 3.0, 1e6, 1e200}) {
    const long double ul = u;
    const long double eta = std::log(ul + std::sqrt(ul * ul + 1.0L));
    expect_rel(Velocity::from_proper_velocity(u, kX).rapidity(), eta, 4 * kEps, "eta from u");
  }
}

// one_minus_beta = 2 e^{-2 eta} / (1 + e^{-2 eta}) (exact identity), compared in long
// double, for rapidities where beta() has long since rounded to 1 (tanh(20) == 1 in double).
TEST(VelocityFactories, OneMinusBetaAtLargeRapidity) {
  for (double eta : {5.0, 19.0, 20.0, 50.0, 100.0, 300.0, 350.0}) {
    const Velocity v = Velocity::from_rapidity(eta, kX);
    const long double e2 = std::exp(-2.0L * eta);
    expect_rel(v.one_minus_beta(), 2.0L * e2 / (1.0L + e2), 1e-14, "1 - beta");
    expect_rel(v.gamma(), std::cosh(static_cast<long double>(eta)), 1e-14, "gamma");
    expect_rel(v.gamma_beta(), std::sinh(static_cast<long double>(eta)), 1e-14, "gamma beta");
  }
  EXPECT_EQ(Velocity::from_rapidity(20.0, kX).beta(), 1.0);
}

// eta = 700, the documented maximum: gamma ~ 5e303 is finite, beta rounds to 1. The true
// 1 - beta = 2 e^{-1400} ~ 1.5e-608 is below the smallest subnormal double, so the
// correctly rounded double answer is +0 (not NaN, not negative): compare with the long
// double value rounded to double.
TEST(VelocityFactories, RapiditySevenHundred) {
  const Velocity v = Velocity::from_rapidity(700.0, glm::dvec3(0.0, 0.0, -2.0));
  EXPECT_TRUE(std::isfinite(v.gamma()));
  EXPECT_TRUE(std::isfinite(v.gamma_beta()));
  expect_rel(v.gamma(), std::cosh(700.0L), 1e-14, "gamma");
  expect_rel(v.gamma_beta(), std::sinh(700.0L), 1e-14, "gamma beta");
  EXPECT_EQ(v.beta(), 1.0);
  const long double e2 = std::exp(-1400.0L);
  const long double omb = 2.0L * e2 / (1.0L + e2);
  ASSERT_GT(omb, 0.0L);
  EXPECT_EQ(v.one_minus_beta(), static_cast<double>(omb));
  EXPECT_FALSE(std::signbit(v.one_minus_beta()));
  EXPECT_EQ(v.direction(), glm::dvec3(0.0, 0.0, -1.0));
  // And from gamma / proper velocity at the same rapidity.
  expect_rel(Velocity::from_gamma(double(std::cosh(700.0L)), kX).rapidity(), 700.0L, 1e-15, "eta from gamma");
  expect_rel(Velocity::from_proper_velocity(double(std::sinh(700.0L)), kX).rapidity(), 700.0L, 1e-15,
             "eta from u");
}

TEST(VelocityFactories, InvalidSpeedsThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double b : {1.0, 1.0000001, 2.0, -0.1, -1.0, nan, inf, -inf})
    EXPECT_THROW(Velocity::from_beta(b, kX), VelocityError) << "beta " << b;
  for (double g : {0.999999, 0.0, -2.0, nan, inf})
    EXPECT_THROW(Velocity::from_gamma(g, kX), VelocityError) << "gamma " << g;
  for (double e : {-1e-300, -1.0, nan, inf})
    EXPECT_THROW(Velocity::from_rapidity(e, kX), VelocityError) << "eta " << e;
  for (double u : {-1.0, nan, inf})
    EXPECT_THROW(Velocity::from_proper_velocity(u, kX), VelocityError) << "u " << u;
  EXPECT_THROW(Velocity::from_proper_velocity_vector(glm::dvec3(0.1, nan, 0.0)), VelocityError);
  EXPECT_THROW(Velocity::from_proper_velocity_vector(glm::dvec3(inf, 0.0, 0.0)), VelocityError);
  // VelocityError is an invalid_argument, so callers can catch either.
  EXPECT_THROW(Velocity::from_beta(1.0, kX), std::invalid_argument);
}

TEST(VelocityFactories, InvalidDirectionsThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const glm::dvec3 bad[] = {glm::dvec3(0.0), glm::dvec3(nan, 0.0, 1.0), glm::dvec3(0.0, inf, 0.0),
                            glm::dvec3(nan)};
  for (const glm::dvec3& d : bad) {
    EXPECT_THROW(Velocity::from_beta(0.5, d), VelocityError);
    EXPECT_THROW(Velocity::from_gamma(2.0, d), VelocityError);
    EXPECT_THROW(Velocity::from_rapidity(1.0, d), VelocityError);
    EXPECT_THROW(Velocity::from_proper_velocity(1.0, d), VelocityError);
    EXPECT_THROW(relray::relativity::unit_direction(d, "test"), VelocityError);
  }
  // At rest the direction is irrelevant (documented): a zero vector is accepted, NaN is not.
  EXPECT_TRUE(Velocity::from_rapidity(0.0, glm::dvec3(0.0)).at_rest());
  EXPECT_THROW(Velocity::from_rapidity(0.0, glm::dvec3(nan)), VelocityError);
}

} // namespace
