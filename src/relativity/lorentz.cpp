#include "relray/relativity/lorentz.h"

#include <cmath>
#include <glm/geometric.hpp>

namespace relray::relativity {

double minkowski_dot(const FourVector& a, const FourVector& b) { return -a.t * b.t + glm::dot(a.x, b.x); }

namespace {
// Boost by rapidity `eta` along unit `n`; eta < 0 boosts the other way.
FourVector boost(double eta, const glm::dvec3& n, const FourVector& a) {
  const double ch = std::cosh(eta);
  const double sh = std::sinh(eta);
  const double par = glm::dot(n, a.x);
  const glm::dvec3 perp = a.x - par * n;
  FourVector r;
  r.t = ch * a.t - sh * par;
  r.x = perp + (ch * par - sh * a.t) * n;
  return r;
}
} // namespace

FourVector boost_to_observer(const Velocity& v, const FourVector& world) {
  if (v.at_rest()) return world;
  return boost(v.rapidity(), v.direction(), world);
}

FourVector boost_to_world(const Velocity& v, const FourVector& observer) {
  if (v.at_rest()) return observer;
  return boost(-v.rapidity(), v.direction(), observer);
}

FourVector four_velocity(const Velocity& v) {
  return FourVector{std::cosh(v.rapidity()), std::sinh(v.rapidity()) * v.direction()};
}

} // namespace relray::relativity
