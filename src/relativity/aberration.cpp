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
  // Components within 1e-100..1e100: the squares neither under- nor overflow, so the
  // plain length needs no scaling (and no divisions: this runs twice per primary ray).
  if (scale > 1e-100 && scale < 1e100) {
    const double len = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
    scale = 1.0;
    return len;
  }
  return glm::length(a / scale);
}

// The shared kernel. `n` is the unit direction of the boost that takes the input frame
// to the output frame's view (n for observer->world, -n for world->observer), and `d`
// the unit input direction. Returns the output direction and
// k = exp(-eta) + sinh(eta) (1 - mu), mu = d.n, which is D for observer->world and 1/D
// for world->observer (docs/physics.md section 2).
struct Kernel {
  glm::dvec3 direction;
  double k;
};

// e = exp(-eta); sqsh, sqch = sqrt(sinh eta), sqrt(cosh eta), precomputed per velocity.
Kernel aberrate(double e, double sqsh, double sqch, const glm::dvec3& n, const glm::dvec3& d) {
  const double mu = glm::dot(d, n);
  const glm::dvec3 perp = d - mu * n;
  // 1 - mu = |d - n|^2 / 2, stable as mu -> 1. Multiply by sinh / cosh through the
  // square roots so that neither the square nor the product under/overflows at eta ~ 700.
  double s = 0.0;
  const double len = scaled_norm(d - n, s);
  const double a = s * len; // |d - n|
  const double qs = sqsh * a, qc = sqch * a;
  const double sh_omm = 0.5 * qs * qs; // sinh(eta) (1 - mu)
  const double ch_omm = 0.5 * qc * qc; // cosh(eta) (1 - mu)
  const double k = e + sh_omm;
  // gamma (mu - beta) = gamma (1 - beta) - gamma (1 - mu) = exp(-eta) - cosh(eta) (1 - mu).
  const double par = e - ch_omm;
  // (1/k overflows for k below ~1e-308, which e^-eta reaches at eta ~ 709: divide there.)
  glm::dvec3 out = k > 1e-300 ? (perp + par * n) * (1.0 / k) : (perp + par * n) / k;
  // Unit analytically; renormalise only to remove rounding.
  double so = 0.0;
  const double lo = scaled_norm(out, so);
  out = so == 1.0 ? out * (1.0 / lo) : (out / so) / lo;
  return {out, k};
}

} // namespace

Aberration::Aberration(const Velocity& v)
    : rest_(v.at_rest()), n_(v.direction()), e_(std::exp(-v.rapidity())),
      sqrt_sinh_(std::sqrt(std::sinh(v.rapidity()))), sqrt_cosh_(std::sqrt(std::cosh(v.rapidity()))) {}

AberratedDirection Aberration::to_world(const glm::dvec3& d_observer) const {
  if (rest_) return {d_observer, 1.0};
  const Kernel r = aberrate(e_, sqrt_sinh_, sqrt_cosh_, n_, d_observer);
  return {r.direction, r.k};
}

void Aberration::to_world(std::span<const glm::dvec3> d_observer, std::span<glm::dvec3> direction,
                          std::span<double> doppler) const {
  const size_t n = d_observer.size();
  if (rest_) {
    for (size_t i = 0; i < n; ++i) {
      direction[i] = d_observer[i];
      doppler[i] = 1.0;
    }
    return;
  }
  // aberrate() with scaled_norm's common branch (scale 1) and k > 1e-300, in the same
  // operations in the same order, so the results are its own; lanes outside that range
  // are redone by aberrate() itself below. In chunks of plain arrays, so that the loop
  // runs in SIMD lanes (square roots and divisions included).
  const double nx = n_.x, ny = n_.y, nz = n_.z;
  const double e = e_, sqsh = sqrt_sinh_, sqch = sqrt_cosh_;
  constexpr size_t kChunk = 64;
  // (The range test is kept per lane in doubles, 1 or 0: mixing int lanes into the
  // double loop keeps GCC from vectorising it.)
  bool all_fast = true;
  for (size_t base = 0; base < n; base += kChunk) {
    const size_t m = std::min(kChunk, n - base);
    double dx[kChunk], dy[kChunk], dz[kChunk], ox[kChunk], oy[kChunk], oz[kChunk], kk[kChunk], fast[kChunk];
    for (size_t i = 0; i < m; ++i) {
      dx[i] = d_observer[base + i].x;
      dy[i] = d_observer[base + i].y;
      dz[i] = d_observer[base + i].z;
    }
    for (size_t i = 0; i < m; ++i) {
      const double x = dx[i], y = dy[i], z = dz[i];
      const double mu = (x * nx + y * ny) + z * nz;
      const double px = x - mu * nx, py = y - mu * ny, pz = z - mu * nz;
      const double ax = x - nx, ay = y - ny, az = z - nz;
      const double sdn = std::max(std::max(std::abs(ax), std::abs(ay)), std::abs(az));
      const double len = std::sqrt(ax * ax + ay * ay + az * az);
      const double qs = sqsh * len, qc = sqch * len;
      const double k = e + 0.5 * qs * qs;
      const double par = e - 0.5 * qc * qc;
      const double inv_k = 1.0 / k;
      const double wx = (px + par * nx) * inv_k, wy = (py + par * ny) * inv_k, wz = (pz + par * nz) * inv_k;
      const double so = std::max(std::max(std::abs(wx), std::abs(wy)), std::abs(wz));
      const double inv_lo = 1.0 / std::sqrt(wx * wx + wy * wy + wz * wz);
      ox[i] = wx * inv_lo;
      oy[i] = wy * inv_lo;
      oz[i] = wz * inv_lo;
      kk[i] = k;
      fast[i] = (sdn > 1e-100 && sdn < 1e100 && k > 1e-300 && so > 1e-100 && so < 1e100) ? 1.0 : 0.0;
    }
    double ok = 1.0;
    for (size_t i = 0; i < m; ++i) {
      direction[base + i] = glm::dvec3(ox[i], oy[i], oz[i]);
      doppler[base + i] = kk[i];
      ok = std::min(ok, fast[i]);
    }
    all_fast = all_fast && ok == 1.0;
  }
  if (all_fast) return;
  for (size_t i = 0; i < n; ++i) {
    const Kernel r = aberrate(e_, sqrt_sinh_, sqrt_cosh_, n_, d_observer[i]);
    direction[i] = r.direction;
    doppler[i] = r.k;
  }
}

AberratedDirection Aberration::to_observer(const glm::dvec3& d_world) const {
  if (rest_) return {d_world, 1.0};
  const Kernel r = aberrate(e_, sqrt_sinh_, sqrt_cosh_, -n_, d_world);
  return {r.direction, 1.0 / r.k};
}

double Aberration::doppler_from_observer(const glm::dvec3& d_observer) const {
  if (rest_) return 1.0;
  double s = 0.0;
  const double q = sqrt_sinh_ * scaled_norm(d_observer - n_, s) * s;
  return e_ + 0.5 * q * q;
}

double Aberration::doppler_from_world(const glm::dvec3& d_world) const {
  if (rest_) return 1.0;
  double s = 0.0;
  const double q = sqrt_sinh_ * scaled_norm(d_world + n_, s) * s;
  return 1.0 / (e_ + 0.5 * q * q);
}

AberratedDirection observer_to_world(const Velocity& v, const glm::dvec3& d_observer) {
  return Aberration(v).to_world(d_observer);
}

AberratedDirection world_to_observer(const Velocity& v, const glm::dvec3& d_world) {
  return Aberration(v).to_observer(d_world);
}

double doppler_from_observer(const Velocity& v, const glm::dvec3& d_observer) {
  return Aberration(v).doppler_from_observer(d_observer);
}

double doppler_from_world(const Velocity& v, const glm::dvec3& d_world) {
  return Aberration(v).doppler_from_world(d_world);
}

} // namespace relray::relativity
