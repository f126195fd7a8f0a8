// Pure Lorentz boosts between S and S' (docs/physics.md sections 1 and 5, signature -+++).
// Oracles: textbook boost components, invariance of the Minkowski product, inversion,
// the observer at rest in its own frame, and additivity of collinear rapidities.
#include "relray/relativity/lorentz.h"

#include <cmath>
#include <limits>
#include <random>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace {

using relray::relativity::boost_to_observer;
using relray::relativity::boost_to_world;
using relray::relativity::four_velocity;
using relray::relativity::FourVector;
using relray::relativity::minkowski_dot;
using relray::relativity::Velocity;

constexpr double kEps = std::numeric_limits<double>::epsilon();

FourVector random_event(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  return FourVector{u(rng), glm::dvec3(u(rng), u(rng), u(rng))};
}

glm::dvec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const glm::dvec3 v(g(rng), g(rng), g(rng));
    if (glm::length(v) > 1e-3) return glm::normalize(v);
  }
}

// Scale of rounding in a boosted component: cosh(eta) times the input's magnitude.
double mag(const FourVector& a) { return std::abs(a.t) + glm::length(a.x); }

TEST(LorentzBoost, MinkowskiProductSignature) {
  EXPECT_EQ(minkowski_dot(FourVector{1.0, glm::dvec3(0.0)}, FourVector{1.0, glm::dvec3(0.0)}), -1.0);
  EXPECT_EQ(minkowski_dot(FourVector{0.0, glm::dvec3(0, 2, 0)}, FourVector{5.0, glm::dvec3(1, 3, 7)}), 6.0);
  EXPECT_EQ(minkowski_dot(FourVector{2.0, glm::dvec3(1, 1, 1)}, FourVector{3.0, glm::dvec3(1, 2, 3)}), 0.0);
}

// Textbook form at beta = 0.6 along x (gamma = 1.25): t' = gamma (t - beta x),
// x' = gamma (x - beta t), y' = y, z' = z.
TEST(LorentzBoost, MatchesTextbookComponents) {
  const Velocity v = Velocity::from_beta(0.6, glm::dvec3(1, 0, 0));
  const FourVector e{2.0, glm::dvec3(3.0, -1.0, 4.0)};
  const FourVector p = boost_to_observer(v, e);
  EXPECT_NEAR(p.t, 1.25 * (2.0 - 0.6 * 3.0), 8 * kEps);
  EXPECT_NEAR(p.x.x, 1.25 * (3.0 - 0.6 * 2.0), 8 * kEps);
  EXPECT_EQ(p.x.y, -1.0);
  EXPECT_EQ(p.x.z, 4.0);
  // General direction: only the component along n mixes with t.
  std::mt19937_64 rng(7);
  for (int i = 0; i < 50; ++i) {
    const glm::dvec3 n = random_unit(rng);
    const long double b = 0.8L, g = 1.0L / std::sqrt(1.0L - b * b);
    const Velocity w = Velocity::from_beta(double(b), n);
    const FourVector a = random_event(rng);
    const FourVector q = boost_to_observer(w, a);
    const long double par = (long double)n.x * a.x.x + (long double)n.y * a.x.y + (long double)n.z * a.x.z;
    const long double tp = g * (a.t - b * par);
    const long double parp = g * (par - b * a.t);
    EXPECT_NEAR(q.t, double(tp), 32 * kEps * mag(a));
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(q.x[k], double(a.x[k] + (parp - par) * n[k]), 32 * kEps * mag(a)) << k;
  }
}

TEST(LorentzBoost, PreservesMinkowskiProduct) {
  std::mt19937_64 rng(11);
  for (double eta : {1e-8, 0.1, 1.0, 3.0, 8.0}) {
    for (int i = 0; i < 100; ++i) {
      const Velocity v = Velocity::from_rapidity(eta, random_unit(rng));
      const FourVector a = random_event(rng), b = random_event(rng);
      const double before = minkowski_dot(a, b);
      const double after = minkowski_dot(boost_to_observer(v, a), boost_to_observer(v, b));
      const double after_w = minkowski_dot(boost_to_world(v, a), boost_to_world(v, b));
      // Components grow like cosh(eta) before cancelling in the product.
      const double tol = 64 * kEps * std::cosh(eta) * std::cosh(eta) * mag(a) * mag(b);
      EXPECT_NEAR(after, before, tol) << "eta " << eta;
      EXPECT_NEAR(after_w, before, tol) << "eta " << eta;
    }
  }
}

TEST(LorentzBoost, BoostToWorldInvertsBoostToObserver) {
  std::mt19937_64 rng(13);
  for (double eta : {1e-8, 0.5, 2.0, 10.0, 30.0}) {
    for (int i = 0; i < 100; ++i) {
      const Velocity v = Velocity::from_rapidity(eta, random_unit(rng));
      const FourVector a = random_event(rng);
      const FourVector r1 = boost_to_world(v, boost_to_observer(v, a));
      const FourVector r2 = boost_to_observer(v, boost_to_world(v, a));
      const double tol = 16 * kEps * std::cosh(eta) * std::cosh(eta) * mag(a);
      for (const FourVector& r : {r1, r2}) {
        EXPECT_NEAR(r.t, a.t, tol);
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(r.x[k], a.x[k], tol);
      }
    }
  }
}

// The observer's four-velocity (cosh eta, sinh eta n) is (1, 0, 0, 0) in its own frame
// and has u.u = -1. cosh^2 - sinh^2 = 1 cancels, so the achievable absolute accuracy is
// ~eps cosh^2(eta) (the rounding of each squared term).
TEST(LorentzBoost, ObserverFourVelocityIsAtRestInItsOwnFrame) {
  std::mt19937_64 rng(17);
  for (double eta : {0.0, 1e-8, 0.3, 1.0, 4.0, 12.0}) {
    const Velocity v = Velocity::from_rapidity(eta, random_unit(rng));
    const FourVector u = four_velocity(v);
    const double tol = 8 * kEps * std::cosh(eta) * std::cosh(eta);
    EXPECT_NEAR(u.t, std::cosh(eta), 4 * kEps * std::cosh(eta));
    EXPECT_NEAR(glm::length(u.x), std::sinh(eta), 4 * kEps * std::cosh(eta));
    EXPECT_NEAR(minkowski_dot(u, u), -1.0, tol);
    const FourVector r = boost_to_observer(v, u);
    EXPECT_NEAR(r.t, 1.0, tol) << eta;
    EXPECT_NEAR(glm::length(r.x), 0.0, tol) << eta;
    // And the world origin's worldline (rest in S) moves with -v in S'.
    const FourVector s = boost_to_observer(v, FourVector{1.0, glm::dvec3(0.0)});
    EXPECT_NEAR(s.t, std::cosh(eta), 4 * kEps * std::cosh(eta));
    EXPECT_NEAR(glm::dot(s.x, v.direction()), -std::sinh(eta), 4 * kEps * std::cosh(eta));
  }
}

// Collinear boosts compose by adding rapidities; equivalently beta = (b1 + b2)/(1 + b1 b2).
TEST(LorentzBoost, CollinearBoostsAddRapidities) {
  std::mt19937_64 rng(19);
  const double pairs[][2] = {{0.1, 0.2}, {1.0, 1.5}, {3.0, 0.25}, {5.0, 5.0}};
  for (const auto& pr : pairs) {
    const glm::dvec3 n = random_unit(rng);
    const Velocity v1 = Velocity::from_rapidity(pr[0], n), v2 = Velocity::from_rapidity(pr[1], n);
    const Velocity v12 = Velocity::from_rapidity(pr[0] + pr[1], n);
    // Velocity addition, long double textbook form.
    const long double b1 = std::tanh((long double)pr[0]), b2 = std::tanh((long double)pr[1]);
    EXPECT_NEAR(v12.beta(), double((b1 + b2) / (1.0L + b1 * b2)), 4 * kEps);
    const double tol_scale = 32 * kEps * std::cosh(pr[0] + pr[1]) * std::cosh(pr[0] + pr[1]);
    for (int i = 0; i < 50; ++i) {
      const FourVector a = random_event(rng);
      const FourVector two = boost_to_observer(v2, boost_to_observer(v1, a));
      const FourVector one = boost_to_observer(v12, a);
      EXPECT_NEAR(two.t, one.t, tol_scale * mag(a));
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(two.x[k], one.x[k], tol_scale * mag(a));
    }
    // Opposite collinear boost undoes it.
    const Velocity back = Velocity::from_rapidity(pr[0], -n);
    const FourVector a = random_event(rng);
    const FourVector r = boost_to_observer(back, boost_to_observer(v1, a));
    EXPECT_NEAR(r.t, a.t, tol_scale * mag(a));
  }
}

TEST(LorentzBoost, AtRestIsIdentityAndLargeRapidityIsFinite) {
  const FourVector a{1.5, glm::dvec3(-2, 3, 0.25)};
  const FourVector r = boost_to_observer(Velocity(), a);
  EXPECT_EQ(r.t, a.t);
  EXPECT_EQ(r.x, a.x);
  // eta = 700 along an axis: t' = cosh t - sinh x stays finite. A photon met head-on
  // (propagating along -n) is blueshifted: the exact result is e^{eta} (t, x), eq. 1.
  const Velocity v = Velocity::from_rapidity(700.0, glm::dvec3(0, 0, 1));
  const FourVector p = boost_to_observer(v, FourVector{1.0, glm::dvec3(0, 0, -1)});
  EXPECT_TRUE(std::isfinite(p.t));
  EXPECT_NEAR(p.t / double(std::exp(700.0L)), 1.0, 1e-14);
  EXPECT_NEAR(p.x.z / double(std::exp(700.0L)), -1.0, 1e-14);
}

} // namespace
