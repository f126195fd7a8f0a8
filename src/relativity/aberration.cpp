#include "relray/relativity/aberration.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace relray::relativity {

namespace {

// |a| without overflow or underflow of the squares (hypot-style scaling). Needed because
// at large eta the perpendicular parts of world directions are ~1/cosh(eta), whose
// squares underflow.
double scaled_norm(const glm::dvec3& a, double& scale) {
  scale = std::max({std::abs(a.x), std::abs(a.y), std::abs(a.z)});
  if (scale == 0.0) return 0.0;
  return glm::length(a / scale);
}

// The shared kernel. `n` is the unit direction of the boost that takes the input frame
// to the output frame's view (n for observer->world, -n for world->observer), and `d`
// the unit input direction. Returns the output direction and
// k = exp(-eta) + sinh(eta) (1 - mu), mu = d.n, which is D for observer->world and 1/D
// for world->observer (PHYSICS.md section 2).
struct Kernel {
  glm::dvec3 direction;
  double k;
};

Kernel aberrate(double eta, const glm::dvec3& n, const glm::dvec3& d) {
  const double mu = glm::dot(d, n);
  const glm::dvec3 perp = d - mu * n;
  // 1 - mu = |d - n|^2 / 2, stable as mu -> 1. Multiply by sinh / cosh through the
  // square roots so that neither the square nor the product under/overflows at eta ~ 700.
  double s = 0.0;
  const double len = scaled_norm(d - n, s); // |d - n| = s * len
  const double sh = std::sinh(eta);
  const double ch = std::cosh(eta);
  const double e = std::exp(-eta);
  const double a = s * len;
  // sinh(eta) (1 - mu) and cosh(eta) (1 - mu), each as 0.5 * (sqrt(f) |d - n|)^2.
  const double sqsh = std::sqrt(sh) * a;
  const double sqch = std::sqrt(ch) * a;
  const double sh_omm = 0.5 * sqsh * sqsh;
  const double ch_omm = 0.5 * sqch * sqch;
  const double k = e + sh_omm;
  // gamma (mu - beta) = gamma (1 - beta) - gamma (1 - mu) = exp(-eta) - cosh(eta) (1 - mu).
  const double par = e - ch_omm;
  glm::dvec3 out = (perp + par * n) / k;
  // Unit analytically; renormalise only to remove rounding.
  double so = 0.0;
  const double lo = scaled_norm(out, so);
  out = (out / so) / lo;
  return {out, k};
}

} // namespace

AberratedDirection observer_to_world(const Velocity& v, const glm::dvec3& d_observer) {
  if (v.at_rest()) return {d_observer, 1.0};
  const Kernel r = aberrate(v.rapidity(), v.direction(), d_observer);
  return {r.direction, r.k};
}

AberratedDirection world_to_observer(const Velocity& v, const glm::dvec3& d_world) {
  if (v.at_rest()) return {d_world, 1.0};
  const Kernel r = aberrate(v.rapidity(), -v.direction(), d_world);
  return {r.direction, 1.0 / r.k};
}

double doppler_from_observer(const Velocity& v, const glm::dvec3& d_observer) {
  if (v.at_rest()) return 1.0;
  double s = 0.0;
  const double len = scaled_norm(d_observer - v.direction(), s);
  const double q = std::sqrt(std::sinh(v.rapidity())) * s * len;
  return std::exp(-v.rapidity()) + 0.5 * q * q;
}

double doppler_from_world(const Velocity& v, const glm::dvec3& d_world) {
  if (v.at_rest()) return 1.0;
  double s = 0.0;
  const double len = scaled_norm(d_world + v.direction(), s);
  const double q = std::sqrt(std::sinh(v.rapidity())) * s * len;
  return 1.0 / (std::exp(-v.rapidity()) + 0.5 * q * q);
}

} // namespace relray::relativity
