#include "relray/spectral/blackbody.h"

#include "relray/spectral/constants.h"

#include <cmath>
#include <limits>

namespace relray::spectral {

double planck_radiance(double lambda_m, double temperature_K) {
  if (!(lambda_m > 0.0) || !(temperature_K > 0.0)) return 0.0;
  const double x = kPlanck * kLightSpeed / (lambda_m * kBoltzmann * temperature_K);
  // exp(700) ~ 1e304; beyond it the radiance is below any representable value of
  // interest and expm1 would overflow to inf, so return the limit 0 explicitly.
  if (x > 700.0) return 0.0;
  // For x < 1 use the identical form B = RJ * x / expm1(x): lambda^5 would overflow for
  // the astronomically long wavelengths a strong blueshift evaluates (lambda'/D), and
  // x / expm1(x) -> 1 keeps the Rayleigh-Jeans limit exact (x may even underflow to 0).
  if (x < 1.0) return rayleigh_jeans_radiance(lambda_m, temperature_K) * (x > 0.0 ? x / std::expm1(x) : 1.0);
  const double l2 = lambda_m * lambda_m;
  const double l5 = l2 * l2 * lambda_m;
  return 2.0 * kPlanck * kLightSpeed * kLightSpeed / (l5 * std::expm1(x));
}

double log_planck_radiance(double lambda_m, double temperature_K) {
  if (!(lambda_m > 0.0) || !(temperature_K > 0.0)) return -std::numeric_limits<double>::infinity();
  const double x = kPlanck * kLightSpeed / (lambda_m * kBoltzmann * temperature_K);
  if (x < 1.0) {
    const double corr = x > 0.0 ? std::log(x / std::expm1(x)) : 0.0;
    return log_rayleigh_jeans_radiance(lambda_m, temperature_K) + corr;
  }
  // log(expm1(x)) = x + log(1 - exp(-x)), finite for every x >= 1.
  return std::log(2.0 * kPlanck * kLightSpeed * kLightSpeed) - 5.0 * std::log(lambda_m) - x -
         std::log(-std::expm1(-x));
}

double rayleigh_jeans_radiance(double lambda_m, double temperature_K) {
  if (!(lambda_m > 0.0) || !(temperature_K > 0.0)) return 0.0;
  // Divide twice rather than forming lambda^4, which overflows for lambda > ~1e77 m.
  const double l2 = lambda_m * lambda_m;
  return 2.0 * kLightSpeed * kBoltzmann * temperature_K / l2 / l2;
}

double log_rayleigh_jeans_radiance(double lambda_m, double temperature_K) {
  if (!(lambda_m > 0.0) || !(temperature_K > 0.0)) return -std::numeric_limits<double>::infinity();
  return std::log(2.0 * kLightSpeed * kBoltzmann * temperature_K) - 4.0 * std::log(lambda_m);
}

} // namespace relray::spectral
