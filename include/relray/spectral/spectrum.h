// World-frame spectra as closed forms, defined for every wavelength > 0.
//
// A SmoothSpectrum is a function of wavelength (metres). Emission spectra are spectral
// radiance (W sr^-1 m^-3), light spectra spectral irradiance (W m^-3), reflectances
// dimensionless in [0, 1]. The Doppler shift evaluates them at lambda'/D, far outside
// 360-830 nm, so every implementation states its value everywhere (docs/physics.md section 3).
#pragma once

#include <cmath>
#include <memory>
#include <string>

namespace relray::spectral {

class SmoothSpectrum {
public:
  virtual ~SmoothSpectrum() = default;
  virtual double value(double lambda_m) const = 0;
  // log(value(lambda)), computed so that it stays finite where value() would under- or
  // overflow double (strong Doppler shifts evaluate spectra at lambda'/D for D down to
  // 1e-304). -inf where the value is 0.
  virtual double log_value(double lambda_m) const { return std::log(value(lambda_m)); }
  // Human-readable description for `relray info` and metadata.
  virtual std::string describe() const = 0;
};

using SpectrumPtr = std::shared_ptr<const SmoothSpectrum>;

// The same value at every wavelength (a grey reflectance, or a flat emitter).
class ConstantSpectrum final : public SmoothSpectrum {
public:
  explicit ConstantSpectrum(double v) : v_(v) {}
  double value(double) const override { return v_; }
  double log_value(double) const override { return std::log(v_); }
  std::string describe() const override;
  double constant() const { return v_; }

private:
  double v_;
};

// scale * B(lambda, T).
class PlanckSpectrum final : public SmoothSpectrum {
public:
  PlanckSpectrum(double temperature_K, double scale) : t_(temperature_K), scale_(scale) {}
  double value(double lambda_m) const override;
  double log_value(double lambda_m) const override;
  std::string describe() const override;
  double temperature() const { return t_; }
  double scale() const { return scale_; }

private:
  double t_, scale_;
};

// scale * 2 c k T lambda^-4.
class RayleighJeansSpectrum final : public SmoothSpectrum {
public:
  RayleighJeansSpectrum(double temperature_K, double scale) : t_(temperature_K), scale_(scale) {}
  double value(double lambda_m) const override;
  double log_value(double lambda_m) const override;
  std::string describe() const override;
  double temperature() const { return t_; }
  double scale() const { return scale_; }

private:
  double t_, scale_;
};

// scale * a(lambda) * b(lambda): a reflectance times a light's irradiance, for example.
class ProductSpectrum final : public SmoothSpectrum {
public:
  ProductSpectrum(SpectrumPtr a, SpectrumPtr b, double scale)
      : a_(std::move(a)), b_(std::move(b)), scale_(scale) {}
  double value(double lambda_m) const override { return scale_ * a_->value(lambda_m) * b_->value(lambda_m); }
  double log_value(double lambda_m) const override {
    return std::log(scale_) + a_->log_value(lambda_m) + b_->log_value(lambda_m);
  }
  std::string describe() const override;

private:
  SpectrumPtr a_, b_;
  double scale_;
};

} // namespace relray::spectral
