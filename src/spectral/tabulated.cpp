#include "relray/spectral/tabulated.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace relray::spectral {

const char* to_string(Extrapolation e) {
  switch (e) {
  case Extrapolation::Zero:
    return "zero";
  case Extrapolation::Clamp:
    return "clamp";
  case Extrapolation::Error:
    return "error";
  }
  return "?";
}

TabulatedSpectrum::TabulatedSpectrum(std::vector<double> lambda_m, std::vector<double> values, Extrapolation e,
                                     std::string label, double scale)
    : lambda_(std::move(lambda_m)), values_(std::move(values)), extrapolation_(e), label_(std::move(label)),
      scale_(scale) {
  if (lambda_.size() < 2 || lambda_.size() != values_.size())
    throw std::invalid_argument("a spectrum table needs at least two rows of (wavelength, value)");
  for (size_t i = 0; i < lambda_.size(); ++i) {
    if (!(lambda_[i] > 0.0) || !std::isfinite(lambda_[i]) || (i > 0 && !(lambda_[i] > lambda_[i - 1])))
      throw std::invalid_argument("spectrum table wavelengths must be finite, > 0 and strictly increasing");
    if (!(values_[i] >= 0.0) || !std::isfinite(values_[i]))
      throw std::invalid_argument("spectrum table values must be finite and >= 0");
  }
}

double TabulatedSpectrum::value(double l) const {
  if (!(l >= lambda_.front()) || !(l <= lambda_.back())) {
    if (std::isnan(l)) return l;
    switch (extrapolation_) {
    case Extrapolation::Zero:
      return 0.0;
    case Extrapolation::Clamp:
      return scale_ * (l < lambda_.front() ? values_.front() : values_.back());
    case Extrapolation::Error:
      return std::numeric_limits<double>::quiet_NaN();
    }
  }
  // The row at or below l (the last segment for l = the last wavelength).
  const size_t i = std::min(size_t(std::upper_bound(lambda_.begin(), lambda_.end(), l) - lambda_.begin()),
                            lambda_.size() - 1) -
                   1;
  const double t = (l - lambda_[i]) / (lambda_[i + 1] - lambda_[i]);
  return scale_ * (values_[i] + t * (values_[i + 1] - values_[i]));
}

std::string TabulatedSpectrum::describe() const {
  std::ostringstream s;
  s << label_ << " (" << lambda_.size() << " rows, " << lambda_.front() * 1e9 << "-" << lambda_.back() * 1e9
    << " nm, extrapolation " << to_string(extrapolation_) << ")";
  if (scale_ != 1.0) s << " x " << scale_;
  return s.str();
}

SpectrumPtr TabulatedSpectrum::scaled(double k) const {
  return std::make_shared<TabulatedSpectrum>(lambda_, values_, extrapolation_, label_, scale_ * k);
}

namespace {
// CIE 015:2018 eq. 4.1: the c2 the definition of illuminant A uses (not today's c2).
constexpr double kC2A = 1.435e7; // nm K
constexpr double kTA = 2848.0;   // K, with that c2 (2856 K with today's)
} // namespace

double CieIlluminantA::value(double l) const {
  const double nm = l * 1e9;
  if (kC2A / (kTA * nm) > 700.0) return std::exp(log_value(l)); // deep Wien tail: 0 or tiny, never inf/inf
  return scale_ * 100.0 * std::pow(560.0 / nm, 5) * std::expm1(kC2A / (kTA * 560.0)) / std::expm1(kC2A / (kTA * nm));
}

double CieIlluminantA::log_value(double l) const {
  // In logarithms for the far Wien tail (lambda'/D -> 0), where expm1 overflows.
  const double nm = l * 1e9, x = kC2A / (kTA * nm);
  const double log_expm1 = x > 30.0 ? x + std::log1p(-std::exp(-x)) : std::log(std::expm1(x));
  return std::log(scale_ * 100.0 * std::expm1(kC2A / (kTA * 560.0))) + 5.0 * std::log(560.0 / nm) - log_expm1;
}

std::string CieIlluminantA::describe() const {
  std::ostringstream s;
  s << "CIE illuminant A (formula, 100 at 560 nm)";
  if (scale_ != 1.0) s << " x " << scale_;
  return s.str();
}

SpectrumPtr CieIlluminantA::scaled(double k) const { return std::make_shared<CieIlluminantA>(scale_ * k); }

} // namespace relray::spectral
