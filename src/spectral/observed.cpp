#include "relray/spectral/observed.h"

#include "relray/spectral/constants.h"

#include <cmath>

namespace relray::spectral {

SmoothTransform smooth_transform(double D, const relativity::Effects& fx) {
  if (D == 1.0) return {1.0, 1.0}; // observer at rest or a ray across the motion
  const double d4 = 1.0 / ((D * D) * (D * D));
  if (fx.doppler && fx.searchlight) return {1.0 / D, d4 / D};
  if (fx.doppler) return {1.0 / D, 1.0};
  if (fx.searchlight) return {1.0, d4};
  return {1.0, 1.0};
}

glm::dvec3 observed_xyz(const SmoothSpectrum& s, double D, const relativity::Effects& fx,
                        const SpectralQuadrature& q) {
  const SmoothTransform t = smooth_transform(D, fx);
  const std::vector<double>& lambda = q.wavelengths_m();
  const std::vector<glm::dvec3>& w = q.weights();
  glm::dvec3 xyz(0.0);
  for (size_t j = 0; j < lambda.size(); ++j) xyz += w[j] * s.value(lambda[j] * t.arg_scale);
  return t.factor * xyz;
}

glm::dvec3 observed_xyz(const LineSpectrum& lines, const SmoothSpectrum* modulation, double D,
                        const relativity::Effects& fx, const ColorMatchingFunctions& cmf) {
  double factor = 1.0;
  const bool shift = fx.doppler && D != 1.0;
  if (D != 1.0) {
    const double d4 = 1.0 / ((D * D) * (D * D));
    if (fx.searchlight) factor = d4; // D^-5 * D (eq. 10-13), or D^-4 alone
    else if (fx.doppler) factor = D; // L(lambda'/D) of a delta: weight a_i D
  }
  glm::dvec3 xyz(0.0);
  for (const SpectralLine& l : lines.lines) {
    const double a = modulation ? l.weight * modulation->value(l.lambda_m) : l.weight;
    const double lp = shift ? D * l.lambda_m : l.lambda_m;
    xyz += a * cmf.at_nm(lp / kNanometre);
  }
  return kLuminousEfficacy * factor * xyz;
}

double luminous_integral(const SmoothSpectrum& s, const ColorMatchingFunctions& cmf) {
  const std::vector<glm::dvec3>& c = cmf.samples();
  double sum = 0.0;
  for (size_t i = 0; i < c.size(); ++i) {
    const double lambda_m = (cmf.first_nm() + cmf.step_nm() * double(i)) * kNanometre;
    const double f = c[i].y * s.value(lambda_m);
    sum += (i == 0 || i + 1 == c.size()) ? 0.5 * f : f;
  }
  return kLuminousEfficacy * sum * cmf.step_nm() * kNanometre;
}

double luminous_integral(const LineSpectrum& lines, const ColorMatchingFunctions& cmf) {
  double sum = 0.0;
  for (const SpectralLine& l : lines.lines) sum += l.weight * cmf.at_nm(l.lambda_m / kNanometre).y;
  return kLuminousEfficacy * sum;
}

} // namespace relray::spectral
