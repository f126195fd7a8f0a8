// Tristimulus values of a world-frame spectrum as seen by an observer with Doppler
// factor D, under the effect switches of docs/physics.md section 3 (the paper's eq. 7-13).
//
//   doppler  searchlight  observed spectral radiance L'(lambda')
//   off      off          L(lambda')
//   on       off          L(lambda'/D)
//   off      on           D^-4 L(lambda')
//   on       on           D^-5 L(lambda'/D)
//
// Results are XYZ with Y in cd/m^2 when the spectrum is spectral radiance in SI units
// (the quadrature weights carry K_m = 683 lm/W).
#pragma once

#include "relray/relativity/effects.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/line_spectrum.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/spectrum.h"

#include <cmath>
#include <glm/vec3.hpp>
#include <limits>

namespace relray::spectral {

// The wavelength argument scale and radiance factor that the effect switches select for
// a smooth spectrum: L'(lambda') = factor * L(lambda' * arg_scale).
struct SmoothTransform {
  double arg_scale; // 1/D with Doppler, else 1
  double factor;    // D^-5, D^-4 or 1
};
SmoothTransform smooth_transform(double D, const relativity::Effects& fx);

// Where D^-5 and L(lambda'/D) each stay well inside double's range (|log10 D| <= 30 keeps
// D^-5 below 1e150 and lambda'/D within 1e-37..1e24 m), plain products are used; outside
// it factors and spectra are combined as logarithms.
inline bool moderate_doppler(double D) { return D >= 1e-30 && D <= 1e30; }

// Direct quadrature over the observer wavelengths of `q`. Where a node's value leaves
// double's range although the sum does not (a spectrum scaled by a factor held as its
// logarithm, a cold light's), the nodes are combined in logarithms, as at extreme D.
glm::dvec3 observed_xyz(const SmoothSpectrum& s, double D, const relativity::Effects& fx,
                        const SpectralQuadrature& q);

// ln of a sum of non-negative terms given by their logarithms, streaming, without
// forming any term: ln sum_i e^(t_i) = m + ln sum_i e^(t_i - m), m the largest t_i so
// far. -inf for no terms (or terms of -inf only).
class LogSum {
public:
  void add(double t) {
    if (std::isnan(t)) nan_ = true;
    if (!(t > -kInf) || max_ == kInf) return; // a zero term, NaN, or a sum already infinite
    if (t > max_) {
      sum_ = sum_ * std::exp(max_ - t) + 1.0;
      max_ = t;
    } else {
      sum_ += std::exp(t - max_);
    }
  }
  // NaN when a term was NaN.
  double value() const {
    if (nan_) return std::numeric_limits<double>::quiet_NaN();
    return sum_ > 0.0 ? max_ + std::log(sum_) : -kInf;
  }

private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double max_ = -kInf, sum_ = 0.0;
  bool nan_ = false;
};

// ln X, ln Y, ln Z of observed_xyz (-inf for a zero component), computed from the
// logarithms of the nodes' values and weights: finite where XYZ itself overflows double
// (what an overflowing sample keeps of its colour, docs/outputs.md "Numerical trouble").
glm::dvec3 observed_log_xyz(const SmoothSpectrum& s, double D, const relativity::Effects& fx,
                            const SpectralQuadrature& q);

// A line spectrum, each line's weight multiplied by modulation(lambda_i) when given (a
// line reflectance lit by a smooth light): exact sums, no quadrature (eq. 11-13).
// Lines move to D lambda_i with Doppler; the weight factor is D^-4 for the full
// transform and for searchlight only, D for Doppler only (the delta function's Jacobian)
// and 1 with both off.
glm::dvec3 observed_xyz(const LineSpectrum& lines, const SmoothSpectrum* modulation, double D,
                        const relativity::Effects& fx, const ColorMatchingFunctions& cmf);
// Its logarithms per component, as observed_log_xyz.
glm::dvec3 observed_log_xyz(const LineSpectrum& lines, const SmoothSpectrum* modulation, double D,
                            const relativity::Effects& fx, const ColorMatchingFunctions& cmf);

// K_m * integral ybar(lambda) s(lambda) d lambda over the CMF table (trapezoid on its
// 1 nm grid): luminance in cd/m^2 of a radiance spectrum, or illuminance in lux of an
// irradiance spectrum. Used to normalise lights to a given illuminance.
double luminous_integral(const SmoothSpectrum& s, const ColorMatchingFunctions& cmf);
double luminous_integral(const LineSpectrum& lines, const ColorMatchingFunctions& cmf);

} // namespace relray::spectral
