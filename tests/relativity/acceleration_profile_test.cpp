// generate_worldline against closed forms and independent computations: hyperbolic motion
// to rapidity 50, hyperbolic motion from a moving, turned start against products of boost
// matrices (relativity/lorentz.h), Thomas precession on a circular orbit built from
// world-frame segments, a stiff switching profile against the sum of rapidities, the
// rapidity cap, and the reported error bound against the actual error of integrated
// (linear) segments. docs/worldlines.md, "Generating a worldline"; docs/physics.md section 5.
#include "relray/relativity/acceleration_profile.h"
#include "relray/relativity/lorentz.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <iostream>
#include <numbers>

namespace relray::relativity {
namespace {

constexpr double kPi = std::numbers::pi;

double max_abs(const glm::dvec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }
double size_of(const FourVector& X) { return std::max(std::abs(X.t), max_abs(X.x)); }
double rel(double got, double want) {
  return want == 0.0 ? std::abs(got) : std::abs(got - want) / std::abs(want);
}
// The actual errors of a row in the reported measures (RowError).
double event_error(const WorldlineRow& r, const FourVector& X) {
  return std::max(std::abs(r.event.t - X.t), max_abs(r.event.x - X.x)) / size_of(X);
}
double velocity_error(const WorldlineRow& r, const glm::dvec3& u) {
  return max_abs(r.u - u) / std::sqrt(1.0 + glm::dot(u, u));
}
bool finite_row(const WorldlineRow& r) {
  return std::isfinite(r.tau) && std::isfinite(r.event.t) && std::isfinite(max_abs(r.event.x)) &&
         std::isfinite(max_abs(r.u)) && std::isfinite(r.orientation->w);
}

AccelerationSegment constant(double duration, glm::dvec3 a, AccelerationFrame f = AccelerationFrame::Ship) {
  AccelerationSegment s;
  s.duration = duration;
  s.from = s.to = a;
  s.frame = f;
  return s;
}

TEST(ProfileHyperbolic, FromRestToRapidity50MatchesTheClosedFormAtEveryRow) {
  const double alpha = 0.37;
  const glm::dvec3 n = glm::dvec3(1.0, -2.0, 2.0) / 3.0;
  for (AccelerationFrame frame : {AccelerationFrame::Ship, AccelerationFrame::World}) {
    AccelerationProfile p;
    p.t0 = 2.0;
    p.x0 = {4.0, 1.0, -3.0};
    p.segments = {constant(50.0 / alpha, alpha * n, frame)};
    p.row_step = 1.25 / alpha / 3.0;
    const GeneratedWorldline g = generate_worldline(p);
    ASSERT_EQ(g.rows.size(), 121u);
    EXPECT_EQ(g.exact_segments, 1);
    double max_eta = 0.0, max_event = 0.0;
    for (size_t i = 1; i < g.rows.size(); ++i) {
      const WorldlineRow& r = g.rows[i];
      // t = t0 + sinh(alpha tau) / alpha, x = x0 + n 2 sinh^2(alpha tau / 2) / alpha.
      const double e = alpha * r.tau, sh = std::sinh(0.5 * e);
      const FourVector X{p.t0 + std::sinh(e) / alpha, p.x0 + n * (2.0 * sh * sh / alpha)};
      const double eta = Velocity::from_proper_velocity_vector(r.u).rapidity();
      max_eta = std::max(max_eta, rel(eta, e));
      double ev = rel(r.event.t - p.t0, X.t - p.t0);
      for (int k = 0; k < 3; ++k)
        ev = std::max(ev, rel(r.event.x[k] - p.x0[k], X.x[k] - p.x0[k]));
      max_event = std::max(max_event, ev);
      EXPECT_LE(event_error(r, X), g.errors[i].event) << "row " << i;
      EXPECT_LE(velocity_error(r, std::sinh(e) * n), g.errors[i].velocity) << "row " << i;
      EXPECT_EQ(*r.orientation, glm::dquat(1.0, 0.0, 0.0, 0.0)); // collinear: no rotation
    }
    std::cout << "[ profile hyperbolic ] rows " << g.rows.size() << ": max relative error rapidity "
              << max_eta << ", event " << max_event << "; reported event " << g.max_error.event
              << ", velocity " << g.max_error.velocity << "\n";
    EXPECT_LE(max_eta, 1e-12);
    EXPECT_LE(max_event, 1e-9);
    EXPECT_LE(g.max_error.event, 1e-12);
  }
}

TEST(ProfileHyperbolic, FromAMovingTurnedStartEqualsTheProductOfBoosts) {
  // Oracle: with B0 the boost of the start velocity and B(phi, ahat) the boost in its rest
  // frame, U(s) = B0 (cosh phi, sinh phi ahat), X(s) = X0 + B0 (sinh phi / a, ahat 2
  // sinh^2(phi/2) / a), and each body axis b is carried to B0 B(phi, ahat) (0, q0 b), which
  // seen from U(s) is (0, q(s) b).
  const Velocity v0 = Velocity::from_rapidity(3.0, {0.0, 1.0, 0.2});
  const glm::dquat q0 = glm::normalize(glm::dquat(0.8, 0.1, -0.4, 0.3));
  const glm::dvec3 a_body(0.2, -0.1, 0.5);
  AccelerationProfile p;
  p.x0 = {1.0, 2.0, 3.0};
  p.u0 = v0.proper_velocity();
  p.q0 = q0;
  p.segments = {constant(14.0, a_body)};
  p.row_step = 0.5;
  const GeneratedWorldline g = generate_worldline(p);
  const glm::dvec3 ap = q0 * a_body;
  const double a = glm::length(ap);
  const glm::dvec3 ahat = ap / a;
  for (size_t i = 1; i < g.rows.size(); ++i) {
    const WorldlineRow& r = g.rows[i];
    const double phi = a * r.tau, sh = std::sinh(0.5 * phi);
    const FourVector U = boost_to_world(v0, FourVector{std::cosh(phi), std::sinh(phi) * ahat});
    const FourVector d = boost_to_world(v0, FourVector{std::sinh(phi) / a, ahat * (2.0 * sh * sh / a)});
    const FourVector X{d.t, p.x0 + d.x};
    EXPECT_LE(max_abs(r.u - U.x) / U.t, 1e-13) << "row " << i;
    EXPECT_LE(event_error(r, X), 1e-13) << "row " << i;
    EXPECT_LE(velocity_error(r, U.x), g.errors[i].velocity) << "row " << i;
    EXPECT_LE(event_error(r, X), g.errors[i].event) << "row " << i;
    const Velocity vs = Velocity::from_proper_velocity_vector(U.x);
    for (int k = 0; k < 3; ++k) {
      glm::dvec3 b(0.0);
      b[k] = 1.0;
      const FourVector E =
          boost_to_world(v0, boost_to_world(Velocity::from_rapidity(phi, ahat), FourVector{0.0, q0 * b}));
      const FourVector seen = boost_to_observer(vs, E);
      // The oracle boosts by gamma and back: its own rounding is ~eps gamma^2.
      const double oracle = 1e-15 * U.t * U.t + 1e-13;
      EXPECT_NEAR(seen.t, 0.0, oracle);
      EXPECT_LE(max_abs(*r.orientation * b - seen.x), oracle) << "row " << i << " axis " << k;
    }
  }
  // Not collinear: the body axes have turned against the boost-aligned axes.
  EXPECT_LT(std::abs(glm::dot(*g.rows.back().orientation, q0)), 0.999);
}

// Turn of the x axis about z, in (-pi, pi].
double turn_about_z(const glm::dquat& q) {
  const glm::dvec3 x = q * glm::dvec3(1, 0, 0);
  return std::atan2(x.y, x.x);
}
double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

// One circular orbit of radius R at speed beta, counter-clockwise in the xy plane, from
// N segments of constant world-frame acceleration gamma^2 beta^2 / R, each pointing to the
// centre as seen from the middle of its arc (the direction is fixed in the boost-aligned
// axes during a segment; pointing at the arc's middle keeps the speed to second order).
AccelerationProfile orbit(double beta, double R, int N) {
  const double gamma = 1.0 / std::sqrt((1.0 - beta) * (1.0 + beta));
  const double dtau = 2.0 * kPi * R / (beta * gamma) / N;
  AccelerationProfile p;
  p.x0 = {R, 0.0, 0.0};
  p.u0 = {0.0, gamma * beta, 0.0};
  for (int k = 0; k < N; ++k) {
    const double th = 2.0 * kPi * (k + 0.5) / N;
    p.segments.push_back(
        constant(dtau, -(gamma * gamma * beta * beta / R) * glm::dvec3(std::cos(th), std::sin(th), 0.0),
                 AccelerationFrame::World));
  }
  return p;
}

TEST(ProfileThomas, OneOrbitTurnsTheTriadByMinus2PiGammaMinus1) {
  const int N = 8000; // segments per orbit (docs/worldlines.md states this count)
  for (double beta : {0.5, 0.8}) {
    const double gamma = 1.0 / std::sqrt((1.0 - beta) * (1.0 + beta));
    const GeneratedWorldline g = generate_worldline(orbit(beta, 3.0, N));
    EXPECT_EQ(g.integrated_segments, N);
    const glm::dquat q = *g.rows.back().orientation;
    const double expected = wrap(-2.0 * kPi * (gamma - 1.0));
    const double err = std::abs(wrap(turn_about_z(q) - expected));
    std::cout << "[ profile thomas ] beta " << beta << ", " << N << " segments, " << g.steps
              << " steps: turned " << turn_about_z(q) << " rad, expected " << expected << ", error " << err
              << " rad; end of orbit off by " << max_abs(g.rows.back().event.x - glm::dvec3(3.0, 0.0, 0.0))
              << "\n";
    EXPECT_LE(err, 1e-6) << "beta " << beta;
    EXPECT_NEAR(glm::dot(q * glm::dvec3(0, 0, 1), glm::dvec3(0, 0, 1)), 1.0, 1e-12);
  }
}

// +A and -A along z every dt of proper time, from rapidity eta0: collinear, so rapidities
// add (eta0, eta0 + A dt, eta0, ...), and each segment moves the event by the integral of
// (cosh, sinh) of a rapidity linear in tau; summed in long double.
struct Stiff {
  AccelerationProfile profile;
  std::vector<long double> t, z, eta;
};
Stiff stiff(int n, bool linear) {
  const double A = 1e6, dt = 1e-7, eta0 = 1.0;
  Stiff s;
  s.profile.u0 = {0.0, 0.0, std::sinh(eta0)};
  long double t = 0, z = 0, eta = eta0;
  s.t.push_back(0);
  s.z.push_back(0);
  s.eta.push_back(eta);
  for (int k = 0; k < n; ++k) {
    const double sign = k % 2 == 0 ? 1.0 : -1.0;
    AccelerationSegment seg = constant(dt, {0.0, 0.0, sign * A});
    seg.linear = linear;
    s.profile.segments.push_back(seg);
    const long double e1 = eta + (long double)sign * A * dt;
    t += (sinhl(e1) - sinhl(eta)) / ((long double)sign * A);
    z += (coshl(e1) - coshl(eta)) / ((long double)sign * A);
    eta = e1;
    s.t.push_back(t);
    s.z.push_back(z);
    s.eta.push_back(eta);
  }
  return s;
}

TEST(ProfileStiff, SwitchingPlusMinus1e6Every1e7IsFiniteAndWithinTheBound) {
  for (bool linear : {false, true}) {
    Stiff s = stiff(4000, linear);
    // 4000 integrated segments add up their local errors: a tighter tolerance keeps the
    // sum below 1e-9.
    s.profile.tolerance = linear ? 1e-12 : 1e-10;
    const GeneratedWorldline g = generate_worldline(s.profile);
    ASSERT_EQ(g.rows.size(), s.t.size());
    double worst_eta = 0.0, worst_event = 0.0, worst_ratio = 0.0;
    for (size_t i = 0; i < g.rows.size(); ++i) {
      const WorldlineRow& r = g.rows[i];
      ASSERT_TRUE(finite_row(r)) << "row " << i;
      const FourVector X{double(s.t[i]), {0.0, 0.0, double(s.z[i])}};
      const glm::dvec3 u(0.0, 0.0, double(sinhl(s.eta[i])));
      const double ev = i == 0 ? 0.0 : event_error(r, X), vu = velocity_error(r, u);
      worst_eta = std::max(worst_eta, std::abs(std::asinh(r.u.z) - double(s.eta[i])));
      worst_event = std::max(worst_event, ev);
      EXPECT_LE(ev, g.errors[i].event) << "row " << i;
      EXPECT_LE(vu, g.errors[i].velocity) << "row " << i;
      if (g.errors[i].event > 0) worst_ratio = std::max(worst_ratio, ev / g.errors[i].event);
    }
    std::cout << "[ profile stiff ] " << (linear ? "integrated" : "exact") << ": " << g.rows.size()
              << " rows, " << g.steps << " steps; max error rapidity " << worst_eta << ", event "
              << worst_event << " (relative); reported event " << g.max_error.event << ", velocity "
              << g.max_error.velocity << "; worst actual / reported " << worst_ratio << "\n";
    EXPECT_LE(worst_eta, 1e-9);
    EXPECT_LE(worst_event, 1e-9);
  }
}

TEST(ProfileExtreme, Rapidity700IsFiniteAnd720IsRefusedNamingTheSegment) {
  AccelerationProfile p;
  p.segments = {constant(100.0, {0.0, 0.0, 0.0}), constant(700.0, {1.0, 0.0, 0.0})};
  p.row_step = 10.0;
  const GeneratedWorldline g = generate_worldline(p);
  for (const WorldlineRow& r : g.rows)
    ASSERT_TRUE(finite_row(r));
  const WorldlineRow& end = g.rows.back();
  EXPECT_NEAR(Velocity::from_proper_velocity_vector(end.u).rapidity(), 700.0, 1e-12 * 700.0);
  EXPECT_LE(rel(end.event.t, 100.0 + std::sinh(700.0)), 1e-13);
  // The rows make a worldline (the reader's checks).
  EXPECT_NO_THROW(Worldline w(g.rows));

  p.segments[1].duration = 720.0;
  try {
    (void)generate_worldline(p);
    FAIL() << "expected an AccelerationProfileError";
  } catch (const AccelerationProfileError& e) {
    EXPECT_EQ(e.segment, 1);
    EXPECT_NE(std::string(e.what()).find("700"), std::string::npos) << e.what();
  }
  // In two segments: the second passes rapidity 700.
  p.segments = {constant(100.0, {0.0, 0.0, 0.0}), constant(360.0, {1.0, 0.0, 0.0}),
                constant(360.0, {1.0, 0.0, 0.0})};
  try {
    (void)generate_worldline(p);
    FAIL() << "expected an AccelerationProfileError";
  } catch (const AccelerationProfileError& e) {
    EXPECT_EQ(e.segment, 2);
    EXPECT_NE(std::string(e.what()).find("exceeds relray's cap of rapidity 700"), std::string::npos)
        << e.what();
  }
  // Integrated (linear) too.
  p.segments = {constant(100.0, {0.0, 0.0, 0.0}), constant(720.0, {1.0, 0.0, 0.0})};
  p.segments[1].linear = true;
  try {
    (void)generate_worldline(p);
    FAIL() << "expected an AccelerationProfileError";
  } catch (const AccelerationProfileError& e) {
    EXPECT_EQ(e.segment, 1);
    EXPECT_NE(std::string(e.what()).find("rapidity"), std::string::npos) << e.what();
  }
}

TEST(ProfileExtreme, DecelerationThroughRestFromRapidity30IsOneExactSegment) {
  // From rapidity 30 along +z, a = 1 along -z for tau 50: eta(tau) = 30 - tau,
  // t = sinh(30) - sinh(30 - tau), z = cosh(30) - cosh(30 - tau), in long double. The
  // closed form has no cancellation when slowing down (physics.md section 5).
  AccelerationProfile p;
  p.u0 = {0.0, 0.0, std::sinh(30.0)};
  p.segments = {constant(50.0, {0.0, 0.0, -1.0})};
  p.row_step = 1.0;
  const GeneratedWorldline g = generate_worldline(p);
  ASSERT_EQ(g.rows.size(), 51u);
  for (size_t i = 1; i < g.rows.size(); ++i) {
    const WorldlineRow& r = g.rows[i];
    ASSERT_TRUE(finite_row(r)) << "row " << i;
    const long double e = 30.0L - r.tau;
    const FourVector X{double(sinhl(30.0L) - sinhl(e)), {0.0, 0.0, double(coshl(30.0L) - coshl(e))}};
    const glm::dvec3 u(0.0, 0.0, double(sinhl(e)));
    EXPECT_LE(event_error(r, X), 1e-14) << "row " << i;
    EXPECT_LE(velocity_error(r, u), 1e-14) << "row " << i;
    EXPECT_LE(event_error(r, X), g.errors[i].event) << "row " << i;
    EXPECT_LE(velocity_error(r, u), g.errors[i].velocity) << "row " << i;
  }
  EXPECT_NO_THROW(Worldline w(g.rows));
  // A rapidity change above 700 in one segment is refused, naming it.
  p.segments = {constant(1.0, {0.0, 0.0, 0.0}), constant(701.0, {0.0, 0.0, -1.0})};
  try {
    (void)generate_worldline(p);
    FAIL();
  } catch (const AccelerationProfileError& e) {
    EXPECT_EQ(e.segment, 1);
    EXPECT_NE(std::string(e.what()).find("above relray's cap of 700"), std::string::npos) << e.what();
  }
}

TEST(ProfileRows, ACoarseOrbitGetsRowsTheReaderAccepts) {
  // Eight world-frame segments per orbit at beta 0.8 and no row grid: the velocity turns
  // by 45 degrees per segment, which one constant-acceleration step between rows could not
  // follow; the generator adds rows every 0.2 of rapidity along the path.
  const GeneratedWorldline g = generate_worldline(orbit(0.8, 3.0, 8));
  EXPECT_GT(g.rows.size(), 40u);
  for (size_t i = 1; i < g.rows.size(); ++i)
    EXPECT_FALSE(worldline_step_problem(g.rows[i - 1], g.rows[i]).has_value()) << "row " << i;
  EXPECT_NO_THROW(Worldline w(g.rows));
}

// Composite 8-point Gauss-Legendre of f over [0, T] in long double.
template <class F> long double gauss(F f, long double T, int panels) {
  static const long double x[4] = {0.1834346424956498049394761L, 0.5255324099163289858177390L,
                                   0.7966664774136267395915539L, 0.9602898564975362316835609L};
  static const long double w[4] = {0.3626837833783619829651504L, 0.3137066458778872873379622L,
                                   0.2223810344533744705443560L, 0.1012285362903762591525314L};
  long double sum = 0;
  const long double h = T / panels;
  for (int p = 0; p < panels; ++p) {
    const long double m = (p + 0.5L) * h, r = 0.5L * h;
    for (int k = 0; k < 4; ++k)
      sum += r * w[k] * (f(m - r * x[k]) + f(m + r * x[k]));
  }
  return sum;
}

TEST(ProfileIntegrated, ReportedBoundCoversTheErrorOfALinearSegment) {
  // Collinear acceleration from 0.5 to 2.0 along x over tau = 3, from rest: the rapidity is
  // 0.5 tau + 0.25 tau^2 exactly, t and x its cosh and sinh integrated by quadrature.
  for (double tol : {1e-6, 1e-8, 1e-10}) {
    AccelerationProfile p;
    AccelerationSegment seg = constant(3.0, {0.5, 0.0, 0.0});
    seg.to = {2.0, 0.0, 0.0};
    seg.linear = true;
    p.segments = {seg};
    p.row_step = 0.25;
    p.tolerance = tol;
    const GeneratedWorldline g = generate_worldline(p);
    double worst = 0.0, worst_u = 0.0;
    for (size_t i = 1; i < g.rows.size(); ++i) {
      const WorldlineRow& r = g.rows[i];
      const long double T = r.tau;
      auto eta = [](long double s) { return 0.5L * s + 0.25L * s * s; };
      const FourVector X{double(gauss([&](long double s) { return coshl(eta(s)); }, T, 64)),
                         {double(gauss([&](long double s) { return sinhl(eta(s)); }, T, 64)), 0.0, 0.0}};
      const glm::dvec3 u(double(sinhl(eta(T))), 0.0, 0.0);
      EXPECT_LE(event_error(r, X), g.errors[i].event) << "tol " << tol << " row " << i;
      EXPECT_LE(velocity_error(r, u), g.errors[i].velocity) << "tol " << tol << " row " << i;
      worst = std::max(worst, event_error(r, X));
      worst_u = std::max(worst_u, velocity_error(r, u));
    }
    std::cout << "[ profile linear ] tol " << tol << ": " << g.steps << " steps, actual event " << worst
              << ", velocity " << worst_u << "; reported " << g.max_error.event << ", "
              << g.max_error.velocity << "\n";
    EXPECT_LE(worst, 10 * tol);
  }
}

TEST(ProfileIntegrated, ReportedBoundCoversTheErrorOfATurningShipFrameSegment) {
  // The acceleration turns from x to y in the ship's axes while the ship moves at rapidity
  // 1.5 along z: no closed form; the reference is a run 1e4 times tighter.
  auto make = [](double tol) {
    AccelerationProfile p;
    p.u0 = {0.0, 0.0, std::sinh(1.5)};
    p.q0 = glm::normalize(glm::dquat(0.9, 0.0, 0.3, 0.1));
    AccelerationSegment seg = constant(4.0, {1.0, 0.0, 0.0});
    seg.to = {0.0, 2.0, 0.5};
    seg.linear = true;
    AccelerationSegment world = seg;
    world.frame = AccelerationFrame::World;
    world.from = {0.0, 0.3, -0.2};
    world.to = {0.5, 0.0, 0.0};
    p.segments = {seg, world};
    p.row_step = 0.2;
    p.tolerance = tol;
    return generate_worldline(p);
  };
  const GeneratedWorldline ref = make(1e-13);
  for (double tol : {1e-5, 1e-7, 1e-9}) {
    const GeneratedWorldline g = make(tol);
    double ratio = 0.0;
    size_t compared = 0;
    for (size_t i = 1; i < g.rows.size(); ++i) {
      // Rows in common (the turning rule may add rows at different taus).
      size_t j = 0;
      while (j < ref.rows.size() && ref.rows[j].tau != g.rows[i].tau)
        ++j;
      if (j == ref.rows.size()) continue;
      ++compared;
      const double ev = event_error(g.rows[i], ref.rows[j].event);
      const double vu = velocity_error(g.rows[i], ref.rows[j].u);
      glm::dquat qr = *ref.rows[j].orientation;
      if (glm::dot(qr, *g.rows[i].orientation) < 0) qr = -qr;
      // The angle between two unit quaternions q, r: |q - r| = 2 sin(angle / 4).
      const double ang = 4.0 * std::asin(std::min(1.0, glm::length(*g.rows[i].orientation - qr) / 2.0));
      EXPECT_LE(ev, g.errors[i].event) << "tol " << tol << " row " << i;
      EXPECT_LE(vu, g.errors[i].velocity) << "tol " << tol << " row " << i;
      EXPECT_LE(ang, g.errors[i].orientation + 1e-14) << "tol " << tol << " row " << i;
      ratio = std::max(ratio, ev / g.errors[i].event);
    }
    EXPECT_GE(compared, 40u);
    std::cout << "[ profile turning ] tol " << tol << ": " << g.steps << " steps, reported event "
              << g.max_error.event << ", velocity " << g.max_error.velocity << ", orientation "
              << g.max_error.orientation << "; worst actual / reported (event) " << ratio << "\n";
    EXPECT_NO_THROW(Worldline w(g.rows));
  }
}

} // namespace
} // namespace relray::relativity
