#include "relray/spectral/quadrature_error.h"

#include "relray/spectral/observed.h"

#include <algorithm>
#include <cmath>

namespace relray::spectral {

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
    if (!(scale > 0.0) || !(scale < 1e300)) continue;
    const glm::dvec3 b = observed_xyz(s, D, fx, half);
    const double err = std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)}) / scale;
    if (!std::isfinite(err)) continue;
    if (err > e.relative) e = {err, D};
  }
  return e;
}

} // namespace relray::spectral
