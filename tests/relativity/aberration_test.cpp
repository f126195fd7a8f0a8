// Aberration of viewing directions (docs/physics.md section 2) against the analytic oracles
// of section 6: oracle 1 (round trip is the identity), oracle 2 (collinear composition),
// closed forms for the direction seen across the motion, and finiteness up to eta = 700.
#include "relray/relativity/aberration.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace {

using relray::relativity::observer_to_world;
using relray::relativity::Velocity;
using relray::relativity::world_to_observer;

constexpr double kEps = std::numeric_limits<double>::epsilon();
const double kEtas[] = {1e-8, 0.1, 1.0, 5.0, 19.0, 50.0, 300.0, 700.0};

glm::dvec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const glm::dvec3 v(g(rng), g(rng), g(rng));
    if (glm::length(v) > 1e-3) return glm::normalize(v);
  }
}

double max_abs_diff(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 d = glm::abs(a - b);
  return std::max({d.x, d.y, d.z});
}

// Axis-aligned motion directions with the directions exactly along, against and across.
struct AxisCase {
  glm::dvec3 n;
  std::vector<glm::dvec3> dirs;
};
std::vector<AxisCase> axis_cases() {
  const glm::dvec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  return {{X, {X, -X, Y, -Y, Z, -Z}}, {-Y, {-Y, Y, X, Z, -X, -Z}}, {Z, {Z, -Z, X, -X, Y, -Y}}};
}

// Oracle 1 with the motion along a coordinate axis. Then every component of the world
// direction that carries information (the perpendicular part, ~1/cosh(eta)) is stored
// with full relative precision, so the identity holds to 1e-12 for any eta up to 700.
TEST(AberrationRoundTrip, AlongAgainstAcrossAxisMotionUpTo700) {
  for (double eta : kEtas) {
    for (const AxisCase& c : axis_cases()) {
      const Velocity v = Velocity::from_rapidity(eta, c.n);
      for (const glm::dvec3& d : c.dirs) {
        const auto w = observer_to_world(v, d);
        const auto back = world_to_observer(v, w.direction);
        EXPECT_LE(max_abs_diff(back.direction, d), 1e-12) << "eta " << eta << " d " << d.x << d.y << d.z;
        EXPECT_NEAR(back.doppler / w.doppler, 1.0, 1e-12) << "eta " << eta;
        const auto o = world_to_observer(v, d);
        const auto back2 = observer_to_world(v, o.direction);
        EXPECT_LE(max_abs_diff(back2.direction, d), 1e-12) << "eta " << eta;
        EXPECT_NEAR(back2.doppler / o.doppler, 1.0, 1e-12) << "eta " << eta;
      }
    }
  }
}

// Along the motion nothing changes; against it nothing changes either (the two fixed
// points of aberration).
TEST(AberrationRoundTrip, AlongAndAgainstAreFixedPoints) {
  for (double eta : kEtas)
    for (const AxisCase& c : axis_cases()) {
      const Velocity v = Velocity::from_rapidity(eta, c.n);
      EXPECT_LE(max_abs_diff(observer_to_world(v, c.n).direction, c.n), 1e-15) << eta;
      EXPECT_LE(max_abs_diff(observer_to_world(v, -c.n).direction, -c.n), 1e-15) << eta;
      EXPECT_LE(max_abs_diff(world_to_observer(v, c.n).direction, c.n), 1e-15) << eta;
      EXPECT_LE(max_abs_diff(world_to_observer(v, -c.n).direction, -c.n), 1e-15) << eta;
    }
}

// Closed form for an observer looking exactly across the motion (alpha' = 90 deg):
// tan(alpha/2) = e^eta, so cos(alpha) = -beta and sin(alpha) = 1/gamma: the world
// direction is d'/gamma - beta n, and D = gamma (1 - beta * 0) = gamma. Long double
// reference; relative accuracy on the small perpendicular part too (it is ~2e-304 at 700).
TEST(AberrationRoundTrip, AcrossTheMotionMatchesClosedForm) {
  const glm::dvec3 n(0, 0, 1), d(1, 0, 0);
  for (double eta : kEtas) {
    const Velocity v = Velocity::from_rapidity(eta, n);
    const auto w = observer_to_world(v, d);
    const long double el = eta;
    EXPECT_NEAR(w.direction.x / double(1.0L / std::cosh(el)), 1.0, 1e-14) << eta;
    EXPECT_NEAR(w.direction.z, double(-std::tanh(el)), 1e-15) << eta;
    EXPECT_EQ(w.direction.y, 0.0);
    EXPECT_NEAR(w.doppler / double(std::cosh(el)), 1.0, 1e-14) << eta;
    // Forward: a world direction across the motion is seen tilted forward, cos = beta.
    const auto o = world_to_observer(v, d);
    EXPECT_NEAR(o.direction.x / double(1.0L / std::cosh(el)), 1.0, 1e-14) << eta;
    EXPECT_NEAR(o.direction.z, double(std::tanh(el)), 1e-15) << eta;
    EXPECT_NEAR(o.doppler * double(std::cosh(el)), 1.0, 1e-14) << eta;
  }
}

// Oracle 1 for random directions and a generic (non-axis) motion direction. Here double
// itself limits what is achievable: for eta >> 1 almost all observer directions map to
// world directions within beta_w ~ 2 e^-eta cot(alpha'/2) of -n, and the world direction
// is stored with absolute rounding ~eps per component because -n has no zero
// components. Propagating that through the exact inverse map (d alpha' = sin(alpha')
// d beta_w / beta_w, and the same for the azimuth) gives a round-trip error of about
// eps e^eta sin^2(alpha'/2) <= eps e^eta. We allow 1e-12 + 8 eps e^eta: that is 1e-12
// for eta <~ 8 and grows to ~2e-3 at eta = 30; at eta ~ 36, e^-eta ~ eps and distinct
// observer directions collapse onto the same world double, so no round trip can work
// there with a generic n (axis-aligned motion, tested above, does not have this limit).
TEST(AberrationRoundTrip, RandomDirectionsGenericMotionDirection) {
  std::mt19937_64 rng(23);
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
  for (double eta : {1e-8, 0.1, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 30.0}) {
    const Velocity v = Velocity::from_rapidity(eta, n);
    const double tol = 1e-12 + 8 * kEps * std::exp(eta);
    double worst = 0.0;
    for (int i = 0; i < 2000; ++i) {
      const glm::dvec3 d = random_unit(rng);
      const auto w = observer_to_world(v, d);
      const auto back = world_to_observer(v, w.direction);
      worst = std::max(worst, max_abs_diff(back.direction, d));
      const auto o = world_to_observer(v, d);
      worst = std::max(worst, max_abs_diff(observer_to_world(v, o.direction).direction, d));
    }
    EXPECT_LE(worst, tol) << "eta " << eta;
    if (eta <= 3.0) {
      EXPECT_LE(worst, 1e-12) << "eta " << eta;
    }
  }
}

// Oracle 2: S'' moves with eta2 relative to S', S' with eta1 relative to S, along the
// same n, so S'' moves with eta1 + eta2 relative to S. Inverse-aberrating a ray of S''
// into S' and then into S equals one inverse aberration by eta1 + eta2, and the Doppler
// factors multiply (lambda'' = D2 lambda', lambda' = D1 lambda).
TEST(AberrationComposition, CollinearRapiditiesAdd) {
  std::mt19937_64 rng(29);
  const double pairs[][2] = {{0.3, 0.7}, {1.0, 2.0}, {0.05, 4.0}, {5.0, 10.0}, {19.0, 31.0}, {100.0, 250.0}};
  for (const glm::dvec3& n : {glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1)}) {
    for (const auto& p : pairs) {
      const Velocity v1 = Velocity::from_rapidity(p[0], n), v2 = Velocity::from_rapidity(p[1], n);
      const Velocity v12 = Velocity::from_rapidity(p[0] + p[1], n);
      for (int i = 0; i < 500; ++i) {
        const glm::dvec3 d = random_unit(rng);
        const auto a2 = observer_to_world(v2, d);
        const auto a1 = observer_to_world(v1, a2.direction);
        const auto a12 = observer_to_world(v12, d);
        EXPECT_LE(max_abs_diff(a1.direction, a12.direction), 1e-12) << p[0] << "+" << p[1];
        EXPECT_NEAR(a1.doppler * a2.doppler / a12.doppler, 1.0, 1e-12) << p[0] << "+" << p[1];
        // Forward direction composes the same way.
        const auto f1 = world_to_observer(v1, d);
        const auto f2 = world_to_observer(v2, f1.direction);
        const auto f12 = world_to_observer(v12, d);
        EXPECT_LE(max_abs_diff(f2.direction, f12.direction), 1e-12) << p[0] << "+" << p[1];
        EXPECT_NEAR(f1.doppler * f2.doppler / f12.doppler, 1.0, 1e-12);
      }
    }
  }
}

// Oracle 2 with opposite collinear boosts (eta along n, then eta along -n): identity.
// Generic n, small eta, so the 1e-12 bound of the round-trip analysis applies.
TEST(AberrationComposition, OppositeBoostsCancel) {
  std::mt19937_64 rng(31);
  const glm::dvec3 n = glm::normalize(glm::dvec3(-0.2, 0.9, 0.4));
  for (double eta : {0.01, 0.5, 2.0}) {
    const Velocity f = Velocity::from_rapidity(eta, n), b = Velocity::from_rapidity(eta, -n);
    for (int i = 0; i < 500; ++i) {
      const glm::dvec3 d = random_unit(rng);
      const auto a = observer_to_world(f, d);
      const auto r = observer_to_world(b, a.direction);
      EXPECT_LE(max_abs_diff(r.direction, d), 1e-12);
      EXPECT_NEAR(a.doppler * r.doppler, 1.0, 1e-12);
    }
  }
}

// Stability: for every unit direction (random, exact +-n, and within 1e-10..1e-300 of n)
// and eta up to 700 the outputs are finite, unit, and D lies in [e^-eta, e^eta].
TEST(AberrationStability, FiniteUnitOutputsUpTo700) {
  std::mt19937_64 rng(37);
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.6, 0.0, -0.8) + glm::dvec3(0.0, 0.1, 0.0));
  for (double eta : {19.0, 50.0, 100.0, 300.0, 500.0, 650.0, 700.0}) {
    const Velocity v = Velocity::from_rapidity(eta, n);
    std::vector<glm::dvec3> dirs = {n, -n};
    for (int i = 0; i < 3000; ++i)
      dirs.push_back(random_unit(rng));
    for (double e : {1e-10, 1e-100, 1e-200, 1e-300}) {
      const glm::dvec3 p = glm::normalize(glm::cross(n, glm::dvec3(1, 0, 0)));
      dirs.push_back(glm::normalize(n + e * p));
      dirs.push_back(glm::normalize(-n + e * p));
    }
    const double lo = std::exp(-eta) * (1 - 1e-14), hi = std::exp(eta) * (1 + 1e-14);
    for (const glm::dvec3& d : dirs) {
      for (const auto& r : {observer_to_world(v, d), world_to_observer(v, d)}) {
        ASSERT_TRUE(std::isfinite(r.direction.x) && std::isfinite(r.direction.y) &&
                    std::isfinite(r.direction.z))
            << "eta " << eta;
        ASSERT_TRUE(std::isfinite(r.doppler)) << "eta " << eta;
        EXPECT_NEAR(glm::length(r.direction), 1.0, 4 * kEps);
        EXPECT_GE(r.doppler, lo);
        EXPECT_LE(r.doppler, hi);
      }
    }
  }
}

// Directions a tiny angle theta away from the motion at huge eta: the cancellation-free
// form must reproduce D = e^-eta + sinh(eta) (1 - cos theta) and the world direction
// d = [sin(theta) e_perp + (e^-eta - cosh(eta) (1 - cos theta)) n] / D, evaluated in long
// double (whose exponent range holds e^-1400 and theta^2 = 1e-600). Axis-aligned n makes
// the input direction exactly (theta, 0, 1).
TEST(AberrationStability, TinyAnglesFromTheMotionAtHugeRapidity) {
  const glm::dvec3 n(0, 0, 1);
  for (double eta : {30.0, 300.0, 700.0}) {
    const Velocity v = Velocity::from_rapidity(eta, n);
    for (double th : {1e-5, 1e-10, 1e-100, 1e-150, 1e-152, 1e-200, 1e-300}) {
      const glm::dvec3 d(th, 0.0, 1.0); // already unit in double for th < 1e-8; normalised below
      const long double t = std::atan2((long double)d.x, (long double)d.z);
      const long double omm = 2.0L * std::sin(t / 2) * std::sin(t / 2);
      const long double el = eta;
      const long double D = std::exp(-el) + std::sinh(el) * omm;
      const long double dx = std::sin(t) / D, dz = (std::exp(-el) - std::cosh(el) * omm) / D;
      const long double len = std::sqrt(dx * dx + dz * dz);
      const auto w = observer_to_world(v, glm::normalize(d));
      EXPECT_NEAR(w.doppler / double(D), 1.0, 1e-13) << eta << " " << th;
      EXPECT_NEAR(w.direction.x / double(dx / len), 1.0, 1e-12) << eta << " " << th;
      EXPECT_NEAR(w.direction.z, double(dz / len), 1e-14) << eta << " " << th;
    }
  }
}

TEST(AberrationStability, AtRestIsIdentity) {
  const glm::dvec3 d = glm::normalize(glm::dvec3(1, 2, 3));
  const auto w = observer_to_world(Velocity(), d);
  EXPECT_EQ(w.direction, d);
  EXPECT_EQ(w.doppler, 1.0);
  const auto o = world_to_observer(Velocity::from_beta(0.0, glm::dvec3(1, 0, 0)), d);
  EXPECT_EQ(o.direction, d);
  EXPECT_EQ(o.doppler, 1.0);
}

} // namespace

namespace {

// The batch form (the render loop's) gives to_world's numbers bit for bit, in the fast
// lanes and where a lane falls back to the scaled kernel: n itself (d - n = 0), and at
// eta 700 the directions with D >= 1e150 (against the motion, -n among them). A direction
// one ulp from n stays fast. (tests/camera/observer_batch_test.cpp adds a lane within
// 1e-140 of an axis-aligned n.)
TEST(AberrationBatch, EqualsOneDirectionAtATime) {
  std::mt19937_64 rng(7);
  for (const double eta : kEtas)
    for (const bool slow_lane : {false, true}) {
      const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, -0.2, 1.0));
      const relray::relativity::Aberration ab(Velocity::from_rapidity(eta, n));
      std::vector<glm::dvec3> d;
      for (int i = 0; i < 257; ++i)
        d.push_back(random_unit(rng));
      d.push_back(-n);
      if (slow_lane) {
        d.push_back(n);
        d.push_back(glm::dvec3(std::nextafter(n.x, 2.0), n.y, n.z));
      }
      std::vector<glm::dvec3> dir(d.size());
      std::vector<double> D(d.size());
      ab.to_world(d, dir, D);
      for (size_t i = 0; i < d.size(); ++i) {
        const relray::relativity::AberratedDirection one = ab.to_world(d[i]);
        EXPECT_EQ(std::memcmp(&one.direction, &dir[i], sizeof dir[i]), 0) << "eta " << eta << " lane " << i;
        EXPECT_EQ(std::memcmp(&one.doppler, &D[i], sizeof D[i]), 0) << "eta " << eta << " lane " << i;
      }
    }
}

} // namespace
