// The fitting engine shared by fit_rgb_reflectance and RgbToSpectrumTable (rgb_upsampling.h):
// the D65 x CMF weights on the 1 nm grid and Levenberg-Marquardt in the normalised
// wavelength t = (lambda - 360 nm) / 470 nm.
#pragma once

#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/tabulated.h"

#include <array>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <vector>

namespace relray::spectral::detail {

// (a, b, c) of x(t) = a t^2 + b t + c.
using Coefficients = std::array<double, 3>;

inline constexpr double kFitFirstNm = 360.0, kFitSpanNm = 470.0;

// Coefficients in t to coefficients in nm: x = a ((l - l0) / w)^2 + b (l - l0) / w + c.
// Inline: RgbToSpectrumTable::lookup converts per hit.
inline SigmoidPolynomial to_nm(const Coefficients& c) {
  const double w = kFitSpanNm, l0 = kFitFirstNm;
  const double a = c[0] / (w * w), b = c[1] / w;
  return {a, b - 2.0 * a * l0, a * l0 * l0 - b * l0 + c[2]};
}

struct FitData {
  double first_nm = kFitFirstNm;
  // weights[i] = trapezoid weight x D65(l_i) x (xbar, ybar, zbar)(l_i) at l_i = first_nm + i,
  // normalised so that sum weights[i].y = 1 (rho = 1 has Y = 1).
  std::vector<glm::dvec3> weights;
  std::vector<double> t; // the normalised wavelength of each row
  glm::dmat3 xyz_to_rgb, rgb_to_xyz;
  double white_y_nm = 0.0; // sum of trapezoid x D65 x ybar over the 1 nm grid, before normalising
  std::shared_ptr<const TabulatedSpectrum> d65; // the same table, zero outside 300-780 nm
  // trapezoid weight x (xbar, ybar, zbar)(l_i), not normalised (for sums of other spectra)
  std::vector<glm::dvec3> cmf_weights;
  // The white of RGB lights and emitters (rgb_upsampling.h, rgb_white_spectrum): B(lambda,
  // 6504 K) scaled so that its sum of trapezoid x ybar equals white_y_nm, D65's.
  SpectrumPtr white;

  static const FitData& shared(); // loads data/cie_d65_5nm.csv and the CIE 1931 table once
  // The same fit with the RGB white as the illuminant (weights from `white`): the colour
  // an emitter of spectrum rho x white has at rest (rgb_upsampling.h, fit_rgb_emission).
  static const FitData& under_white();

  // XYZ of S(x(t)) and its Jacobian columns d XYZ / d (a, b, c).
  glm::dvec3 xyz(const Coefficients& c, glm::dmat3* jacobian) const;
  // Levenberg-Marquardt from `c` toward the coefficients whose XYZ is that of `rgb`
  // (at most `iterations` steps); returns the final |XYZ residual|.
  double solve(const glm::dvec3& rgb, Coefficients& c, int iterations) const;
};

} // namespace relray::spectral::detail
