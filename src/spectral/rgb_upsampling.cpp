// The sigmoid-polynomial reflectance model and its per-colour fit (rgb_upsampling.h;
// Jakob and Hanika 2019, eq. 3-4 and section 3; docs/physics.md section 3).
#include "relray/spectral/rgb_upsampling.h"

#include "rgb_fit.h"

#include "relray/spectral/blackbody.h"
#include "relray/spectral/constants.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace relray::spectral {

namespace {

// 1 - S(a) for a >= 0, without cancellation: (h - a) / (2 h) = 1 / (2 h (h + a)).
double sigmoid_tail(double a) {
  const double h = std::hypot(1.0, a);
  return 0.5 / (h * (h + a)); // 0 (not NaN) where h (h + a) overflows
}

// The polynomial at lambda; where it overflows (lambda -> inf) the leading nonzero
// coefficient gives its sign (lambda > 0), so inf - inf never yields NaN.
double polynomial(const SigmoidPolynomial& p, double l) {
  if (p.is_flat()) return p.c2; // a grey, including +-inf for white and black
  const double x = (p.c0 * l + p.c1) * l + p.c2;
  if (std::isfinite(x)) return x;
  const double inf = std::numeric_limits<double>::infinity();
  const double lead = p.c0 != 0.0 ? p.c0 : p.c1;
  return lead > 0.0 ? inf : -inf;
}

} // namespace

double sigmoid(double x) {
  if (std::isnan(x)) return x;
  return x >= 0.0 ? 1.0 - sigmoid_tail(x) : sigmoid_tail(-x);
}

double inverse_sigmoid(double y) {
  if (!(y > 0.0)) return -std::numeric_limits<double>::infinity();
  if (!(y < 1.0)) return std::numeric_limits<double>::infinity();
  return (y - 0.5) / std::sqrt(y * (1.0 - y));
}

double SigmoidPolynomial::operator()(double lambda_nm) const { return sigmoid(polynomial(*this, lambda_nm)); }

double SigmoidPolynomial::log_value(double lambda_nm) const {
  const double x = polynomial(*this, lambda_nm);
  if (x >= 0.0) return std::log1p(-sigmoid_tail(x));
  // log(1 / (2 h (h + a))) with h ~ a for large a: in logs, so it stays finite where the
  // value underflows (a up to the double range).
  const double a = -x;
  if (std::isinf(a)) return -std::numeric_limits<double>::infinity();
  if (a < 1e150) {
    const double h = std::hypot(1.0, a);
    return -std::log(2.0) - std::log(h) - std::log(h + a);
  }
  return -std::log(2.0) - 2.0 * std::log(a) - std::log(2.0); // h = a to rounding: 1 / (4 a^2)
}

namespace {

SigmoidPolynomial fit_under(const detail::FitData& d, const glm::dvec3& rgb) {
  for (int k = 0; k < 3; ++k)
    if (!(rgb[k] >= 0.0 && rgb[k] <= 1.0))
      throw std::invalid_argument("an RGB reflectance needs components in [0, 1]");
  if (rgb.x == rgb.y && rgb.y == rgb.z) return {0.0, 0.0, inverse_sigmoid(rgb.x)};
  // Continuation from grey 0.5 (all coefficients 0 give rho = 1/2 exactly) to the target:
  // each step starts from the previous solution, so Levenberg-Marquardt stays in the basin
  // of the solution while the coefficients grow toward the boundary colours.
  detail::Coefficients c{0.0, 0.0, 0.0};
  constexpr int kSteps = 16;
  for (int s = 1; s <= kSteps; ++s) {
    const double f = double(s) / kSteps;
    const glm::dvec3 target = glm::dvec3(0.5) + f * (rgb - glm::dvec3(0.5));
    d.solve(target, c, s == kSteps ? 400 : 40);
  }
  return detail::to_nm(c);
}

} // namespace

SigmoidPolynomial fit_rgb_reflectance(glm::dvec3 rgb) { return fit_under(detail::FitData::shared(), rgb); }
SigmoidPolynomial fit_rgb_emission(glm::dvec3 rgb) { return fit_under(detail::FitData::under_white(), rgb); }

glm::dvec3 reflectance_rec709(const SigmoidPolynomial& p) {
  const detail::FitData& d = detail::FitData::shared();
  glm::dvec3 xyz(0.0);
  for (std::size_t i = 0; i < d.weights.size(); ++i)
    xyz += d.weights[i] * p(d.first_nm + double(i));
  return d.xyz_to_rgb * xyz;
}

std::array<double, 3> RgbWhiteSpectrum::basis(double lambda_m) {
  // Near the lobes of zbar, ybar and xbar (rgb_upsampling.h).
  const double nm = lambda_m * 1e9;
  const auto g = [nm](double mu, double sigma) {
    const double u = (nm - mu) / sigma;
    return std::exp(-0.5 * u * u);
  };
  return {g(450.0, 25.0), g(550.0, 40.0), g(610.0, 35.0)};
}
double RgbWhiteSpectrum::correction(double lambda_m, const std::array<double, 3>& a) {
  const std::array<double, 3> b = basis(lambda_m);
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double RgbWhiteSpectrum::value(double lambda_m) const {
  const double b = planck_radiance(lambda_m, kRgbWhiteTemperatureK);
  // Where B underflows (far in the ultraviolet) the scale may still make the product an
  // ordinary number: in logarithms there, as PlanckSpectrum does.
  if (b < std::numeric_limits<double>::min() && lambda_m > 0.0) return std::exp(log_value(lambda_m));
  return scale_ * b * std::exp(correction(lambda_m, a_));
}
double RgbWhiteSpectrum::log_value(double lambda_m) const {
  return std::log(scale_) + log_planck_radiance(lambda_m, kRgbWhiteTemperatureK) + correction(lambda_m, a_);
}
std::string RgbWhiteSpectrum::describe() const {
  std::ostringstream s;
  s.precision(6);
  s << "rgb white (planck T=6504 K, scale " << scale_ << ", times exp of (" << a_[0] << ", " << a_[1] << ", "
    << a_[2] << ") . Gaussians at 450, 550, 610 nm (sigma 25, 40, 35 nm): D65's XYZ at rest)";
  return s.str();
}
SpectrumPtr RgbWhiteSpectrum::scaled(double k) const {
  return std::make_shared<RgbWhiteSpectrum>(scale_ * k, a_);
}

SpectrumPtr rgb_white_spectrum() { return detail::FitData::shared().white; }
SpectrumPtr cie_d65_spectrum() { return detail::FitData::shared().d65; }

namespace {

// The chromaticity rgb / max(rgb) fitted under the RGB white (fit_rgb_emission).
std::shared_ptr<const RgbReflectanceSpectrum> chromaticity(const glm::dvec3& rgb) {
  const double m = std::max({rgb.x, rgb.y, rgb.z});
  const glm::dvec3 chroma = rgb / m;
  return std::make_shared<RgbReflectanceSpectrum>(fit_rgb_emission(chroma), chroma);
}

void check_rgb_power(const glm::dvec3& rgb) {
  for (int k = 0; k < 3; ++k)
    if (!(rgb[k] >= 0.0) || !std::isfinite(rgb[k]))
      throw std::invalid_argument("an RGB light or emitter needs finite components >= 0");
}
} // namespace

SpectrumPtr rgb_illuminant_spectrum(glm::dvec3 rgb) {
  check_rgb_power(rgb);
  if (!(std::max({rgb.x, rgb.y, rgb.z}) > 0.0))
    throw std::invalid_argument("an RGB light needs a component > 0");
  return std::make_shared<ProductSpectrum>(chromaticity(rgb), detail::FitData::shared().white, 1.0);
}

SpectrumPtr rgb_radiance_spectrum(glm::dvec3 rgb) {
  check_rgb_power(rgb);
  const double m = std::max({rgb.x, rgb.y, rgb.z});
  if (m == 0.0) return std::make_shared<ConstantSpectrum>(0.0);
  const detail::FitData& d = detail::FitData::shared();
  const auto rho = chromaticity(rgb);
  // Y = K_m sum_i w_i ybar_i k rho(l_i) W(l_i) 1 nm (l in m: the 1e-9): k so that this is the
  // colour's luminance (the second row of rgb_to_xyz, 0.2126 r + 0.7152 g + 0.0722 b).
  double y_nm = 0.0;
  for (std::size_t i = 0; i < d.cmf_weights.size(); ++i) {
    const double l = (d.first_nm + double(i)) * 1e-9;
    y_nm += d.cmf_weights[i].y * rho->value(l) * d.white->value(l);
  }
  const double luminance = (d.rgb_to_xyz * rgb).y;
  return std::make_shared<ProductSpectrum>(rho, d.white, luminance / (kLuminousEfficacy * kNanometre * y_nm));
}

double RgbReflectanceSpectrum::log_value(double lambda_m) const {
  return std::log(scale_) + p_.log_value(lambda_m * 1e9);
}

std::string RgbReflectanceSpectrum::describe() const {
  std::ostringstream s;
  s << "rgb reflectance (" << rgb_.x << ", " << rgb_.y << ", " << rgb_.z << "; sigmoid polynomial " << p_.c0
    << ", " << p_.c1 << ", " << p_.c2 << " in nm)";
  if (scale_ != 1.0) s << " x " << scale_;
  return s.str();
}

SpectrumPtr RgbReflectanceSpectrum::scaled(double k) const {
  return std::make_shared<RgbReflectanceSpectrum>(p_, rgb_, scale_ * k);
}

std::optional<double> RgbReflectanceSpectrum::constant_value() const {
  if (!p_.is_flat()) return std::nullopt;
  return scale_ * p_(550.0);
}

} // namespace relray::spectral
