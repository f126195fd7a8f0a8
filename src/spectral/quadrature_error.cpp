#include "relray/spectral/quadrature_error.h"

#include "relray/spectral/observed.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/exponential.hpp>

namespace relray::spectral {

namespace {
// Sums compared as plain numbers when their largest component lies in this range (far
// from double's ends, where subnormals lose digits and sums overflow); in logarithms
// outside it.
constexpr double kPlainLo = 1e-250, kPlainHi = 1e300;
} // namespace

std::vector<double> doppler_probes(double rapidity, const relativity::Effects& fx, int count) {
  std::vector<double> d{1.0};
  if (!fx.doppler || !(rapidity > 0.0) || count < 2) return d;
  for (int i = 0; i < count; ++i)
    d.push_back(std::exp(-rapidity + 2.0 * rapidity * double(i) / double(count - 1)));
  return d;
}

std::vector<double> doppler_probes(double d_lo, double d_hi, const relativity::Effects& fx, int count) {
  std::vector<double> d{1.0};
  if (!fx.doppler || !(d_lo > 0.0) || !(d_hi >= d_lo) || count < 2) return d;
  const double a = std::log(d_lo), b = std::log(d_hi);
  for (int i = 0; i < count; ++i)
    d.push_back(std::exp(a + (b - a) * double(i) / double(count - 1)));
  return d;
}

namespace {

// What |Q_N - Q_M| cannot see: the error the piecewise-linear interpolant makes across the
// breakpoints of a spectrum that is not smooth there (a table's rows, its ends under zero
// extrapolation). Per breakpoint b (world), observed at lambda'_b = b / arg_scale inside
// the node interval [l_j, l_j + h]:
//   a jump J of L' = factor x (L(b+) - L(b-)): the interpolant's ramp against the step
//     differs by at most |J| over the interval, whose integral against cmf is at most
//     h/2 |J| max cmf (the signed error (l_j + h - lambda'_b) - h/2 lies in [-h/2, h/2]);
//   a kink, a change Ds of the slope of L' (factor x (L'(b+) - L'(b-)) x arg_scale): the
//     interpolant is off by at most |Ds| h / 4, its integral at most |Ds| h^2 / 8 max cmf.
// The node weights carry h cmf K_m (quadrature.h), so h max cmf K_m is bounded by the
// larger weight of the interval's two nodes times 2 (an end node's weight is halved).
// Returns the bound per channel (absolute, like the XYZ).
glm::dvec3 breakpoint_bound(const SmoothSpectrum& s, const std::vector<double>& breaks, double D,
                            const relativity::Effects& fx, const SpectralQuadrature& q) {
  const SmoothTransform t = smooth_transform(D, fx);
  const std::vector<double>& nodes = q.wavelengths_m();
  const std::vector<glm::dvec3>& w = q.weights();
  const std::size_t n = nodes.size();
  glm::dvec3 bound(0.0), kinks(0.0);
  if (n < 2 || !(t.factor > 0.0) || !std::isfinite(t.factor)) return bound;
  const double h = nodes[1] - nodes[0];
  for (std::size_t k = 0; k < breaks.size(); ++k) {
    const double b = breaks[k];
    const double lo = b / t.arg_scale; // observed wavelength of the breakpoint
    if (!(lo >= nodes.front() && lo <= nodes.back())) continue;
    std::size_t j = std::min(n - 2, std::size_t((lo - nodes.front()) / h));
    glm::dvec3 cmf_h = 2.0 * glm::max(w[j], w[j + 1]); // >= h cmf K_m over the interval
    // The jump, from values a hair either side; the slopes from a quarter of the distance
    // to the neighbouring breakpoints (the table's own linear pieces).
    const double eps = b * 1e-12;
    const double jump = std::abs(s.value(b + eps) - s.value(b - eps));
    double gap = b;
    if (k > 0) gap = std::min(gap, b - breaks[k - 1]);
    if (k + 1 < breaks.size()) gap = std::min(gap, breaks[k + 1] - b);
    const double d = 0.25 * gap;
    double kink = 0.0;
    if (d > 4.0 * eps) {
      const double left = (s.value(b - eps) - s.value(b - d)) / (d - eps);
      const double right = (s.value(b + d) - s.value(b + eps)) / (d - eps);
      kink = std::abs(right - left) * t.arg_scale; // d/dlambda' of L(lambda' arg_scale)
    }
    // cmf_h carries the interval's h: h/2 |J| max cmf and |Ds| h^2 / 8 max cmf.
    const glm::dvec3 j_term = t.factor * 0.5 * jump * cmf_h, k_term = t.factor * 0.125 * h * kink * cmf_h;
    if (std::isfinite(j_term.x + j_term.y + j_term.z)) bound += j_term;
    if (std::isfinite(k_term.x + k_term.y + k_term.z)) kinks += k_term * k_term;
  }
  // Jumps add up (a few, each at its worst); the many kinks of a table (a row every few nm)
  // each reach their worst only where the kink sits mid-interval, and their signs follow
  // the curvature: they are combined in quadrature, on top of |Q_N - Q_M|, which sees the
  // h^2 error they make together (tested against brute-force integrals).
  return bound + glm::sqrt(kinks);
}

} // namespace

QuadratureError quadrature_error(const SmoothSpectrum& s, const SpectralQuadrature& q,
                                 const SpectralQuadrature& half, const std::vector<double>& probes,
                                 const relativity::Effects& fx) {
  QuadratureError e;
  const std::optional<std::vector<double>> breaks = s.breakpoints_m();
  for (double D : probes) {
    const glm::dvec3 a = observed_xyz(s, D, fx, q);
    const double scale = std::max({std::abs(a.x), std::abs(a.y), std::abs(a.z)});
    double err = 0.0;
    if (scale >= kPlainLo && scale < kPlainHi) {
      const glm::dvec3 b = observed_xyz(s, D, fx, half);
      glm::dvec3 diff = glm::abs(a - b);
      // Breakpoints (tables): the halving difference can miss a jump's error, which depends
      // on where the jump falls between nodes, not on h^2; the interpolant's own bound there
      // is added (breakpoint_bound).
      if (breaks && !breaks->empty() && moderate_doppler(D)) diff += breakpoint_bound(s, *breaks, D, fx, q);
      err = std::max({diff.x, diff.y, diff.z}) / scale;
    } else {
      // Values beyond (or near the ends of) double's range: a cold light's Wien tail per
      // unit scale (e^-17333 at 1 K), or a light held at a logarithmic scale seen
      // blue-shifted (1e7537 cd/m^2: a pixel holds its colour, scaled to fit). The same
      // relative difference, from the logarithms (observed_log_xyz), relative to the
      // largest component as above; skipped only where there is no light at all. (The
      // breakpoint bound, formed from plain values, is not added here: the spectra this
      // meets are Planck's, which have no breakpoints.)
      const glm::dvec3 la = observed_log_xyz(s, D, fx, q), lb = observed_log_xyz(s, D, fx, half);
      const double top = std::max({la.x, la.y, la.z});
      if (!std::isfinite(top)) continue;
      for (int c = 0; c < 3; ++c)
        err = std::max(err, std::abs(std::exp(la[c] - top) - std::exp(lb[c] - top)));
    }
    if (!std::isfinite(err)) continue;
    if (err > e.relative) e = {err, D};
  }
  return e;
}

} // namespace relray::spectral
