#include "relray/relativity/velocity.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <sstream>

namespace relray::relativity {

namespace {
std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
} // namespace

glm::dvec3 unit_direction(const glm::dvec3& v, const std::string& what) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    throw VelocityError(what + " must be finite");
  // Scale first so that tiny or huge (but finite) inputs normalise without under/overflow.
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (m == 0.0) throw VelocityError(what + " must not be the zero vector");
  const glm::dvec3 s = v / m;
  return s / glm::length(s);
}

Velocity Velocity::from_rapidity(double eta, const glm::dvec3& direction) {
  if (!std::isfinite(eta)) throw VelocityError("rapidity must be finite, got " + fmt(eta));
  if (eta < 0.0)
    throw VelocityError("rapidity must be >= 0 (reverse the direction instead), got " + fmt(eta));
  // sinh and cosh overflow just above 710; keep a margin so that products stay finite.
  if (eta > 700.0)
    throw VelocityError("rapidity must be <= 700 (cosh overflows double above ~710), got " + fmt(eta));
  if (eta == 0.0) {
    // At rest the direction is irrelevant; accept a zero vector but still reject NaN.
    const bool zero = direction == glm::dvec3(0.0);
    return zero ? Velocity() : Velocity(0.0, unit_direction(direction, "velocity direction"));
  }
  return Velocity(eta, unit_direction(direction, "velocity direction"));
}

Velocity Velocity::from_beta(double beta, const glm::dvec3& direction) {
  if (!std::isfinite(beta)) throw VelocityError("beta must be finite, got " + fmt(beta));
  if (beta < 0.0) throw VelocityError("beta must be >= 0 (reverse the direction instead), got " + fmt(beta));
  if (beta >= 1.0)
    throw VelocityError("beta must be < 1 (the speed of light is not reachable), got " + fmt(beta));
  // atanh is accurate for beta close to 1 because 1 - beta of a double is exact.
  return from_rapidity(std::atanh(beta), direction);
}

Velocity Velocity::from_gamma(double gamma, const glm::dvec3& direction) {
  if (!std::isfinite(gamma)) throw VelocityError("gamma must be finite, got " + fmt(gamma));
  if (gamma < 1.0) throw VelocityError("gamma must be >= 1, got " + fmt(gamma));
  // acosh(g) = log(g + sqrt((g - 1)(g + 1))); log1p keeps small eta accurate.
  // For huge gamma, acosh(g) = log(2 g) - 1/(4 g^2) + ...; the product below would overflow.
  if (gamma > 1e8) return from_rapidity(std::log(gamma) + std::log(2.0), direction);
  const double gm1 = gamma - 1.0; // exact for gamma in [1, 2] (Sterbenz)
  const double eta = std::log1p(gm1 + std::sqrt(gm1 * (gamma + 1.0)));
  return from_rapidity(eta, direction);
}

Velocity Velocity::from_proper_velocity(double u, const glm::dvec3& direction) {
  if (!std::isfinite(u)) throw VelocityError("proper velocity must be finite, got " + fmt(u));
  if (u < 0.0)
    throw VelocityError("proper velocity must be >= 0 (reverse the direction instead), got " + fmt(u));
  return from_rapidity(std::asinh(u), direction);
}

Velocity Velocity::from_proper_velocity_vector(const glm::dvec3& u) {
  if (!std::isfinite(u.x) || !std::isfinite(u.y) || !std::isfinite(u.z))
    throw VelocityError("proper velocity must be finite");
  const double m = std::max({std::abs(u.x), std::abs(u.y), std::abs(u.z)});
  if (m == 0.0) return Velocity();
  const glm::dvec3 s = u / m;
  return from_proper_velocity(m * glm::length(s), s);
}

double Velocity::beta() const { return std::tanh(eta_); }
double Velocity::gamma() const { return std::cosh(eta_); }
double Velocity::gamma_beta() const { return std::sinh(eta_); }
double Velocity::one_minus_beta() const { return std::exp(-eta_) / std::cosh(eta_); }
glm::dvec3 Velocity::beta_vector() const { return beta() * n_; }
glm::dvec3 Velocity::proper_velocity() const { return gamma_beta() * n_; }

} // namespace relray::relativity
