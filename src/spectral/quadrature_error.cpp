#include "relray/spectral/quadrature_error.h"

#include "relray/spectral/observed.h"

#include <algorithm>
#include <cmath>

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

QuadratureError quadrature_error(const SmoothSpectrum& s, const SpectralQuadrature& q,
                                 const SpectralQuadrature& half, const std::vector<double>& probes,
                                 const relativity::Effects& fx) {
  QuadratureError e;
  for (double D : probes) {
    const glm::dvec3 a = observed_xyz(s, D, fx, q);
    const double scale = std::max({std::abs(a.x), std::abs(a.y), std::abs(a.z)});
    double err = 0.0;
    if (scale >= kPlainLo && scale < kPlainHi) {
      const glm::dvec3 b = observed_xyz(s, D, fx, half);
      err = std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)}) / scale;
    } else {
      // Values beyond (or near the ends of) double's range: a cold light's Wien tail per
      // unit scale (e^-25900 at 1 K), or a light held at a logarithmic scale seen blue-shifted
      // (1e7537 cd/m^2: a pixel holds its colour, scaled to fit). The same relative
      // difference, from the logarithms (observed_log_xyz), relative to the largest
      // component as above; skipped only where there is no light at all.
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
