// World-frame spectra as closed forms, defined for every wavelength > 0.
//
// A SmoothSpectrum is a function of wavelength (metres). Emission spectra are spectral
// radiance (W sr^-1 m^-3), light spectra spectral irradiance (W m^-3), reflectances
// dimensionless in [0, 1]. The Doppler shift evaluates them at lambda'/D, far outside
// 360-830 nm, so every implementation states its value everywhere (docs/physics.md section 3).
//
// A new kind of spectrum is one class: value() and describe() are all it must define.
// The other virtuals have generic defaults (sample() loops value(), scaled() wraps the
// spectrum, closed_form() selects direct quadrature) that a kind may specialise.
#pragma once

#include "relray/relativity/effects.h"

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace relray::spectral {

class Observation;
class SpectralQuadrature;
class SmoothSpectrum;

using SpectrumPtr = std::shared_ptr<const SmoothSpectrum>;

class SmoothSpectrum : public std::enable_shared_from_this<SmoothSpectrum> {
public:
  virtual ~SmoothSpectrum() = default;
  virtual double value(double lambda_m) const = 0;
  // out[i] = value(lambda_m[i]) for every i; the spans have the same size. Direct
  // quadrature evaluates all its nodes in one call. An override must give exactly the
  // values value() gives (bit for bit): images do not depend on which one is called.
  virtual void sample(std::span<const double> lambda_m, std::span<double> out) const;
  // log(value(lambda)), computed so that it stays finite where value() would under- or
  // overflow double (strong Doppler shifts evaluate spectra at lambda'/D for D down to
  // 1e-304). -inf where the value is 0.
  virtual double log_value(double lambda_m) const { return std::log(value(lambda_m)); }
  // Human-readable description for `relray info` and metadata.
  virtual std::string describe() const = 0;

  // k times this spectrum. The closed forms return their own kind with the scale folded
  // in (so a light's scaled copy keeps its closed form); the default wraps the spectrum,
  // which must then be owned by a SpectrumPtr (std::logic_error otherwise).
  virtual SpectrumPtr scaled(double k) const;
  // exp(log_k) times this spectrum, for a factor that may lie beyond double's range (a
  // cold light normalised to its illuminance: e^25900 at 1 K, docs/physics.md section 3).
  // Where exp(log_k) is a normal double this is scaled(exp(log_k)); otherwise Planck keeps
  // the logarithm as its scale, and the default wraps the spectrum in one whose value is
  // exp(log_k + log_value(lambda)).
  virtual SpectrumPtr scaled_log(double log_k) const;
  // The value when the spectrum is the same at every wavelength (a grey reflectance,
  // which shading folds into a light's own form), otherwise nullopt.
  virtual std::optional<double> constant_value() const { return std::nullopt; }
  // The wavelengths (m) where the spectrum or a derivative may jump (a table's rows),
  // empty for a spectrum smooth at every wavelength, nullopt (the default) for unknown.
  // The ln D table (log_doppler_table.h) starts a piece at every D that brings a
  // quadrature node onto one, and leaves a spectrum with unknown breakpoints to direct
  // quadrature: a kink between its check points would go unseen.
  virtual std::optional<std::vector<double>> breakpoints_m() const { return std::nullopt; }
  // An exact rearrangement of the direct quadrature sum over `q`'s nodes under the
  // effect switches `fx` (spectral method "auto"; observation.h), or nullptr, the
  // default, for direct quadrature. The quadrature must outlive the observation, and
  // the observation must not refer to this spectrum (it may outlive it).
  virtual std::unique_ptr<const Observation> closed_form(const SpectralQuadrature& q,
                                                         const relativity::Effects& fx) const;
};

// The number e^log_v as text: as the number itself (10 significant digits) where it is a
// normal double, else "m e+E" from its logarithm (e^25900 is "1.72e+11248"), for
// descriptions of scales beyond double's range.
std::string exp_text(double log_v);

// The same value at every wavelength (a grey reflectance, or a flat emitter).
class ConstantSpectrum final : public SmoothSpectrum {
public:
  explicit ConstantSpectrum(double v) : v_(v) {}
  double value(double) const override { return v_; }
  void sample(std::span<const double> lambda_m, std::span<double> out) const override;
  double log_value(double) const override { return std::log(v_); }
  std::string describe() const override;
  std::optional<std::vector<double>> breakpoints_m() const override { return std::vector<double>{}; }
  SpectrumPtr scaled(double k) const override;
  std::optional<double> constant_value() const override { return v_; }
  // D^p times a constant XYZ (observation.cpp).
  std::unique_ptr<const Observation> closed_form(const SpectralQuadrature& q,
                                                 const relativity::Effects& fx) const override;

private:
  double v_;
};

// scale * B(lambda, T). The scale is also held as its logarithm, which may lie beyond
// double's range as a number: a Planck light of a few kelvin normalised to its illuminance
// has a scale of e^25900 (1 K at 1000 lux), while every value it contributes to a pixel
// is an ordinary number (docs/physics.md section 3).
class PlanckSpectrum final : public SmoothSpectrum {
public:
  PlanckSpectrum(double temperature_K, double scale)
      : t_(temperature_K), scale_(scale), log_scale_(std::log(scale)), plain_(true) {}
  // scale = exp(log_scale), which need not be representable as a double (-inf gives 0).
  struct LogScale {
    double value;
  };
  PlanckSpectrum(double temperature_K, LogScale log_scale)
      : t_(temperature_K), scale_(std::exp(log_scale.value)), log_scale_(log_scale.value),
        plain_(scale_ == 0.0 ? log_scale.value == -std::numeric_limits<double>::infinity()
                             : scale_ >= std::numeric_limits<double>::min() && std::isfinite(scale_)) {}
  double value(double lambda_m) const override;
  void sample(std::span<const double> lambda_m, std::span<double> out) const override;
  double log_value(double lambda_m) const override;
  std::string describe() const override;
  std::optional<std::vector<double>> breakpoints_m() const override { return std::vector<double>{}; }
  SpectrumPtr scaled(double k) const override;
  SpectrumPtr scaled_log(double log_k) const override;
  // B(lambda', T/D) per node (observation.cpp).
  std::unique_ptr<const Observation> closed_form(const SpectralQuadrature& q,
                                                 const relativity::Effects& fx) const override;
  double temperature() const { return t_; }
  // exp(log_scale()): inf or 0 where the logarithm is beyond double's range.
  double scale() const { return scale_; }
  double log_scale() const { return log_scale_; }

private:
  double t_, scale_, log_scale_;
  // scale_ is the scale itself (given as a number, or a normal exp(log_scale)), not an
  // under- or overflowed exp(log_scale_).
  bool plain_;
};

// scale * 2 c k T lambda^-4.
class RayleighJeansSpectrum final : public SmoothSpectrum {
public:
  RayleighJeansSpectrum(double temperature_K, double scale) : t_(temperature_K), scale_(scale) {}
  double value(double lambda_m) const override;
  void sample(std::span<const double> lambda_m, std::span<double> out) const override;
  double log_value(double lambda_m) const override;
  std::string describe() const override;
  std::optional<std::vector<double>> breakpoints_m() const override { return std::vector<double>{}; }
  SpectrumPtr scaled(double k) const override;
  // D^p times a constant XYZ (observation.cpp).
  std::unique_ptr<const Observation> closed_form(const SpectralQuadrature& q,
                                                 const relativity::Effects& fx) const override;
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
  // Element-wise: a.sample, b.sample, multiply (in blocks of a fixed stack buffer).
  void sample(std::span<const double> lambda_m, std::span<double> out) const override;
  double log_value(double lambda_m) const override {
    return std::log(scale_) + a_->log_value(lambda_m) + b_->log_value(lambda_m);
  }
  std::string describe() const override;
  // The union of both factors' (unknown if either is).
  std::optional<std::vector<double>> breakpoints_m() const override;
  SpectrumPtr scaled(double k) const override;

private:
  SpectrumPtr a_, b_;
  double scale_;
};

} // namespace relray::spectral
