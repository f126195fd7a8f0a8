#include "relray/relativity/worldline.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <sstream>

namespace relray::relativity {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// sinh(x) / x, 1 at 0: smooth, so that a step at rest (d = 0) needs no special case.
double sinhc(double x) { return x == 0.0 ? 1.0 : std::sinh(x) / x; }

// Length of a vector without overflow or underflow of the squares.
double norm(const glm::dvec3& v) {
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (m == 0.0) return 0.0;
  return m * glm::length(v / m);
}

double max_abs(const glm::dvec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

// What a step needs from the four-velocities at its two ends.
struct StepKinematics {
  double eta_a = 0.0, eta_b = 0.0;
  glm::dvec3 n_a{0.0, 0.0, 1.0};
  double d = 0.0;                // rapidity of u_b seen from u_a
  glm::dvec3 n_w{0.0, 0.0, 1.0}; // direction of u_b seen from u_a, boost-aligned axes
  FourVector U_a, U_b;           // (gamma, u)
};

FourVector four_velocity_of(const glm::dvec3& u) { return FourVector{std::hypot(1.0, norm(u)), u}; }

StepKinematics step_kinematics(const WorldlineRow& a, const WorldlineRow& b) {
  const Velocity va = Velocity::from_proper_velocity_vector(a.u);
  const Velocity vb = Velocity::from_proper_velocity_vector(b.u);
  StepKinematics k;
  k.eta_a = va.rapidity();
  k.eta_b = vb.rapidity();
  k.n_a = va.direction();
  k.U_a = four_velocity_of(a.u);
  k.U_b = four_velocity_of(b.u);
  const double sh_a = std::sinh(k.eta_a), ch_a = std::cosh(k.eta_a), sh_b = std::sinh(k.eta_b);
  // sin of half the angle between the directions, stable for small angles.
  const double s_half =
      (va.at_rest() || vb.at_rest()) ? 0.0 : 0.5 * glm::length(vb.direction() - va.direction());
  // -u_a.u_b = cosh d, so 2 sinh^2(d/2) = cosh d - 1 = 2 sinh^2(deta/2) + 2 sinh eta_a sinh eta_b
  // sin^2(alpha/2): no cancellation, and the square roots keep the product finite at large rapidities.
  const double sh_half_d =
      std::hypot(std::sinh(0.5 * (k.eta_b - k.eta_a)), std::sqrt(sh_a) * std::sqrt(sh_b) * s_half);
  k.d = 2.0 * std::asinh(sh_half_d);
  // u_b in the rest frame of u_a: the part across n_a is unchanged, the part along it is
  // cosh eta_a sinh eta_b cos alpha - sinh eta_a cosh eta_b
  //   = sinh(eta_b - eta_a) - 2 cosh eta_a sinh eta_b sin^2(alpha/2).
  glm::dvec3 w;
  if (va.at_rest()) {
    w = b.u;
  } else {
    const double q = std::sqrt(ch_a) * std::sqrt(sh_b) * s_half;
    const double par = std::sinh(k.eta_b - k.eta_a) - 2.0 * q * q;
    const glm::dvec3 perp = b.u - glm::dot(b.u, k.n_a) * k.n_a;
    w = perp + par * k.n_a;
  }
  const double wn = norm(w);
  if (wn > 0.0 && k.d > 0.0) {
    k.n_w = w / wn;
  } else {
    k.d = 0.0;
  }
  return k;
}

// The constant-proper-acceleration integral of u(s) from 0 to s, in units of dtau:
// A(s) U_a + B(s) U_b.
FourVector integral(const StepKinematics& k, double s) {
  const double sd = sinhc(k.d);
  const double A = 0.5 * (2.0 - s) * s * sinhc(0.5 * (2.0 - s) * k.d) * sinhc(0.5 * s * k.d) / sd;
  const double sh = sinhc(0.5 * s * k.d);
  const double B = 0.5 * s * s * sh * sh / sd;
  return FourVector{A * k.U_a.t + B * k.U_b.t, A * k.U_a.x + B * k.U_b.x};
}

// x_b minus the end of the constant-acceleration step from x_a.
FourVector end_mismatch(const WorldlineRow& a, const WorldlineRow& b, const StepKinematics& k) {
  const double dtau = b.tau - a.tau;
  const FourVector I = integral(k, 1.0);
  return FourVector{(b.event.t - a.event.t) - dtau * I.t, (b.event.x - a.event.x) - dtau * I.x};
}

glm::dquat slerp_short(glm::dquat a, glm::dquat b, double s) {
  if (glm::dot(a, b) < 0.0) b = -b;
  // Half the angle between them, stable at both ends.
  const double th = 2.0 * std::atan2(glm::length(b - a), glm::length(b + a));
  if (th < 1e-8) return glm::normalize(a * (1.0 - s) + b * s);
  const double st = std::sin(th);
  return glm::normalize(a * (std::sin((1.0 - s) * th) / st) + b * (std::sin(s * th) / st));
}

} // namespace

glm::dquat wigner_rotation(double eta1, const glm::dvec3& n1, double eta2, const glm::dvec3& n2) {
  const glm::dquat identity(1.0, 0.0, 0.0, 0.0);
  if (eta1 == 0.0 || eta2 == 0.0) return identity;
  const glm::dvec3 c = glm::cross(n1, n2);
  const double sin_th = glm::length(c);
  if (sin_th == 0.0) return identity;
  // coth(eta1/2) coth(eta2/2) >= 1, so the denominator is positive.
  const double k = 1.0 / (std::tanh(0.5 * eta1) * std::tanh(0.5 * eta2));
  const double half = -std::atan2(sin_th, k + glm::dot(n1, n2));
  const glm::dvec3 m = c / sin_th;
  return glm::dquat(std::cos(half), std::sin(half) * m.x, std::sin(half) * m.y, std::sin(half) * m.z);
}

std::optional<std::string> worldline_step_problem(const WorldlineRow& a, const WorldlineRow& b) {
  if (!(b.tau > a.tau))
    return "expected tau to increase strictly, got tau = " + fmt(b.tau) + " after " + fmt(a.tau);
  const double dt = b.event.t - a.event.t;
  if (!(dt > 0.0))
    return "expected t to increase (a timelike worldline goes forward in time), got t = " + fmt(b.event.t) +
           " after " + fmt(a.event.t);
  const double dx = norm(b.event.x - a.event.x);
  // The written values resolve |dx| and dt only to their rounding: near the speed of light
  // |dx| and dt agree to more digits than a double has, so |dx| may exceed dt by that
  // rounding. The gap dt - |dx| is at least dtau exp(-max(eta_a, eta_b)) (gamma - |u| =
  // exp(-eta)); where that is above the rounding, |dx| >= dt is an error (a lightlike step).
  const double rounding =
      8.0 * kEps * (std::abs(a.event.t) + std::abs(b.event.t) + max_abs(a.event.x) + max_abs(b.event.x));
  const double eta_max = std::asinh(std::max(norm(a.u), norm(b.u)));
  const double gap_min = (b.tau - a.tau) * std::exp(-eta_max);
  if (dx > dt + rounding || (dx >= dt && gap_min > rounding))
    return "expected a timelike step from the previous row (|dx/dt| < 1), got |dx|/dt = " + fmt(dx / dt);
  StepKinematics k;
  try {
    k = step_kinematics(a, b);
  } catch (const VelocityError& e) {
    return std::string("four-velocity: ") + e.what();
  }
  if (k.d > 700.0)
    return "expected the four-velocity to change by rapidity <= 700 within one step, got " + fmt(k.d);
  const FourVector delta = end_mismatch(a, b, k);
  const double dtau = b.tau - a.tau;
  const double scale = dtau * std::max(k.U_a.t, k.U_b.t);
  const char* names[4] = {"t", "x", "y", "z"};
  for (int i = 0; i < 4; ++i) {
    const double ea = i == 0 ? a.event.t : a.event.x[i - 1];
    const double eb = i == 0 ? b.event.t : b.event.x[i - 1];
    const double mis = i == 0 ? delta.t : delta.x[i - 1];
    const double allowed =
        kWorldlineConsistencyTolerance * scale + 64.0 * kEps * (std::abs(ea) + std::abs(eb));
    if (!(std::abs(mis) <= allowed)) {
      return std::string("expected the four-velocities to agree with the events (the constant-proper-"
                         "acceleration step from the previous row ends at ") +
             names[i] + " = " + fmt(eb - mis) + "), got " + names[i] + " = " + fmt(eb) + ": mismatch " +
             fmt(std::abs(mis) / scale) + " of dtau * gamma, tolerance " +
             fmt(kWorldlineConsistencyTolerance);
    }
  }
  return std::nullopt;
}

Worldline::Worldline(std::vector<WorldlineRow> rows, const glm::dquat& initial_orientation)
    : rows_(std::move(rows)) {
  if (rows_.size() < 2)
    throw WorldlineError("a worldline needs at least two rows, got " + std::to_string(rows_.size()));
  from_rows_ = rows_.front().orientation.has_value();
  for (size_t i = 0; i < rows_.size(); ++i) {
    const WorldlineRow& r = rows_[i];
    const std::string row = "row " + std::to_string(i) + ": ";
    const bool finite = std::isfinite(r.tau) && std::isfinite(r.event.t) && std::isfinite(r.event.x.x) &&
                        std::isfinite(r.event.x.y) && std::isfinite(r.event.x.z) && std::isfinite(r.u.x) &&
                        std::isfinite(r.u.y) && std::isfinite(r.u.z);
    if (!finite) throw WorldlineError(row + "expected finite tau, t, x and u");
    if (r.orientation.has_value() != from_rows_)
      throw WorldlineError(row + "expected an orientation on every row or on none");
    if (r.orientation) {
      const glm::dquat& q = *r.orientation;
      const double len = std::sqrt(glm::dot(q, q));
      if (!std::isfinite(len) || std::abs(len - 1.0) > 1e-6)
        throw WorldlineError(
            row + "expected a unit orientation quaternion (|q| = 1 within 1e-6), got |q| = " + fmt(len));
    }
    try {
      (void)Velocity::from_proper_velocity_vector(r.u);
    } catch (const VelocityError& e) {
      throw WorldlineError(row + "four-velocity: " + e.what());
    }
    if (i > 0)
      if (auto p = worldline_step_problem(rows_[i - 1], r)) throw WorldlineError(row + *p);
  }
  const double q0len = std::sqrt(glm::dot(initial_orientation, initial_orientation));
  if (!from_rows_ && !(std::abs(q0len - 1.0) <= 1e-6))
    throw WorldlineError("expected a unit initial orientation, got |q| = " + fmt(q0len));

  seg_.resize(rows_.size() - 1);
  q_.resize(rows_.size());
  q_[0] = from_rows_ ? glm::normalize(*rows_[0].orientation) : glm::normalize(initial_orientation);
  for (size_t i = 0; i + 1 < rows_.size(); ++i) {
    const StepKinematics k = step_kinematics(rows_[i], rows_[i + 1]);
    Segment& s = seg_[i];
    s.d = k.d;
    s.eta_a = k.eta_a;
    s.n_a = k.n_a;
    s.n_w = k.n_w;
    s.delta = end_mismatch(rows_[i], rows_[i + 1], k);
    q_[i + 1] = from_rows_ ? glm::normalize(*rows_[i + 1].orientation)
                           : glm::normalize(wigner_rotation(k.eta_a, k.n_a, k.d, k.n_w) * q_[i]);
  }
}

WorldlineSample Worldline::sample(double tau) const {
  if (!(tau >= tau_begin() && tau <= tau_end()))
    throw std::out_of_range("worldline sample at tau = " + fmt(tau) + " outside [" + fmt(tau_begin()) + ", " +
                            fmt(tau_end()) + "]");
  // The first row with tau_row > tau; the step is [i - 1, i].
  const auto it = std::upper_bound(rows_.begin(), rows_.end(), tau,
                                   [](double t, const WorldlineRow& r) { return t < r.tau; });
  const size_t i = it == rows_.end() ? rows_.size() - 1 : size_t(it - rows_.begin());
  const WorldlineRow& a = rows_[i - 1];
  const WorldlineRow& b = rows_[i];
  WorldlineSample out;
  out.tau = tau;
  if (tau == a.tau || tau == b.tau) {
    const bool at_a = tau == a.tau;
    const WorldlineRow& r = at_a ? a : b;
    out.event = r.event;
    out.velocity = Velocity::from_proper_velocity_vector(r.u);
    out.orientation = q_[at_a ? i - 1 : i];
    return out;
  }
  const Segment& g = seg_[i - 1];
  const double dtau = b.tau - a.tau;
  const double s = (tau - a.tau) / dtau;
  StepKinematics k;
  k.d = g.d;
  k.U_a = four_velocity_of(a.u);
  k.U_b = four_velocity_of(b.u);
  // Velocity on the geodesic of the hyperboloid: rapidity s d from u_a toward n_w.
  const double sd = sinhc(g.d);
  const double wa = (1.0 - s) * sinhc((1.0 - s) * g.d) / sd;
  const double wb = s * sinhc(s * g.d) / sd;
  out.velocity = Velocity::from_proper_velocity_vector(wa * a.u + wb * b.u);
  // Event: the exact integral plus the Hermite spread of the row mismatch.
  const FourVector I = integral(k, s);
  const double h = s * s * (3.0 - 2.0 * s);
  out.event.t = a.event.t + dtau * I.t + h * g.delta.t;
  out.event.x = a.event.x + dtau * I.x + h * g.delta.x;
  out.orientation = from_rows_ ? slerp_short(q_[i - 1], q_[i], s)
                               : glm::normalize(wigner_rotation(g.eta_a, g.n_a, s * g.d, g.n_w) * q_[i - 1]);
  return out;
}

} // namespace relray::relativity
