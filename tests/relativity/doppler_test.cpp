// The Doppler factor D (docs/physics.md section 2, eq. 1-4) against oracle 3 (both forms agree
// and match the textbook formula), oracle 4 (integral of D^-2 over the observer's sphere
// is 4 pi, eq. 4) and the half-angle aberration identity.
#include "relray/relativity/aberration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace {

using relray::relativity::doppler_from_observer;
using relray::relativity::doppler_from_world;
using relray::relativity::observer_to_world;
using relray::relativity::Velocity;
using relray::relativity::world_to_observer;

constexpr double kEps = std::numeric_limits<double>::epsilon();

glm::dvec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const glm::dvec3 v(g(rng), g(rng), g(rng));
    if (glm::length(v) > 1e-3) return glm::normalize(v);
  }
}

long double dotl(const glm::dvec3& a, const glm::dvec3& b) {
  return (long double)a.x * b.x + (long double)a.y * b.y + (long double)a.z * b.z;
}

// Oracle 3. Textbook forms in long double: D = gamma (1 - beta mu') from the observer
// direction, D = 1 / (gamma (1 + beta mu)) from the world direction. The inputs are unit
// only to ~eps, i.e. mu carries an uncertainty of ~eps, and dD/dmu = gamma beta, so the
// honest relative tolerance is 1e-14 + 4 eps gamma beta / D (tiny unless D << 1).
TEST(DopplerFactor, BothFormsAgreeWithTextbook) {
  std::mt19937_64 rng(41);
  for (double eta : {1e-8, 0.1, 0.5, 1.0, 2.0, 5.0}) {
    const glm::dvec3 n = random_unit(rng);
    const Velocity v = Velocity::from_rapidity(eta, n);
    const long double el = eta, g = std::cosh(el), b = std::tanh(el);
    for (int i = 0; i < 2000; ++i) {
      const glm::dvec3 dp = random_unit(rng);
      const long double D_text = g * (1.0L - b * dotl(dp, n));
      const double tol = 1e-14 + 4 * kEps * double(g * b / D_text);
      const auto w = observer_to_world(v, dp);
      EXPECT_NEAR(w.doppler / double(D_text), 1.0, tol) << eta;
      EXPECT_NEAR(doppler_from_observer(v, dp) / double(D_text), 1.0, tol) << eta;
      // Second form from the aberrated world direction, both by the code and textbook.
      // Looking backward (D >> 1) the world direction is near -n and 1 + beta mu ~
      // 1/(gamma D) cancels: the ~eps rounding of mu then costs eps gamma beta D.
      const double tol_w = 2 * tol + 4 * kEps * double(g * b) * double(D_text);
      const long double D_world_text = 1.0L / (g * (1.0L + b * dotl(w.direction, n)));
      EXPECT_NEAR(doppler_from_world(v, w.direction) / double(D_text), 1.0, tol_w) << eta;
      EXPECT_NEAR(double(D_world_text / D_text), 1.0, tol_w) << eta;
      // world_to_observer's D is the same number for the same ray.
      EXPECT_NEAR(world_to_observer(v, w.direction).doppler / double(D_text), 1.0, 2 * tol) << eta;
    }
  }
}

// Oracle 3 at large eta, where the textbook form in double would give 0 (beta == 1):
// compare the two code forms with each other and with the rapidity form
// D = e^-eta + sinh(eta) (1 - mu') in long double, for an axis-aligned n (exact mu').
TEST(DopplerFactor, FormsAgreeAtLargeRapidity) {
  std::mt19937_64 rng(43);
  const glm::dvec3 n(0, 1, 0);
  for (double eta : {19.0, 50.0, 300.0, 700.0}) {
    const Velocity v = Velocity::from_rapidity(eta, n);
    const long double el = eta;
    for (int i = 0; i < 1000; ++i) {
      const glm::dvec3 dp = random_unit(rng);
      // 1 - mu' from the perpendicular part: 1 - mu' = s^2 / (1 + mu'), s = |d' x n|.
      const long double mu = dp.y, s2 = (long double)dp.x * dp.x + (long double)dp.z * dp.z;
      const long double omm = mu > 0 ? s2 / (1.0L + mu) : 1.0L - mu;
      const long double D = std::exp(-el) + std::sinh(el) * omm;
      const double tol = 1e-13 + 4 * kEps * double(std::sinh(el) / D);
      const auto w = observer_to_world(v, dp);
      EXPECT_NEAR(w.doppler / double(D), 1.0, tol) << eta;
      EXPECT_NEAR(doppler_from_observer(v, dp) / double(D), 1.0, tol) << eta;
      // From the world direction only while eps^2 (rounding of its parallel component,
      // which is ~ -1) stays negligible against |d + n|^2 ~ e^-2 eta.
      if (eta <= 20.0) {
        EXPECT_NEAR(doppler_from_world(v, w.direction) / double(D), 1.0, 1e-12) << eta;
      }
    }
  }
}

// Stability: along the motion D = e^-eta (maximal blueshift), against it D = e^eta, in
// both frames' forms, to relative 1e-14 up to eta = 700 (exp(700) ~ 1e304 is finite).
TEST(DopplerFactor, AlongAndAgainstAreExponentials) {
  const glm::dvec3 ns[] = {glm::dvec3(0, 0, 1), glm::normalize(glm::dvec3(1, -2, 3))};
  for (const glm::dvec3& n : ns) {
    for (double eta : {1e-8, 0.1, 1.0, 5.0, 19.0, 50.0, 300.0, 700.0}) {
      const Velocity v = Velocity::from_rapidity(eta, n);
      const double along = double(std::exp(-(long double)eta)), against = double(std::exp((long double)eta));
      EXPECT_NEAR(observer_to_world(v, n).doppler / along, 1.0, 1e-14) << eta;
      EXPECT_NEAR(doppler_from_observer(v, n) / along, 1.0, 1e-14) << eta;
      EXPECT_NEAR(doppler_from_world(v, n) / along, 1.0, 1e-14) << eta;
      EXPECT_NEAR(world_to_observer(v, n).doppler / along, 1.0, 1e-14) << eta;
      EXPECT_NEAR(observer_to_world(v, -n).doppler / against, 1.0, 1e-14) << eta;
      EXPECT_NEAR(doppler_from_observer(v, -n) / against, 1.0, 1e-14) << eta;
      EXPECT_NEAR(doppler_from_world(v, -n) / against, 1.0, 1e-14) << eta;
      EXPECT_NEAR(world_to_observer(v, -n).doppler / against, 1.0, 1e-14) << eta;
    }
  }
}

// docs/physics.md section 6, oracle 12: beta = 0.99 looking backward, D = sqrt((1 + b)/(1 - b)) ~ 14.1,
// about 7 times the non-relativistic 1 + beta.
TEST(DopplerFactor, BackwardAtBeta099IsSevenTimesNonRelativistic) {
  const glm::dvec3 n(1, 0, 0);
  const Velocity v = Velocity::from_beta(0.99, n);
  const double D = doppler_from_observer(v, -n);
  EXPECT_NEAR(D, std::sqrt(1.99 / 0.01), 1e-12);
  EXPECT_NEAR(D / 1.99, 7.09, 0.01);
  // Oracle 11 geometry: head-on at beta = 0.9 gives D = sqrt(0.1 / 1.9).
  EXPECT_NEAR(doppler_from_observer(Velocity::from_beta(0.9, n), n), std::sqrt(0.1 / 1.9), 1e-15);
}

// Gauss-Legendre nodes and weights on [-1, 1] by Newton iteration in long double.
void gauss_legendre(int N, std::vector<long double>& x, std::vector<long double>& w) {
  x.resize(size_t(N));
  w.resize(size_t(N));
  const long double pi = std::numbers::pi_v<long double>;
  for (int i = 0; i < N; ++i) {
    long double z = std::cos(pi * (i + 0.75L) / (N + 0.5L)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      long double p0 = 1, p1 = z;
      for (int k = 2; k <= N; ++k) {
        const long double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = N * (z * p1 - p0) / (z * z - 1);
      const long double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-19L) break;
    }
    x[size_t(i)] = z;
    w[size_t(i)] = 2 / ((1 - z * z) * dp * dp);
  }
}

// Oracle 4 (eq. 4, dOmega'/dOmega = D^2): integral over the observer sphere of D^-2 dOmega'
// is the world solid angle 4 pi. Quadrature in the test: Gauss-Legendre in mu' = cos of the
// polar angle about an axis, uniform in phi. With the polar axis along n the integrand
// 1/(gamma (1 - beta mu'))^2 has its nearest pole at mu' = 1/beta; 400 nodes converge to
// far below 1e-12 even for beta = 0.99. A tilted axis (beta = 0.5) checks the azimuthal
// dependence as well.
TEST(DopplerFactor, SolidAngleIntegralIsFourPi) {
  const long double pi = std::numbers::pi_v<long double>;
  std::vector<long double> mx, mw;
  gauss_legendre(400, mx, mw);
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.2, -0.7, 0.4));
  struct Case {
    double beta;
    double tilt;
    int nphi;
  };
  for (const Case& c :
       {Case{0.5, 0.0, 8}, Case{0.9, 0.0, 8}, Case{0.99, 0.0, 8}, Case{0.5, 0.6, 128}, Case{0.9, 0.3, 256}}) {
    const Velocity v = Velocity::from_beta(c.beta, n);
    // Orthonormal frame whose pole is n tilted by c.tilt.
    const glm::dvec3 p = glm::normalize(glm::cross(n, glm::dvec3(1, 0, 0)));
    const glm::dvec3 axis = std::cos(c.tilt) * n + std::sin(c.tilt) * p;
    const glm::dvec3 e1 = glm::normalize(glm::cross(axis, glm::dvec3(0, 0, 1)));
    const glm::dvec3 e2 = glm::cross(axis, e1);
    long double sum = 0, sum_world = 0;
    for (size_t i = 0; i < mx.size(); ++i) {
      const double mu = double(mx[i]), s = std::sqrt(1.0 - mu * mu);
      for (int j = 0; j < c.nphi; ++j) {
        const double phi = 2 * double(pi) * (j + 0.5) / c.nphi;
        const glm::dvec3 d = mu * axis + s * (std::cos(phi) * e1 + std::sin(phi) * e2);
        const double D = doppler_from_observer(v, d);
        sum += mw[i] / ((long double)D * D);
        // The inverse, integral of D^2 over the world sphere, with D from world directions.
        const double Dw = doppler_from_world(v, d);
        sum_world += mw[i] * (long double)Dw * Dw;
      }
    }
    sum *= 2 * pi / c.nphi;
    sum_world *= 2 * pi / c.nphi;
    EXPECT_NEAR(double(sum / (4 * pi)), 1.0, 1e-12) << "beta " << c.beta << " tilt " << c.tilt;
    EXPECT_NEAR(double(sum_world / (4 * pi)), 1.0, 1e-12) << "beta " << c.beta << " tilt " << c.tilt;
  }
}

// Half-angle form (docs/physics.md section 2): tan(alpha'/2) = e^-eta tan(alpha/2), alpha and
// alpha' the angles to the motion direction in S and S'. tan(x/2) = |d - n| / |d + n|
// (chord lengths), which is well conditioned near both ends. Axis-aligned n keeps the
// world perpendicular part exact; for eta <= 20 the rounding of the parallel component
// (|delta| ~ eps) is negligible against |d + n| ~ e^-eta (its square enters).
TEST(DopplerFactor, HalfAngleIdentity) {
  std::mt19937_64 rng(47);
  const glm::dvec3 n(-1, 0, 0);
  auto tan_half = [&](const glm::dvec3& d) {
    const glm::dvec3 a = d - n, b = d + n;
    return std::sqrt(dotl(a, a)) / std::sqrt(dotl(b, b));
  };
  for (double eta : {1e-8, 0.1, 1.0, 3.0, 10.0, 20.0}) {
    const Velocity v = Velocity::from_rapidity(eta, n);
    for (int i = 0; i < 2000; ++i) {
      const glm::dvec3 dp = random_unit(rng);
      if (std::abs(dotl(dp, n)) > 0.999) continue; // keep tan finite and non-zero
      const glm::dvec3 d = observer_to_world(v, dp).direction;
      const long double lhs = tan_half(dp), rhs = std::exp(-(long double)eta) * tan_half(d);
      EXPECT_NEAR(double(lhs / rhs), 1.0, 1e-12) << eta;
    }
  }
  // The crowding: across the motion in S (alpha = 90 deg) is seen at alpha' = 2 atan(e^-eta).
  const Velocity v = Velocity::from_rapidity(1.0, n);
  const glm::dvec3 dp = world_to_observer(v, glm::dvec3(0, 1, 0)).direction;
  EXPECT_NEAR(std::acos(-dp.x), 2 * std::atan(std::exp(-1.0)), 1e-14);
}

} // namespace
