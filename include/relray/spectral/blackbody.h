// Planck and Rayleigh-Jeans spectral radiance (docs/physics.md section 3), in double.
//
// Units: wavelength in metres, temperature in kelvin, radiance per unit wavelength in
// W sr^-1 m^-3. Both are defined for every lambda > 0 (the Doppler shift evaluates
// them far outside the visible range).
#pragma once

namespace relray::spectral {

// B(lambda, T) = 2 h c^2 lambda^-5 / expm1(h c / (lambda k T)). expm1 keeps the
// Rayleigh-Jeans limit (small x) accurate; for x > 700 the value is 0, never NaN.
// T = 0 gives 0.
double planck_radiance(double lambda_m, double temperature_K);

// L = 2 c k T lambda^-4 (the paper's eq. 8 source).
double rayleigh_jeans_radiance(double lambda_m, double temperature_K);

// Natural logarithms of the two, finite wherever the radiance is positive, even where
// the radiance itself under- or overflows double (used at extreme Doppler factors).
// -inf where the radiance is 0 by definition (lambda or T not positive).
double log_planck_radiance(double lambda_m, double temperature_K);
double log_rayleigh_jeans_radiance(double lambda_m, double temperature_K);

} // namespace relray::spectral
