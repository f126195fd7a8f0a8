// Worldline sampling against closed forms (docs/physics.md section 6, oracles 9 and 10) and
// against independent computations: hyperbolic motion up to rapidity 50, inertial motion,
// the Thomas-Wigner rotation against a product of boost matrices, and Thomas precession
// on circular orbits.
#include "relray/relativity/lorentz.h"
#include "relray/relativity/worldline.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <numbers>

namespace relray::relativity {
namespace {

constexpr double kPi = std::numbers::pi;

// Hyperbolic motion from rest at proper acceleration alpha along unit n, starting at x0:
// t = sinh(alpha tau) / alpha, x = x0 + n (cosh(alpha tau) - 1) / alpha, u = sinh(alpha tau) n.
// cosh - 1 is written 2 sinh^2(alpha tau / 2) so the oracle is accurate near tau = 0.
WorldlineRow hyperbolic_row(double alpha, const glm::dvec3& n, const glm::dvec3& x0, double tau) {
  const double e = alpha * tau;
  const double sh = std::sinh(0.5 * e);
  WorldlineRow r;
  r.tau = tau;
  r.event.t = std::sinh(e) / alpha;
  r.event.x = x0 + n * (2.0 * sh * sh / alpha);
  r.u = std::sinh(e) * n;
  return r;
}

double rel(double got, double want) {
  return want == 0.0 ? std::abs(got) : std::abs(got - want) / std::abs(want);
}

TEST(WorldlineHyperbolic, SamplesBetweenCoarseRowsMatchTheClosedFormUpToRapidity50) {
  const double alpha = 0.37;
  const glm::dvec3 n = glm::dvec3(1.0, -2.0, 2.0) / 3.0;
  const glm::dvec3 x0(4.0, 1.0, -3.0);
  // Rows every 1.25 of rapidity, 0 .. 50.
  std::vector<WorldlineRow> rows;
  for (int k = 0; k <= 40; ++k)
    rows.push_back(hyperbolic_row(alpha, n, x0, 1.25 * k / alpha));
  const Worldline w(rows);
  double max_eta = 0.0, max_event = 0.0;
  for (int k = 0; k < 40; ++k)
    for (double f : {0.013, 0.25, 0.5, 0.618, 0.97}) {
      const double tau = (1.25 * k + 1.25 * f) / alpha;
      const WorldlineSample s = w.sample(tau);
      const WorldlineRow o = hyperbolic_row(alpha, n, x0, tau);
      const double eta = alpha * tau;
      max_eta = std::max(max_eta, rel(s.velocity.rapidity(), eta));
      EXPECT_NEAR(glm::dot(s.velocity.direction(), n), 1.0, 1e-15);
      max_event = std::max(max_event, rel(s.event.t, o.event.t));
      // The displacement from x0 per component (x0 itself would hide errors near tau = 0).
      for (int i = 0; i < 3; ++i)
        max_event = std::max(max_event, rel(s.event.x[i] - x0[i], o.event.x[i] - x0[i]));
      // Collinear: Fermi-Walker transport turns nothing.
      EXPECT_EQ(s.orientation, glm::dquat(1.0, 0.0, 0.0, 0.0));
    }
  std::cout << "[ hyperbolic ] max relative error: rapidity " << max_eta << ", event " << max_event << "\n";
  EXPECT_LE(max_eta, 1e-12);
  EXPECT_LE(max_event, 1e-9);
}

TEST(WorldlineHyperbolic, ADecelerationThroughRestIsOneGeodesicStep) {
  // u from +3 x to -3 x with rapidity linear in tau: hyperbolic motion through rest at tau = 1,
  // alpha = asinh(3), t = sinh(alpha (tau - 1)) / alpha + t1, x = cosh(alpha (tau - 1)) / alpha + x1.
  const double alpha = std::asinh(3.0);
  auto row = [&](double tau) {
    WorldlineRow r;
    r.tau = tau;
    r.event.t = std::sinh(alpha * (tau - 1.0)) / alpha + 10.0;
    r.event.x = {-std::cosh(alpha * (tau - 1.0)) / alpha, 0.0, 0.0};
    r.u = {-std::sinh(alpha * (tau - 1.0)), 0.0, 0.0};
    return r;
  };
  const Worldline w({row(0.0), row(2.0)});
  for (double tau : {0.1, 0.7, 1.0, 1.3, 1.9}) {
    const WorldlineSample s = w.sample(tau);
    const WorldlineRow o = row(tau);
    EXPECT_NEAR(s.event.t, o.event.t, 1e-14 * 11.0) << tau;
    EXPECT_NEAR(s.event.x.x, o.event.x.x, 1e-14 * 4.0) << tau;
    EXPECT_NEAR(s.velocity.proper_velocity().x, o.u.x, 1e-14 * 4.0) << tau;
  }
}

TEST(WorldlineSample, RowsComeBackExactlyAndOutsideThrows) {
  const Worldline w({hyperbolic_row(1.0, {0, 0, 1}, {0, 0, 0}, 0.0),
                     hyperbolic_row(1.0, {0, 0, 1}, {0, 0, 0}, 2.0),
                     hyperbolic_row(1.0, {0, 0, 1}, {0, 0, 0}, 3.0)});
  for (const WorldlineRow& r : w.rows()) {
    const WorldlineSample s = w.sample(r.tau);
    EXPECT_EQ(s.event.t, r.event.t);
    EXPECT_EQ(s.event.x, r.event.x);
    EXPECT_EQ(s.velocity.rapidity(), Velocity::from_proper_velocity_vector(r.u).rapidity());
  }
  EXPECT_THROW(w.sample(-1e-12), std::out_of_range);
  EXPECT_THROW(w.sample(3.0000001), std::out_of_range);
  EXPECT_THROW(w.sample(std::nan("")), std::out_of_range);
}

TEST(WorldlineSample, InertialMotionIsExactlyLinear) {
  const glm::dvec3 u(0.3, -40.0, 2.0);
  const double g = std::sqrt(1.0 + glm::dot(u, u));
  auto row = [&](double tau) {
    WorldlineRow r;
    r.tau = tau;
    r.event = FourVector{g * tau, glm::dvec3(1, 2, 3) + u * tau};
    r.u = u;
    return r;
  };
  const Worldline w({row(0.0), row(0.5), row(4.0)});
  for (double tau : {0.1, 0.25, 1.0, 3.3}) {
    const WorldlineSample s = w.sample(tau);
    EXPECT_NEAR(s.event.t, g * tau, 1e-13 * g * 4);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(s.event.x[i], row(tau).event.x[i], 1e-13 * 200);
    EXPECT_NEAR(s.velocity.rapidity(), std::asinh(glm::length(u)), 1e-14);
  }
}

TEST(WorldlineSample, BadRowsAreErrorsNamingTheRow) {
  const WorldlineRow a = hyperbolic_row(1.0, {1, 0, 0}, {0, 0, 0}, 0.0);
  const WorldlineRow b = hyperbolic_row(1.0, {1, 0, 0}, {0, 0, 0}, 1.0);
  auto message = [](std::vector<WorldlineRow> rows) {
    try {
      Worldline w(std::move(rows));
    } catch (const WorldlineError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({a}), "a worldline needs at least two rows, got 1");
  EXPECT_EQ(message({b, a}).rfind("row 1: expected tau to increase strictly", 0), 0u) << message({b, a});
  WorldlineRow nan = b;
  nan.u.y = std::nan("");
  EXPECT_EQ(message({a, nan}), "row 1: expected finite tau, t, x and u");
  WorldlineRow fast = b;
  fast.u.x *= 2.0;
  EXPECT_EQ(message({a, fast}).rfind("row 1: expected the four-velocities to agree", 0), 0u)
      << message({a, fast});
  WorldlineRow q = b;
  q.orientation = glm::dquat(1, 0, 0, 0);
  EXPECT_EQ(message({a, q}), "row 1: expected an orientation on every row or on none");
}

// B(eta, n) as a map of four-vectors, the boost that takes rest to rapidity eta along n.
FourVector boost_from_rest(double eta, const glm::dvec3& n, const FourVector& v) {
  return boost_to_world(Velocity::from_rapidity(eta, n), v);
}

TEST(WorldlineWigner, RotationEqualsTheProductOfBoostMatrices) {
  // Independent: W = B(u3)^-1 B(eta1, n1) B(eta2, n2), applied to the spatial basis, with
  // the boosts of relativity/lorentz.h.
  const struct {
    double eta1;
    glm::dvec3 n1;
    double eta2;
    glm::dvec3 n2;
  } cases[] = {{0.5, {1, 0, 0}, 0.7, {0, 1, 0}},
               {1.5, {0, 0, 1}, 2.0, {0.6, 0.8, 0}},
               {3.0, {1, 1, 0}, 0.2, {-1, 0.3, 0.1}},
               {0.01, {0, 1, 0}, 0.02, {0, -1, 0.001}}};
  for (const auto& c : cases) {
    const glm::dvec3 n1 = glm::normalize(c.n1), n2 = glm::normalize(c.n2);
    const glm::dquat W = wigner_rotation(c.eta1, n1, c.eta2, n2);
    const FourVector rest{1.0, glm::dvec3(0.0)};
    const FourVector u3 = boost_from_rest(c.eta1, n1, boost_from_rest(c.eta2, n2, rest));
    const Velocity v3 = Velocity::from_proper_velocity_vector(u3.x);
    for (int i = 0; i < 3; ++i) {
      glm::dvec3 e(0.0);
      e[i] = 1.0;
      const FourVector m =
          boost_to_observer(v3, boost_from_rest(c.eta1, n1, boost_from_rest(c.eta2, n2, FourVector{0.0, e})));
      EXPECT_NEAR(m.t, 0.0, 1e-12);
      const glm::dvec3 r = W * e;
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(r[j], m.x[j], 1e-12) << "eta1 " << c.eta1 << " axis " << i;
    }
  }
}

// A circular orbit of radius R at speed beta in the xy plane, counter-clockwise, with
// `steps` rows per orbit.
std::vector<WorldlineRow> circle(double beta, double R, int steps) {
  const double gamma = 1.0 / std::sqrt((1.0 - beta) * (1.0 + beta));
  const double omega = beta / R; // coordinate angular frequency
  const double period = 2.0 * kPi / omega;
  std::vector<WorldlineRow> rows;
  for (int k = 0; k <= steps; ++k) {
    const double t = period * k / steps;
    const double phi = 2.0 * kPi * k / steps;
    WorldlineRow r;
    r.tau = t / gamma;
    r.event = FourVector{t, {R * std::cos(phi), R * std::sin(phi), 0.0}};
    r.u = gamma * beta * glm::dvec3(-std::sin(phi), std::cos(phi), 0.0);
    rows.push_back(r);
  }
  return rows;
}

// Angle by which q turns the x axis about z, in (-pi, pi].
double turn_about_z(const glm::dquat& q) {
  const glm::dvec3 x = q * glm::dvec3(1, 0, 0);
  return std::atan2(x.y, x.x);
}

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

TEST(WorldlineThomas, FermiWalkerTriadTurnsByMinus2PiGammaMinus1PerOrbit) {
  const int steps = 20000;
  for (double beta : {0.5, 0.8}) {
    const double gamma = 1.0 / std::sqrt((1.0 - beta) * (1.0 + beta));
    const Worldline w(circle(beta, 3.0, steps));
    const glm::dquat q = w.row_orientations().back();
    const double expected = wrap(-2.0 * kPi * (gamma - 1.0));
    const double err = std::abs(wrap(turn_about_z(q) - expected));
    std::cout << "[ thomas ] beta " << beta << ", " << steps << " steps per orbit: turned " << turn_about_z(q)
              << " rad, expected " << expected << ", error " << err << " rad\n";
    EXPECT_LE(err, 1e-6) << "beta " << beta;
    // The rotation stays about the orbit's normal.
    EXPECT_NEAR(glm::dot(q * glm::dvec3(0, 0, 1), glm::dvec3(0, 0, 1)), 1.0, 1e-12);
    // Half an orbit, sampled between rows: half the angle (the precession rate is uniform).
    const double half_tau = 0.5 * (w.tau_begin() + w.tau_end()) + 0.3 * (w.rows()[1].tau - w.rows()[0].tau);
    const double frac = (half_tau - w.tau_begin()) / (w.tau_end() - w.tau_begin());
    const double got_half = turn_about_z(w.sample(half_tau).orientation);
    EXPECT_LE(std::abs(wrap(got_half - frac * -2.0 * kPi * (gamma - 1.0))), 1e-6) << "beta " << beta;
  }
}

TEST(WorldlineThomas, TheErrorFallsAsTheSquareOfTheStep) {
  // The polygon of geodesic steps encloses less of the velocity hyperboloid than the circle
  // does; that shortfall, and so the angle's error, falls as 1/steps^2.
  const double beta = 0.8, gamma = 5.0 / 3.0;
  auto err = [&](int steps) {
    const Worldline w(circle(beta, 1.0, steps));
    return std::abs(wrap(turn_about_z(w.row_orientations().back()) + 2.0 * kPi * (gamma - 1.0)));
  };
  const double e1 = err(500), e2 = err(1000);
  EXPECT_GT(e1 / e2, 3.5);
  EXPECT_LT(e1 / e2, 4.5);
}

TEST(WorldlineOrientation, RowQuaternionsAreSlerped) {
  // Rows turning about z at a constant rate: between rows the angle is linear in tau.
  std::vector<WorldlineRow> rows;
  for (int k = 0; k <= 4; ++k) {
    WorldlineRow r;
    r.tau = k;
    r.event = FourVector{double(k), glm::dvec3(0.0)};
    const double a = 0.7 * k;
    r.orientation = glm::dquat(std::cos(0.5 * a), 0.0, 0.0, std::sin(0.5 * a));
    rows.push_back(r);
  }
  const Worldline w(rows);
  EXPECT_TRUE(w.orientation_from_rows());
  for (double tau : {0.0, 0.3, 1.5, 3.99, 4.0})
    EXPECT_NEAR(turn_about_z(w.sample(tau).orientation), 0.7 * tau, 1e-14);
}

TEST(WorldlineOrientation, FermiWalkerStartsFromTheInitialOrientation) {
  const glm::dquat q0 = glm::normalize(glm::dquat(0.9, 0.1, -0.3, 0.2));
  const Worldline w(
      {hyperbolic_row(1.0, {0, 1, 0}, {0, 0, 0}, 0.0), hyperbolic_row(1.0, {0, 1, 0}, {0, 0, 0}, 5.0)}, q0);
  const glm::dquat q = w.sample(2.5).orientation;
  EXPECT_NEAR(std::abs(glm::dot(q, q0)), 1.0, 1e-15);
}

} // namespace
} // namespace relray::relativity

namespace relray::relativity {
namespace {

// Largest consistency mismatch (in units of dtau gamma) of a circular orbit's rows, and the
// largest event error between rows against the closed form, relative to the radius.
struct CircleErrors {
  double mismatch = 0.0, event = 0.0;
};
CircleErrors circle_errors(double beta, int steps) {
  const double R = 2.0, gamma = 1.0 / std::sqrt((1.0 - beta) * (1.0 + beta)), omega = beta / R;
  const std::vector<WorldlineRow> rows = circle(beta, R, steps);
  CircleErrors e;
  for (size_t i = 1; i < rows.size(); ++i) {
    const auto p = worldline_step_problem(rows[i - 1], rows[i]);
    if (p) e.mismatch = 1.0; // over the tolerance
  }
  if (e.mismatch > 0.0) return e;
  const Worldline w(rows);
  for (int k = 0; k < steps; ++k) {
    const double tau = (k + 0.5) * (rows[1].tau - rows[0].tau);
    const WorldlineSample s = w.sample(tau);
    const double phi = omega * gamma * tau;
    e.event = std::max(e.event, std::abs(s.event.t - gamma * tau) / R);
    e.event =
        std::max(e.event, glm::length(s.event.x - R * glm::dvec3(std::cos(phi), std::sin(phi), 0.0)) / R);
  }
  return e;
}

TEST(WorldlineSample, ACurvedPathBetweenRowsConvergesAtFourthOrder) {
  // A circle is not a step of constant proper acceleration along a fixed direction: the
  // Hermite spread of the mismatch carries the event between rows.
  const CircleErrors c64 = circle_errors(0.8, 64), c128 = circle_errors(0.8, 128);
  std::cout << "[ circle ] beta 0.8, midpoint event error / R: 64 rows " << c64.event << ", 128 rows "
            << c128.event << "\n";
  EXPECT_LT(c64.event, 1e-5);
  EXPECT_GT(c64.event / c128.event, 12.0); // fourth order: 16
}

TEST(WorldlineSample, TheConsistencyToleranceAcceptsCirclesTurningByRapidityBelow03PerRow) {
  // The velocity turns by d = gamma beta 2 pi / rows per row; the mismatch is about d^2 / 12.
  EXPECT_EQ(circle_errors(0.8, 40).mismatch, 0.0);   // d = 0.21
  EXPECT_EQ(circle_errors(0.99, 160).mismatch, 0.0); // d = 0.28
  // and rejects rows far from any constant-acceleration step
  EXPECT_EQ(circle_errors(0.99, 40).mismatch, 1.0); // d = 1.1
  EXPECT_EQ(circle_errors(0.8, 8).mismatch, 1.0);   // d = 1.05
}

} // namespace
} // namespace relray::relativity

namespace relray::relativity {
namespace {

TEST(WorldlineHyperbolic, AccelerationAcrossTheMotionAtRapidity30) {
  // Hyperbolic motion seen from a frame moving at rapidity 30 across the acceleration: in S,
  // u(tau) = (cosh 30 cosh(a tau), sinh 30 cosh(a tau) z + sinh(a tau) x), one geodesic of the
  // velocity hyperboloid, with the event its integral (no cancellation in either form).
  const double eta0 = 30.0, a = 0.4;
  const double ch0 = std::cosh(eta0), sh0 = std::sinh(eta0);
  auto row = [&](double tau) {
    const double e = a * tau, h = std::sinh(0.5 * e);
    WorldlineRow r;
    r.tau = tau;
    r.event = FourVector{ch0 * std::sinh(e) / a, {2.0 * h * h / a, 0.0, sh0 * std::sinh(e) / a}};
    r.u = {std::sinh(e), 0.0, sh0 * std::cosh(e)};
    return r;
  };
  std::vector<WorldlineRow> rows;
  for (int k = 0; k <= 20; ++k)
    rows.push_back(row(0.5 * k));
  const Worldline w(rows);
  double max_eta = 0.0, max_event = 0.0;
  for (double tau = 0.05; tau < 10.0; tau += 0.377) {
    const WorldlineSample s = w.sample(tau);
    const WorldlineRow o = row(tau);
    const double eta = std::asinh(std::hypot(o.u.x, o.u.z));
    max_eta = std::max(max_eta, rel(s.velocity.rapidity(), eta));
    const glm::dvec3 u = s.velocity.proper_velocity();
    max_event = std::max({max_event, rel(u.x, o.u.x), rel(u.z, o.u.z)});
    max_event = std::max(
        {max_event, rel(s.event.t, o.event.t), rel(s.event.x.x, o.event.x.x), rel(s.event.x.z, o.event.x.z)});
    EXPECT_EQ(s.event.x.y, 0.0);
    // Fermi-Walker: the pure boost from u(0) to u(tau), i.e. orthogonal boosts eta0 then
    // a tau, whose Thomas-Wigner angle is atan2(sinh eta1 sinh eta2, cosh eta1 + cosh eta2)
    // (the cos = (gamma1 + gamma2) / (1 + gamma1 gamma2) form), about -(z x x) = -y.
    const double eps = std::atan2(std::tanh(eta0) * std::sinh(a * tau), 1.0 + std::cosh(a * tau) / ch0);
    const glm::dquat q = s.orientation;
    EXPECT_NEAR(2.0 * std::atan2(q.y, q.w), -eps, 1e-12) << tau;
    EXPECT_NEAR(q.x, 0.0, 1e-15);
    EXPECT_NEAR(q.z, 0.0, 1e-15);
  }
  std::cout << "[ across, rapidity 30 ] max relative error: rapidity " << max_eta
            << ", event and proper velocity components " << max_event << "\n";
  EXPECT_LE(max_eta, 1e-12);
  EXPECT_LE(max_event, 1e-9);
}

} // namespace
} // namespace relray::relativity
