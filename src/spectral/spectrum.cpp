#include "relray/spectral/spectrum.h"

#include "relray/spectral/blackbody.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace relray::spectral {

namespace {
std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// ", scale s", left out at unit scale (the shapes a scene file describes).
std::string scale_text(double scale) { return scale == 1.0 ? std::string() : ", scale " + num(scale); }

// k * s(lambda) for a spectrum without its own scale parameter (SmoothSpectrum::scaled's
// default).
class ScaledSpectrum final : public SmoothSpectrum {
public:
  ScaledSpectrum(SpectrumPtr s, double k) : s_(std::move(s)), k_(k) {}
  double value(double lambda_m) const override { return k_ * s_->value(lambda_m); }
  void sample(std::span<const double> lambda_m, std::span<double> out) const override {
    s_->sample(lambda_m, out);
    for (double& v : out)
      v = k_ * v;
  }
  double log_value(double lambda_m) const override { return std::log(k_) + s_->log_value(lambda_m); }
  std::string describe() const override { return num(k_) + " * (" + s_->describe() + ")"; }
  SpectrumPtr scaled(double k) const override { return std::make_shared<ScaledSpectrum>(s_, k_ * k); }
  std::optional<std::vector<double>> breakpoints_m() const override { return s_->breakpoints_m(); }

private:
  SpectrumPtr s_;
  double k_;
};

// exp(log_k) * s(lambda) for a factor beyond double's range (SmoothSpectrum::scaled_log's
// default): every value is formed from logarithms, exp(log_k + log s(lambda)), so it is
// the exact product wherever that is a double.
class LogScaledSpectrum final : public SmoothSpectrum {
public:
  LogScaledSpectrum(SpectrumPtr s, double log_k) : s_(std::move(s)), log_k_(log_k) {}
  double value(double lambda_m) const override { return std::exp(log_value(lambda_m)); }
  double log_value(double lambda_m) const override { return log_k_ + s_->log_value(lambda_m); }
  std::string describe() const override { return exp_text(log_k_) + " * (" + s_->describe() + ")"; }
  SpectrumPtr scaled(double k) const override { return s_->scaled_log(log_k_ + std::log(k)); }
  SpectrumPtr scaled_log(double log_k) const override { return s_->scaled_log(log_k_ + log_k); }
  std::optional<std::vector<double>> breakpoints_m() const override { return s_->breakpoints_m(); }

private:
  SpectrumPtr s_;
  double log_k_;
};

// Whether exp(log_k) is a normal double, so that a scale can be held as the number itself.
bool normal_exp(double log_k) {
  const double k = std::exp(log_k);
  return std::isfinite(k) && k >= std::numeric_limits<double>::min();
}
} // namespace

std::string exp_text(double log_v) {
  const double v = std::exp(log_v);
  if (std::isfinite(v) && v >= std::numeric_limits<double>::min()) return num(v);
  if (!std::isfinite(log_v)) return num(v);
  // m * 10^e with m in [1, 10): the decimal exponent of e^log_v, printed exactly.
  const double l10 = log_v / std::log(10.0);
  const double e = std::floor(l10);
  std::ostringstream s;
  s.precision(6);
  s << std::pow(10.0, l10 - e) << "e" << (e >= 0 ? "+" : "") << std::int64_t(e);
  return s.str();
}

void SmoothSpectrum::sample(std::span<const double> lambda_m, std::span<double> out) const {
  for (std::size_t i = 0; i < lambda_m.size(); ++i)
    out[i] = value(lambda_m[i]);
}

SpectrumPtr SmoothSpectrum::scaled(double k) const {
  SpectrumPtr self = weak_from_this().lock();
  if (!self)
    throw std::logic_error("SmoothSpectrum::scaled: \"" + describe() +
                           "\" is not owned by a SpectrumPtr; create it with std::make_shared or override "
                           "scaled()");
  return std::make_shared<ScaledSpectrum>(std::move(self), k);
}

SpectrumPtr SmoothSpectrum::scaled_log(double log_k) const {
  if (normal_exp(log_k)) return scaled(std::exp(log_k));
  SpectrumPtr self = weak_from_this().lock();
  if (!self)
    throw std::logic_error("SmoothSpectrum::scaled_log: \"" + describe() +
                           "\" is not owned by a SpectrumPtr; create it with std::make_shared or override "
                           "scaled_log()");
  return std::make_shared<LogScaledSpectrum>(std::move(self), log_k);
}

void ConstantSpectrum::sample(std::span<const double> lambda_m, std::span<double> out) const {
  std::fill_n(out.begin(), lambda_m.size(), v_);
}
std::string ConstantSpectrum::describe() const { return "constant " + num(v_); }
SpectrumPtr ConstantSpectrum::scaled(double k) const { return std::make_shared<ConstantSpectrum>(v_ * k); }

double PlanckSpectrum::value(double lambda_m) const {
  const double b = planck_radiance(lambda_m, t_);
  // planck_radiance is 0 beyond x = 700 (and subnormal near the end of double's range),
  // although B itself is a normal number up to x ~ 745, and a scale held only as its
  // logarithm (a cold light normalised to its illuminance: e^690 at 25 K, e^25900 at 1 K)
  // is no number at all, while the product is an ordinary one: combine them in logarithms
  // there (docs/physics.md section 3), so that the direct quadrature, the closed form and
  // the light's normalisation all sum the same nodes.
  if (plain_ && b >= std::numeric_limits<double>::min()) return scale_ * b;
  if (!(lambda_m > 0.0) || !(t_ > 0.0)) return 0.0;
  return std::exp(log_value(lambda_m));
}
void PlanckSpectrum::sample(std::span<const double> lambda_m, std::span<double> out) const {
  for (std::size_t i = 0; i < lambda_m.size(); ++i)
    out[i] = value(lambda_m[i]);
}
double PlanckSpectrum::log_value(double lambda_m) const {
  return log_scale_ + log_planck_radiance(lambda_m, t_);
}
std::string PlanckSpectrum::describe() const {
  return "planck T=" + num(t_) + " K" + (plain_ ? scale_text(scale_) : ", scale " + exp_text(log_scale_));
}
SpectrumPtr PlanckSpectrum::scaled(double k) const {
  // A plain scale keeps the product it always was (the same bits) where that is a normal
  // number (or a factor is not positive); otherwise the logarithms add.
  const double p = scale_ * k;
  if (plain_ &&
      (!(k > 0.0) || !(scale_ > 0.0) || (std::isfinite(p) && p >= std::numeric_limits<double>::min())))
    return std::make_shared<PlanckSpectrum>(t_, p);
  return std::make_shared<PlanckSpectrum>(t_, LogScale{log_scale_ + std::log(k)});
}
SpectrumPtr PlanckSpectrum::scaled_log(double log_k) const {
  if (normal_exp(log_k)) return scaled(std::exp(log_k));
  return std::make_shared<PlanckSpectrum>(t_, LogScale{log_scale_ + log_k});
}

double RayleighJeansSpectrum::value(double lambda_m) const {
  return scale_ * rayleigh_jeans_radiance(lambda_m, t_);
}
void RayleighJeansSpectrum::sample(std::span<const double> lambda_m, std::span<double> out) const {
  for (std::size_t i = 0; i < lambda_m.size(); ++i)
    out[i] = scale_ * rayleigh_jeans_radiance(lambda_m[i], t_);
}
double RayleighJeansSpectrum::log_value(double lambda_m) const {
  return std::log(scale_) + log_rayleigh_jeans_radiance(lambda_m, t_);
}
std::string RayleighJeansSpectrum::describe() const {
  return "rayleigh-jeans T=" + num(t_) + " K" + scale_text(scale_);
}
SpectrumPtr RayleighJeansSpectrum::scaled(double k) const {
  return std::make_shared<RayleighJeansSpectrum>(t_, scale_ * k);
}

void ProductSpectrum::sample(std::span<const double> lambda_m, std::span<double> out) const {
  // A fixed block on the stack: no allocation, and nested products each have their own.
  constexpr std::size_t kBlock = 128;
  double b[kBlock];
  for (std::size_t i = 0; i < lambda_m.size(); i += kBlock) {
    const std::size_t n = std::min(kBlock, lambda_m.size() - i);
    const std::span<double> o = out.subspan(i, n);
    a_->sample(lambda_m.subspan(i, n), o);
    b_->sample(lambda_m.subspan(i, n), std::span<double>(b, n));
    for (std::size_t k = 0; k < n; ++k)
      o[k] = scale_ * o[k] * b[k]; // the order of value(): (scale a) b
  }
}
std::string ProductSpectrum::describe() const {
  return num(scale_) + " * (" + a_->describe() + ") * (" + b_->describe() + ")";
}
SpectrumPtr ProductSpectrum::scaled(double k) const {
  return std::make_shared<ProductSpectrum>(a_, b_, scale_ * k);
}

std::optional<std::vector<double>> ProductSpectrum::breakpoints_m() const {
  std::optional<std::vector<double>> a = a_->breakpoints_m(), b = b_->breakpoints_m();
  if (!a || !b) return std::nullopt;
  a->insert(a->end(), b->begin(), b->end());
  std::sort(a->begin(), a->end());
  a->erase(std::unique(a->begin(), a->end()), a->end());
  return a;
}

} // namespace relray::spectral
