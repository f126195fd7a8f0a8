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
  // plain length needs no scaling (and no divisions).
  if (scale > 1e-100 && scale < 1e100) {
    const double len = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
    scale = 1.0;
    return len;
  }
  return glm::length(a / scale);
}

// The kernels. `n` is the unit direction of the boost that takes the input frame to the
// output frame's view (n for observer->world, -n for world->observer), and `d` the unit
// input direction. They return the output direction and
// k = exp(-eta) + sinh(eta) (1 - mu), mu = d.n, which is D for observer->world and 1/D
// for world->observer (docs/physics.md section 2).
struct Kernel {
  glm::dvec3 direction;
  double k;
};

// The common case, in plain doubles (the batch loop runs it in SIMD lanes):
//   h = 1 - mu = |d - n|^2 / 2 (no cancellation as mu -> 1), k = exp(-eta) + sinh(eta) h,
//   w = (d - mu n) + (exp(-eta) - cosh(eta) h) n, the output before its division by k
//   (|w| = k analytically), normalised directly: one square root and one division.
// (d - mu n is exact in its zero components along an axis-aligned n, which keeps the tiny
// perpendicular parts at high eta accurate; forming it as (d - n) + h n would not.)
// Valid (`fast` 1) where |d - n|^2 and |w|^2 are normal and far from overflow:
// |d - n| > 1e-140 and k < 1e150, which is every direction up to eta ~ 345 and, beyond,
// those with D < 1e150; elsewhere aberrate_scaled. (The lower test on |w|^2 = k^2 is
// implied: k >= 2 sqrt(e^-eta sinh(eta) h) ~ |d - n| > 1e-140. It stays as a guard.)
struct FastKernel {
  double ox, oy, oz, k, fast;
};
inline FastKernel aberrate_fast(double e, double sh, double ch, double nx, double ny, double nz, double x,
                                double y, double z) {
  const double mu = (x * nx + y * ny) + z * nz;
  const double px = x - mu * nx, py = y - mu * ny, pz = z - mu * nz;
  const double ax = x - nx, ay = y - ny, az = z - nz;
  const double len2 = (ax * ax + ay * ay) + az * az;
  const double h = 0.5 * len2;
  const double k = e + sh * h;
  const double par = e - ch * h;
  const double wx = px + par * nx, wy = py + par * ny, wz = pz + par * nz;
  const double ww = (wx * wx + wy * wy) + wz * wz;
  const double inv = 1.0 / std::sqrt(ww);
  // (Comparisons are false for NaN: such lanes are left to aberrate_scaled as well.)
  const double fast = (len2 > 1e-280 && ww > 1e-300 && ww < 1e300) ? 1.0 : 0.0;
  return {wx * inv, wy * inv, wz * inv, k, fast};
}

// The general case: the same formulas with scaled norms, finite and accurate up to
// eta ~ 700 (sqrt(sinh) and sqrt(cosh) keep the products from overflowing).
Kernel aberrate_scaled(double e, double sqsh, double sqch, const glm::dvec3& n, const glm::dvec3& d) {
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
    : rest_(v.at_rest()), n_(v.direction()), e_(std::exp(-v.rapidity())), sinh_(std::sinh(v.rapidity())),
      cosh_(std::cosh(v.rapidity())), sqrt_sinh_(std::sqrt(sinh_)), sqrt_cosh_(std::sqrt(cosh_)) {}

AberratedDirection Aberration::kernel(const glm::dvec3& n, const glm::dvec3& d) const {
  const FastKernel f = aberrate_fast(e_, sinh_, cosh_, n.x, n.y, n.z, d.x, d.y, d.z);
  if (f.fast == 1.0) return {glm::dvec3(f.ox, f.oy, f.oz), f.k};
  const Kernel r = aberrate_scaled(e_, sqrt_sinh_, sqrt_cosh_, n, d);
  return {r.direction, r.k};
}

AberratedDirection Aberration::to_world(const glm::dvec3& d_observer) const {
  if (rest_) return {d_observer, 1.0};
  return kernel(n_, d_observer);
}

// The batch forms: aberrate_fast over chunks of plain arrays, so that the loop runs in SIMD
// lanes (square roots and divisions included). `axes` null: the inputs are unit S'
// directions; else they are in the axes' coordinates, d' = normalize((f z + r x) + u y)
// (camera::Observer::to_frame's operations, in its order). Lanes outside the fast range
// are redone by aberrate_scaled, as kernel() would redo them: to_world's numbers, bit for
// bit.
namespace {

// The SIMD part of one chunk of the batch: in place, the rotation into S' (axes non-null),
// then aberrate_fast per lane into o*, k and fast. Compiled twice, for x86-64's baseline
// (SSE2: two double lanes) and for AVX2 (four), the one the CPU runs chosen at load time
// (GCC's target_clones). Both give the same bits: the same IEEE operations in the same
// order (square roots and divisions are correctly rounded, and no product is fused into
// an FMA: neither clone enables FMA, and -ffp-contract=off in CMakeLists.txt keeps it so
// in builds that would), so images do not depend on the machine.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void chunk_kernel(std::size_t m, double e, double sh, double ch, const glm::dvec3& n,
                  const Aberration::Axes* axes, double* __restrict dx, double* __restrict dy,
                  double* __restrict dz, double* __restrict ox, double* __restrict oy, double* __restrict oz,
                  double* __restrict kk, double* __restrict fast) {
  // (__restrict: the arrays are distinct, which lets the loops run in SIMD lanes.)
  const double nx = n.x, ny = n.y, nz = n.z;
  if (axes)
    for (std::size_t i = 0; i < m; ++i)
      axes->to_frame(dx[i], dy[i], dz[i], dx[i], dy[i], dz[i]);
  for (std::size_t i = 0; i < m; ++i) {
    const FastKernel f = aberrate_fast(e, sh, ch, nx, ny, nz, dx[i], dy[i], dz[i]);
    ox[i] = f.ox;
    oy[i] = f.oy;
    oz[i] = f.oz;
    kk[i] = f.k;
    fast[i] = f.fast;
  }
}

} // namespace

void Aberration::batch(std::span<const glm::dvec3> in, const Axes* axes, std::span<glm::dvec3> direction,
                       std::span<double> doppler) const {
  const size_t n = in.size();
  constexpr size_t kChunk = 64;
  for (size_t base = 0; base < n; base += kChunk) {
    const size_t m = std::min(kChunk, n - base);
    double dx[kChunk], dy[kChunk], dz[kChunk], ox[kChunk], oy[kChunk], oz[kChunk], kk[kChunk], fast[kChunk];
    for (size_t i = 0; i < m; ++i) {
      dx[i] = in[base + i].x;
      dy[i] = in[base + i].y;
      dz[i] = in[base + i].z;
    }
    chunk_kernel(m, e_, sinh_, cosh_, n_, axes, dx, dy, dz, ox, oy, oz, kk, fast);
    // (The range test is kept per lane in doubles, 1 or 0: mixing int lanes into the
    // double loop keeps GCC from vectorising it.)
    double ok = 1.0;
    for (size_t i = 0; i < m; ++i) {
      direction[base + i] = glm::dvec3(ox[i], oy[i], oz[i]);
      doppler[base + i] = kk[i];
      ok = std::min(ok, fast[i]);
    }
    if (ok == 1.0) continue;
    for (size_t i = 0; i < m; ++i) {
      if (fast[i] == 1.0) continue;
      const Kernel w = aberrate_scaled(e_, sqrt_sinh_, sqrt_cosh_, n_, glm::dvec3(dx[i], dy[i], dz[i]));
      direction[base + i] = w.direction;
      doppler[base + i] = w.k;
    }
  }
}

void Aberration::to_world(std::span<const glm::dvec3> d_observer, std::span<glm::dvec3> direction,
                          std::span<double> doppler) const {
  if (rest_) {
    for (size_t i = 0; i < d_observer.size(); ++i) {
      direction[i] = d_observer[i];
      doppler[i] = 1.0;
    }
    return;
  }
  batch(d_observer, nullptr, direction, doppler);
}

void Aberration::to_world(std::span<const glm::dvec3> local, const Axes& axes,
                          std::span<glm::dvec3> direction, std::span<double> doppler) const {
  if (rest_) { // the rotation alone
    for (size_t i = 0; i < local.size(); ++i) {
      glm::dvec3& d = direction[i];
      axes.to_frame(local[i].x, local[i].y, local[i].z, d.x, d.y, d.z);
      doppler[i] = 1.0;
    }
    return;
  }
  batch(local, &axes, direction, doppler);
}

AberratedDirection Aberration::to_observer(const glm::dvec3& d_world) const {
  if (rest_) return {d_world, 1.0};
  const AberratedDirection r = kernel(-n_, d_world);
  return {r.direction, 1.0 / r.doppler};
}

// k of the kernel alone: e^-eta + sinh(eta) |d - m|^2 / 2 (m = n or -n), as aberrate_fast
// computes it where that is in range, else through the scaled norm.
double Aberration::k_only(const glm::dvec3& m, const glm::dvec3& d) const {
  const glm::dvec3 a = d - m;
  const double len2 = (a.x * a.x + a.y * a.y) + a.z * a.z;
  const double k = e_ + sinh_ * (0.5 * len2);
  if (len2 > 1e-280 && k < 1e150) return k;
  double s = 0.0;
  const double len = scaled_norm(a, s);
  const double q = sqrt_sinh_ * (s * len); // as aberrate_scaled associates it: its D, bit for bit
  return e_ + 0.5 * q * q;
}

double Aberration::doppler_from_observer(const glm::dvec3& d_observer) const {
  if (rest_) return 1.0;
  return k_only(n_, d_observer);
}

double Aberration::doppler_from_world(const glm::dvec3& d_world) const {
  if (rest_) return 1.0;
  return 1.0 / k_only(-n_, d_world);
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
