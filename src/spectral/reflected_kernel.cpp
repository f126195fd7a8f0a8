// The per-hit reflectance kernel over ln D (reflected_kernel.h; docs/physics.md section 4).
#include "relray/spectral/reflected_kernel.h"

#include "relray/spectral/observed.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

namespace relray::spectral {

namespace {

constexpr double kStartStep = 0.05; // the first grid step in ln D, halved until the target holds

// The light part of the kernel, L'_j(D) = D^p L(lambda_j a(D)), at every node (P_cj =
// W_cj L'_j: observed.cpp's factor and values). Written into out[j]; false where a value, or
// a product with a weight, is not finite or is negative.
bool light_row(const SmoothSpectrum& s, const SpectralQuadrature& q, const relativity::Effects& fx, double D,
               std::vector<double>& args, std::vector<double>& values, double* out) {
  const std::size_t n = q.wavelengths_m().size();
  const SmoothTransform t = smooth_transform(D, fx);
  for (std::size_t j = 0; j < n; ++j)
    args[j] = q.wavelengths_m()[j] * t.arg_scale;
  s.sample(args, values);
  for (std::size_t j = 0; j < n; ++j) {
    const double v = t.factor * values[j];
    const glm::dvec3& w = q.weights()[j];
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(w[c] * v) || !(w[c] >= 0.0)) return false;
    if (!std::isfinite(v) || v < 0.0) return false;
    out[j] = v;
  }
  return true;
}

// The cubic Lagrange weights through u = -1, 0, 1, 2 at s in [0, 1].
void lagrange(double s, double w[4]) {
  const double sm1 = s - 1.0, sm2 = s - 2.0, sp1 = s + 1.0;
  w[0] = -s * sm1 * sm2 / 6.0;
  w[1] = sp1 * sm1 * sm2 / 2.0;
  w[2] = -sp1 * s * sm2 / 2.0;
  w[3] = sp1 * s * sm1 / 6.0;
}

} // namespace

std::unique_ptr<const ReflectedKernel> ReflectedKernel::build(const SpectrumPtr& s,
                                                              const SpectralQuadrature& q,
                                                              const relativity::Effects& fx, double d_lo,
                                                              double d_hi, double max_evaluations) {
  // Analytic spectra only: a breakpoint list, empty (tabulated rows are kinks in u).
  const std::optional<std::vector<double>> breaks = s->breakpoints_m();
  if (!breaks || !breaks->empty()) return nullptr;
  if (!(d_lo > 0.0 && d_lo <= d_hi) || !moderate_doppler(d_lo) || !moderate_doppler(d_hi)) return nullptr;
  const int n = q.size();
  std::unique_ptr<ReflectedKernel> k(new ReflectedKernel());
  k->n_ = n;
  k->d_lo_ = d_lo;
  k->d_hi_ = d_hi;
  k->doppler_ = fx.doppler;
  for (double l : q.wavelengths_m())
    k->lambda_nm_.push_back(l * 1e9);
  k->w_.resize(3 * std::size_t(n));
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < n; ++j)
      k->w_[std::size_t(c) * std::size_t(n) + std::size_t(j)] = q.weights()[std::size_t(j)][c];
  std::vector<double> args(static_cast<std::size_t>(n)), values(static_cast<std::size_t>(n));
  const std::size_t row = std::size_t(n);
  if (d_lo == d_hi) {
    // One Doppler factor (at rest, or a view across the motion): its exact kernel.
    k->rows_ = 1;
    k->p_.resize(row);
    if (!light_row(*s, q, fx, d_lo, args, values, k->p_.data())) return nullptr;
    k->bound_ = kRounding;
    return k;
  }
  const double u_a = std::log(d_lo), u_b = std::log(d_hi);
  k->u0_ = u_a;
  long intervals = std::max(2L, long(std::ceil((u_b - u_a) / kStartStep)));
  double evaluations = 0.0;
  std::vector<double> exact(row);
  std::vector<glm::dvec3> interp;
  for (;;) {
    const long rows = intervals + 3; // intervals + 1 points, one padding row at each end
    if (rows * long(row) > kMaxValues) return nullptr;
    evaluations += double(rows + 3 * intervals) * n;
    if (evaluations > max_evaluations) return nullptr;
    const double du = (u_b - u_a) / double(intervals);
    k->inv_du_ = 1.0 / du;
    k->rows_ = int(rows);
    k->p_.assign(std::size_t(rows) * row, 0.0);
    for (long r = 0; r < rows; ++r) {
      // The range's ends exactly (no exp/log round trip), the other rows on the grid.
      const double D = r == 1 ? d_lo : r == rows - 2 ? d_hi : std::exp(u_a + double(r - 1) * du);
      if (!moderate_doppler(D) || !light_row(*s, q, fx, D, args, values, &k->p_[std::size_t(r) * row]))
        return nullptr;
    }
    // The interpolation error of P_cj = W_cj L'_j, per node and component (as a hit forms
    // the products), at three points of every interval.
    double worst = 0.0;
    for (long i = 0; i < intervals && worst <= kTarget; ++i)
      for (double f : {0.25, 0.5, 0.75}) {
        const double D = std::exp(u_a + (double(i) + f) * du);
        if (!light_row(*s, q, fx, D, args, values, exact.data())) return nullptr;
        k->kernel(D, interp);
        for (int c = 0; c < 3; ++c) {
          const double* w = &k->w_[std::size_t(c) * row];
          double top = 0.0;
          for (std::size_t j = 0; j < row; ++j)
            top = std::max(top, w[j] * exact[j]);
          for (std::size_t j = 0; j < row; ++j) {
            const double e = w[j] * exact[j], a = interp[j][c];
            const double err =
                top > 0.0 ? std::abs(a - e) / std::max(e, kFloor * top) : (a == 0.0 ? 0.0 : INFINITY);
            worst = std::max(worst, err);
          }
        }
      }
    if (worst <= kTarget) {
      k->measured_ = worst;
      k->bound_ = 2.0 * worst + kRounding;
      return k;
    }
    intervals *= 2;
  }
}

int ReflectedKernel::weights(double D, double w[4]) const {
  if (rows_ == 1) {
    w[0] = 1.0;
    w[1] = w[2] = w[3] = 0.0;
    return 0;
  }
  const double pos = (std::log(D) - u0_) * inv_du_;
  const int k = std::clamp(int(std::floor(pos)), 0, rows_ - 4);
  lagrange(pos - double(k), w);
  return k; // rows k .. k + 3 are the grid points k - 1 .. k + 2
}

void ReflectedKernel::kernel(double D, std::vector<glm::dvec3>& out) const {
  double w[4];
  const int k = weights(D, w);
  const std::size_t n = std::size_t(n_);
  out.assign(n, glm::dvec3(0.0));
  const int used = rows_ == 1 ? 1 : 4;
  for (std::size_t j = 0; j < n; ++j) {
    // As hit_chunk associates it: the four rows' sum, then the weight W_cj.
    double l = 0.0;
    for (int m = 0; m < used; ++m)
      l += w[m] * p_[std::size_t(k + m) * n + j];
    for (int c = 0; c < 3; ++c)
      out[j][c] = w_[std::size_t(c) * n + j] * l;
  }
}

namespace {

// One chunk of at most kChunk nodes of a hit's sum, added into four lanes of partial sums
// per component (lane l takes the nodes j = l mod 4: a fixed order, so the result does not
// depend on the vector width). Plain loops over arrays, so that they run in SIMD lanes:
// compiled for x86-64's baseline (SSE2), for AVX2 and for AVX-512F (8 lanes: a hit's sqrt
// and division per node are most of its cost), chosen at load time, with the same bits
// (the same IEEE operations in the same order, no FMA: CMakeLists.txt's -ffp-contract=off;
// as relativity/aberration.cpp's batch). The sigmoid S(x) = 1 - t(|x|)
// for x >= 0 and t(|x|) for x < 0, t(a) = 1 / (2 h (h + a)) with h = sqrt(1 + a^2): no
// cancellation where S is small, and S -> 0 or 1 (not NaN) where a^2 overflows. Per node
// the light part L'_j is interpolated once (four rows), multiplied by rho_j, and then by
// the three weights W_cj: 8 multiplies and 7 loads per node, not 15 and 12 as with a
// table per component. Chunks of 128 nodes: the usual 96 in one call (a call and its
// set-up per hit, not two; the lanes' order is the same for any chunk size that is a
// multiple of 4, so the same bits).
constexpr std::size_t kChunk = 128;
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void hit_chunk(std::size_t m, const double* __restrict lambda, double arg, double c0, double c1, double c2,
               const double* __restrict w, const double* __restrict r0, const double* __restrict r1,
               const double* __restrict r2, const double* __restrict r3, const double* __restrict wx,
               const double* __restrict wy, const double* __restrict wz, double* __restrict sx,
               double* __restrict sy, double* __restrict sz) {
  double vx[kChunk], vy[kChunk], vz[kChunk];
  const double w0 = w[0], w1 = w[1], w2 = w[2], w3 = w[3];
  // One loop for the sigmoid and the products (not one storing rho for the next): the
  // products' multiplies and loads run while the node's sqrt and division are in flight.
  for (std::size_t i = 0; i < m; ++i) {
    const double mu = lambda[i] * arg;
    const double x = (c0 * mu + c1) * mu + c2;
    const double a = std::abs(x);
    const double h = std::sqrt(1.0 + a * a);
    const double t = 0.5 / (h * (h + a));
    // S = 1 - t for x >= 0, t for x < 0, as a bitwise select on x's sign: GCC vectorises
    // neither `x >= 0 ? 1 - t : t` nor its arithmetic forms under -ftrapping-math (it will
    // not speculate 1 - t), and a branch on a sign that flips within a hit mispredicts.
    // (x = -0 gives t = 1 - t = 1/2.)
    const std::uint64_t neg = std::uint64_t(std::int64_t(std::bit_cast<std::uint64_t>(x)) >> 63);
    const double rho = std::bit_cast<double>((std::bit_cast<std::uint64_t>(t) & neg) |
                                             (std::bit_cast<std::uint64_t>(1.0 - t) & ~neg));
    const double v = rho * (((w0 * r0[i] + w1 * r1[i]) + w2 * r2[i]) + w3 * r3[i]);
    vx[i] = wx[i] * v;
    vy[i] = wy[i] * v;
    vz[i] = wz[i] * v;
  }
  std::size_t i = 0;
  for (; i + 4 <= m; i += 4)
    for (std::size_t l = 0; l < 4; ++l) {
      sx[l] += vx[i + l];
      sy[l] += vy[i + l];
      sz[l] += vz[i + l];
    }
  for (std::size_t l = 0; i < m; ++i, ++l) {
    sx[l] += vx[i];
    sy[l] += vy[i];
    sz[l] += vz[i];
  }
}

} // namespace

glm::dvec3 ReflectedKernel::xyz(const SigmoidPolynomial& rho, double D) const {
  double w[4];
  const int k = weights(D, w);
  return sum(rho, D, k, w);
}

void ReflectedKernel::xyz(std::span<const SigmoidPolynomial> rho, std::span<const double> D,
                          std::span<glm::dvec3> out) const {
  constexpr std::size_t kRun = 64;
  int k[kRun];
  double w[kRun][4];
  for (std::size_t b = 0; b < D.size(); b += kRun) {
    const std::size_t m = std::min(kRun, D.size() - b);
    for (std::size_t i = 0; i < m; ++i)
      k[i] = covers(D[b + i]) ? weights(D[b + i], w[i]) : -1;
    for (std::size_t i = 0; i < m; ++i)
      out[b + i] = k[i] >= 0 ? sum(rho[b + i], D[b + i], k[i], w[i])
                             : glm::dvec3(std::numeric_limits<double>::quiet_NaN());
  }
}

glm::dvec3 ReflectedKernel::sum(const SigmoidPolynomial& rho, double D, int k, const double w[4]) const {
  const std::size_t n = std::size_t(n_), row = n;
  // A single row: the same loop with rows 1-3 weighted 0 would read past it.
  const double* r0 = &p_[std::size_t(k) * row];
  const double* r1 = rows_ == 1 ? r0 : r0 + row;
  const double* r2 = rows_ == 1 ? r0 : r0 + 2 * row;
  const double* r3 = rows_ == 1 ? r0 : r0 + 3 * row;
  const double* wx = w_.data();
  const double arg = doppler_ ? 1.0 / D : 1.0;
  double sx[4] = {0.0, 0.0, 0.0, 0.0}, sy[4] = {0.0, 0.0, 0.0, 0.0}, sz[4] = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t j = 0; j < n; j += kChunk)
    hit_chunk(std::min(kChunk, n - j), lambda_nm_.data() + j, arg, rho.c0, rho.c1, rho.c2, w, r0 + j, r1 + j,
              r2 + j, r3 + j, wx + j, wx + n + j, wx + 2 * n + j, sx, sy, sz);
  return {(sx[0] + sx[1]) + (sx[2] + sx[3]), (sy[0] + sy[1]) + (sy[2] + sy[3]),
          (sz[0] + sz[1]) + (sz[2] + sz[3])};
}

std::string ReflectedKernel::method() const {
  std::ostringstream s;
  s.precision(3);
  s << "per-hit reflectance: ln D kernel table (" << rows_ << " rows x " << n_ << " nodes over D in ["
    << d_lo_ << ", " << d_hi_ << "], interpolation error <= " << bound_ << ")";
  return s.str();
}

} // namespace relray::spectral
