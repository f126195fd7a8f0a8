// Spectra given as tables of (wavelength, value) and the CIE standard illuminants
// (docs/scene-format.md, "Spectra"; docs/physics.md section 3).
//
// A table is interpolated linearly between its rows. Outside its range the value follows
// an explicit extrapolation, because the renderer evaluates spectra at world wavelengths
// lambda'/D that leave any finite table at high speed: zero, clamp (the end values), or
// error, for which the loader proves up front that no render evaluates outside the
// table (scene::check_spectral_coverage) and the value there is NaN, counted as a
// non-finite sample if it were ever reached.
#pragma once

#include "relray/spectral/spectrum.h"

#include <string>
#include <vector>

namespace relray::spectral {

enum class Extrapolation { Zero, Clamp, Error };
const char* to_string(Extrapolation e);

class TabulatedSpectrum final : public SmoothSpectrum {
public:
  // Wavelengths in metres, strictly increasing, at least two; values finite and >= 0;
  // `label` names the source in describe() ("table materials.x.reflectance", "CIE D65").
  // Throws std::invalid_argument otherwise.
  TabulatedSpectrum(std::vector<double> lambda_m, std::vector<double> values, Extrapolation e, std::string label,
                    double scale = 1.0);
  double value(double lambda_m) const override;
  std::string describe() const override;
  // Its rows (linear between them: kinks; the ends: kinks or jumps).
  std::optional<std::vector<double>> breakpoints_m() const override { return lambda_; }
  SpectrumPtr scaled(double k) const override;
  double lambda_min() const { return lambda_.front(); }
  double lambda_max() const { return lambda_.back(); }
  Extrapolation extrapolation() const { return extrapolation_; }

private:
  std::vector<double> lambda_, values_;
  Extrapolation extrapolation_;
  std::string label_;
  double scale_;
};

// CIE standard illuminant A by its defining formula (CIE 015:2018 eq. 4.1, with
// c2 = 1.435e-2 m K, relative to 100 at 560 nm), defined at every wavelength:
//   S_A(lambda) = 100 (560 nm / lambda)^5 (exp(1.435e7 / (2848 x 560)) - 1) / (exp(1.435e7 / (2848 lambda_nm)) - 1).
class CieIlluminantA final : public SmoothSpectrum {
public:
  explicit CieIlluminantA(double scale = 1.0) : scale_(scale) {}
  double value(double lambda_m) const override;
  double log_value(double lambda_m) const override;
  std::string describe() const override;
  std::optional<std::vector<double>> breakpoints_m() const override { return std::vector<double>{}; }
  SpectrumPtr scaled(double k) const override;

private:
  double scale_;
};

} // namespace relray::spectral
