#include "relray/spectral/blackbody.h"

#include "relray/spectral/constants.h"

#include <cmath>

namespace relray::spectral {

double planck_radiance(double lambda_m, double temperature_K) {
  if (!(lambda_m > 0.0) || !(temperature_K > 0.0)) return 0.0;
  const double x = kPlanck * kLightSpeed / (lambda_m * kBoltzmann * temperature_K);
  // exp(700) ~ 1e304; beyond it the radiance is below any representable value of
  // interest and expm1 would overflow to inf, so return the limit 0 explicitly.
  if (x > 700.0) return 0.0;
  // Deep in the Rayleigh-Jeans limit expm1(x) = x; switch before x could become subnormal
  // (flushed to zero when a render thread runs with DAZ set).
  if (x < 1e-150) return rayleigh_jeans_radiance(lambda_m, temperature_K);
  const double l2 = lambda_m * lambda_m;
  const double l5 = l2 * l2 * lambda_m;
  return 2.0 * kPlanck * kLightSpeed * kLightSpeed / (l5 * std::expm1(x));
}

double rayleigh_jeans_radiance(double lambda_m, double temperature_K) {
  if (!(lambda_m > 0.0) || !(temperature_K > 0.0)) return 0.0;
  const double l2 = lambda_m * lambda_m;
  return 2.0 * kLightSpeed * kBoltzmann * temperature_K / (l2 * l2);
}

} // namespace relray::spectral
