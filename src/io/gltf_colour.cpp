#include "gltf_colour.h"

#include "relray/spectral/cmf.h"
#include "relray/spectral/colour.h"
#include "relray/spectral/constants.h"
#include "relray/spectral/rgb_upsampling.h"

#include <algorithm>

namespace relray::io::detail {

namespace {

const spectral::ColorMatchingFunctions& cmf() {
  static const spectral::ColorMatchingFunctions c = spectral::ColorMatchingFunctions::load_cie1931();
  return c;
}

// sum over the CIE table of f(lambda) (xbar, ybar, zbar) d lambda, lambda in metres; lines
// add weight (xbar, ybar, zbar)(lambda_i) times `line_unit`.
template <class F> glm::dvec3 integrate(const F& f) {
  const spectral::ColorMatchingFunctions& c = cmf();
  glm::dvec3 sum(0.0);
  const double step_m = c.step_nm() * spectral::kNanometre;
  for (std::size_t i = 0; i < c.samples().size(); ++i) {
    const double nm = c.first_nm() + c.step_nm() * double(i);
    sum += f(nm * spectral::kNanometre) * c.samples()[i] * step_m;
  }
  return sum;
}

} // namespace

double luminance(const glm::dvec3& rgb) { return 0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b; }

glm::dvec3 reflectance_rgb(const scene::SpectrumDesc& s) {
  if (s.smooth)
    if (const auto g = s.smooth->constant_value()) return glm::dvec3(std::clamp(*g, 0.0, 1.0));
  // Under D65: the illuminant of the reflectance fit, so that the colour is the one the
  // fit would give back.
  static const spectral::SpectrumPtr d65 = spectral::cie_d65_spectrum();
  const double white = integrate([](double l) { return d65->value(l); }).y;
  glm::dvec3 xyz(0.0);
  if (s.smooth) {
    xyz = integrate([&](double l) { return s.smooth->value(l) * d65->value(l); });
  } else {
    // A line of equivalent width w nm reflects w nm of the light at its wavelength.
    for (const spectral::SpectralLine& line : s.lines.lines)
      xyz +=
          line.weight * spectral::kNanometre * d65->value(line.lambda_m) * cmf().at_nm(line.lambda_m * 1e9);
  }
  return glm::clamp(spectral::xyz_to_rec709(xyz / white), 0.0, 1.0);
}

glm::dvec3 radiance_rgb(const scene::SpectrumDesc& s) {
  glm::dvec3 xyz(0.0);
  if (s.smooth)
    xyz = integrate([&](double l) { return s.smooth->value(l); });
  else
    for (const spectral::SpectralLine& line : s.lines.lines)
      xyz += line.weight * cmf().at_nm(line.lambda_m * 1e9);
  return glm::max(spectral::xyz_to_rec709(spectral::kLuminousEfficacy * xyz), 0.0);
}

glm::dvec3 chromaticity_rgb(const glm::dvec3& rgb) {
  const double m = std::max({rgb.r, rgb.g, rgb.b});
  return m > 0.0 ? glm::clamp(rgb / m, 0.0, 1.0) : glm::dvec3(1.0);
}

} // namespace relray::io::detail
