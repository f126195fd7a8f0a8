#include "fermi_walker_ode.h"

#include "relray/relativity/velocity.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <sstream>

namespace relray::relativity::detail {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The state (t, x, u, q) as one vector for the Runge-Kutta arithmetic.
using Y = std::array<double, 11>;

Y pack(const MotionState& m) {
  return {m.X.t, m.X.x.x, m.X.x.y, m.X.x.z, m.u.x, m.u.y, m.u.z, m.q.w, m.q.x, m.q.y, m.q.z};
}

MotionState unpack(const Y& y, double tau) {
  MotionState m;
  m.tau = tau;
  m.X = FourVector{y[0], {y[1], y[2], y[3]}};
  m.u = {y[4], y[5], y[6]};
  m.q = glm::normalize(glm::dquat(y[7], y[8], y[9], y[10]));
  return m;
}

// y + h * sum_i c_i k_i over the stages given.
template <size_t N>
Y combine(const Y& y, double h, const std::array<double, N>& c, const std::array<const Y*, N>& k) {
  Y out = y;
  for (size_t j = 0; j < 11; ++j) {
    double acc = 0.0;
    for (size_t i = 0; i < N; ++i)
      acc += c[i] * (*k[i])[j];
    out[j] += h * acc;
  }
  return out;
}

double norm(const glm::dvec3& v) {
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (m == 0.0 || !std::isfinite(m)) return m;
  return m * glm::length(v / m);
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// The right-hand side (acceleration_profile.h; docs/physics.md section 5): with a' the
// proper acceleration in S' axes and w = u / (gamma + 1) (|w| < 1, so nothing overflows
// at rapidity 700),
//   dt = gamma, dx = u, du = a' + (w.a') u, dq = 1/2 (0, Omega) q, Omega = -(w x a').
// du is the spatial part of the four-acceleration B(U) (0, a'); Omega is the limit of the
// Thomas-Wigner rotation of B(U) B(a' dtau) (wigner_rotation) per unit proper time.
Y rhs(const AccelerationSegment& seg, double s, const Y& y) {
  const glm::dvec3 u(y[4], y[5], y[6]);
  const glm::dquat q = glm::normalize(glm::dquat(y[7], y[8], y[9], y[10]));
  glm::dvec3 a = acceleration_at(seg, s);
  if (seg.frame == AccelerationFrame::Ship) a = q * a;
  const double g = gamma_of(u);
  const glm::dvec3 w = u / (g + 1.0);
  const glm::dvec3 du = a + glm::dot(w, a) * u;
  const glm::dvec3 om = -glm::cross(w, a);
  const glm::dquat dq = glm::dquat(0.0, om.x, om.y, om.z) * q * 0.5;
  return {g, u.x, u.y, u.z, du.x, du.y, du.z, dq.w, dq.x, dq.y, dq.z};
}

// Dormand-Prince 5(4) (Dormand & Prince 1980; Hairer, Norsett & Wanner, Solving ODEs I,
// table 5.2): 7 stages, first same as last, 5th-order solution propagated.
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr std::array<double, 1> A2 = {1.0 / 5};
constexpr std::array<double, 2> A3 = {3.0 / 40, 9.0 / 40};
constexpr std::array<double, 3> A4 = {44.0 / 45, -56.0 / 15, 32.0 / 9};
constexpr std::array<double, 4> A5 = {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729};
constexpr std::array<double, 5> A6 = {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176,
                                      -5103.0 / 18656};
constexpr std::array<double, 6> B5 = {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84};
// b - b* (the 5th- minus the 4th-order weights), for the error estimate.
constexpr std::array<double, 7> E = {71.0 / 57600,      0.0,        -71.0 / 16695, 71.0 / 1920,
                                     -17253.0 / 339200, 22.0 / 525, -1.0 / 40};

} // namespace

glm::dvec3 acceleration_at(const AccelerationSegment& seg, double s) {
  if (!seg.linear) return seg.from;
  // Linear in tau; exact at both ends.
  const double f = s / seg.duration;
  return seg.from * (1.0 - f) + seg.to * f;
}

std::vector<IntegratedPoint> integrate_segment(const AccelerationSegment& seg, int index,
                                               const MotionState& start, const ErrorBudget& error0,
                                               double tol, const std::vector<double>& taus, bool arc_rows,
                                               std::size_t max_points, long& steps) {
  std::vector<IntegratedPoint> out;
  const double tb = start.tau, dur = seg.duration;
  // |a| over [s, dur] is at most its larger end value (linear in s, and a norm is convex).
  auto a_rest = [&](double s) {
    return std::max(norm(acceleration_at(seg, s)), norm(acceleration_at(seg, dur)));
  };
  const double a0 = a_rest(0.0);
  double h = a0 > 0.0 ? std::min(dur, 0.05 / a0) : dur;
  Y y = pack(start);
  Y k1 = rhs(seg, 0.0, y);
  ErrorBudget err = error0;
  double s = 0.0, arc = 0.0;
  size_t next = 0;
  auto fail = [&](const std::string& what) { throw AccelerationProfileError(index, what); };
  while (next < taus.size()) {
    const bool last = next + 1 == taus.size();
    const double s_target = last ? dur : taus[next] - tb;
    bool hits = false, arc_hit = false;
    double hh = h;
    if (s + 1.01 * h >= s_target) {
      hh = s_target - s;
      hits = true;
    }
    const double amax = a_rest(s);
    if (arc_rows && amax > 0.0) {
      const double h_arc = (kRowArc - arc) / amax;
      if (h_arc < hh) {
        hh = h_arc;
        hits = false;
        arc_hit = true;
      }
    }
    if (!(hh > 0.0) || s + hh == s)
      fail("the integrator's step size underflows at tau = " + fmt(tb + s) +
           " (the state changes too fast for the tolerance)");

    const Y k2 = rhs(seg, s + c2 * hh, combine<1>(y, hh, A2, {&k1}));
    const Y k3 = rhs(seg, s + c3 * hh, combine<2>(y, hh, A3, {&k1, &k2}));
    const Y k4 = rhs(seg, s + c4 * hh, combine<3>(y, hh, A4, {&k1, &k2, &k3}));
    const Y k5 = rhs(seg, s + c5 * hh, combine<4>(y, hh, A5, {&k1, &k2, &k3, &k4}));
    const Y k6 = rhs(seg, s + hh, combine<5>(y, hh, A6, {&k1, &k2, &k3, &k4, &k5}));
    const Y y5 = combine<6>(y, hh, B5, {&k1, &k2, &k3, &k4, &k5, &k6});
    const Y k7 = rhs(seg, s + hh, y5);
    const Y e = combine<7>(Y{}, hh, E, {&k1, &k2, &k3, &k4, &k5, &k6, &k7});

    // Error relative to the event's size (at least the step's own displacement), to gamma
    // for u, absolute for the unit quaternion.
    const double g0 = k1[0], g1 = k7[0];
    const double size_e =
        std::max({std::abs(y[0]), std::abs(y[1]), std::abs(y[2]), std::abs(y[3]), std::abs(y5[0]),
                  std::abs(y5[1]), std::abs(y5[2]), std::abs(y5[3]), hh * g0});
    const double size_u = std::max(g0, g1);
    double ev = 0.0, eu = 0.0, eq = 0.0;
    for (int j = 0; j < 4; ++j)
      ev = std::max(ev, std::abs(e[size_t(j)]));
    for (int j = 4; j < 7; ++j)
      eu = std::max(eu, std::abs(e[size_t(j)]));
    for (int j = 7; j < 11; ++j)
      eq = std::max(eq, std::abs(e[size_t(j)]));
    const double r = std::max({ev / (tol * size_e), eu / (tol * size_u), eq / tol});
    bool finite = std::isfinite(r);
    for (double v : y5)
      finite = finite && std::isfinite(v);
    if (!finite || r > 1.0) {
      h = hh * (finite ? std::max(0.1, 0.9 * std::pow(r, -0.2)) : 0.1);
      continue;
    }

    // Accepted.
    if (++steps > kMaxProfileSteps)
      fail("more than " + std::to_string(kMaxProfileSteps) +
           " integrator steps (a larger --tolerance, or fewer, longer segments)");
    const double s_new = hits ? s_target : s + hh;
    // The budget: this step's local error estimate and rounding, plus what the velocity
    // error so far does to the event over the step (itself times dt). How later steps
    // amplify earlier errors otherwise is left to the second, tighter run
    // (generate_worldline), whose difference is the other half of the estimate.
    const double dtau = s_new - s;
    err.event += ev + err.velocity * dtau * size_u + 4.0 * kEps * size_e;
    err.velocity += eu / g1 + 4.0 * kEps;
    // A quaternion error dq turns by 2 |dq|_2 <= 4 max |dq_i|.
    err.orientation += 4.0 * eq + 4.0 * kEps;
    arc += amax * dtau;
    s = s_new;
    y = y5;
    const double ql = std::sqrt(y[7] * y[7] + y[8] * y[8] + y[9] * y[9] + y[10] * y[10]);
    for (int j = 7; j < 11; ++j)
      y[size_t(j)] /= ql;
    k1 = k7;

    const glm::dvec3 u(y[4], y[5], y[6]);
    try {
      (void)Velocity::from_proper_velocity_vector(u);
    } catch (const VelocityError&) {
      std::ostringstream m;
      m.precision(17);
      m << "the four-velocity exceeds relray's cap of rapidity 700 (cosh overflows double above ~710): "
           "rapidity "
        << std::asinh(norm(u)) << " at tau = " << tb + s;
      fail(m.str());
    }
    if (hits || arc_hit) {
      const double tau = hits ? taus[next] : tb + s;
      out.push_back({unpack(y, tau), err});
      if (out.size() > max_points)
        fail("more than " + std::to_string(kMaxProfileRows) +
             " rows (a row every 0.2 of rapidity along the path), more than a worldline file relray "
             "reads can hold (256 MiB at 300 bytes a row); lower the acceleration or shorten the segment");
      arc = 0.0;
      if (hits) ++next;
    }
    // A step shortened to hit a row says nothing against the size proposed before it.
    const double proposed = hh * (r == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(r, -0.2), 0.2, 5.0));
    h = hh < h ? std::max(h, proposed) : proposed;
  }
  return out;
}

} // namespace relray::relativity::detail
