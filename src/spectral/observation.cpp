#include "relray/spectral/observation.h"

#include "relray/spectral/constants.h"
#include "relray/spectral/log_doppler_table.h"
#include "relray/spectral/observed.h"
#include "relray/spectral/planck_table.h"

#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace relray::spectral {

namespace {

// D^p for the exponents the switches produce, without under/overflow of intermediate
// powers: exact repeated products in the usual range, exp(p log D) outside it.
double power(double D, int p) {
  if (p == 0 || D == 1.0) return 1.0;
  if (moderate_doppler(D)) return std::pow(D, double(p));
  return std::exp(double(p) * std::log(D));
}

// m * v where m may overflow on its own although the product is finite: combine
// logarithms per component (the vectors here are non-negative sums of weights).
glm::dvec3 scaled(const glm::dvec3& v, double D, int p) {
  const double m = power(D, p);
  // Normal factors multiply directly; overflowed, underflowed or subnormal ones (which
  // would lose relative precision) go through logarithms.
  if (std::isfinite(m) && m >= std::numeric_limits<double>::min()) return m * v;
  glm::dvec3 r;
  for (int i = 0; i < 3; ++i)
    r[i] = v[i] > 0.0 ? std::exp(std::log(v[i]) + double(p) * std::log(D)) : 0.0;
  return r;
}

class DirectQuadrature final : public Observation {
public:
  DirectQuadrature(SpectrumPtr s, const SpectralQuadrature& q, const relativity::Effects& fx)
      : s_(std::move(s)), q_(q), fx_(fx) {}
  glm::dvec3 xyz(double D) const override { return observed_xyz(*s_, D, fx_, q_); }
  glm::dvec3 log_xyz(double D) const override { return observed_log_xyz(*s_, D, fx_, q_); }
  std::string method() const override { return "direct quadrature"; }
  bool is_direct_quadrature() const override { return true; }

private:
  SpectrumPtr s_;
  const SpectralQuadrature& q_;
  relativity::Effects fx_;
};

// Planck: the observed radiance at node j is D^p' B(lambda_j, T') with T' = T/D when the
// Doppler switch is on (T' = T otherwise) and p' = 0 (full), 5 (Doppler only), -4
// (searchlight only) or 0 (neither): D^-5 B(l/D, T) = B(l, T/D) and B(l/D, T) = D^5 B(l, T/D).
class PlanckObservation final : public Observation {
public:
  PlanckObservation(const PlanckSpectrum& s, const SpectralQuadrature& q, const relativity::Effects& fx)
      : doppler_(fx.doppler) {
    power_ = fx.radiance_exponent() + (fx.doppler ? 5 : 0); // q = 5 (Effects::radiance_exponent)
    const std::vector<double>& l = q.wavelengths_m();
    for (size_t j = 0; j < l.size(); ++j) {
      // log(s 2hc^2 lambda^-5): a cold light normalised to its illuminance has a scale
      // s ~ exp(690) (25 K at 1000 lux; e^25900 at 1 K, held only as its logarithm), so
      // s 2hc^2 lambda^-5 alone can overflow double although every A_j / expm1(c_j D) it
      // produces is an ordinary number.
      lg_.push_back(s.log_scale() + std::log(2.0 * kPlanck * kLightSpeed * kLightSpeed) -
                    5.0 * std::log(l[j]));
      const glm::dvec3& w = q.weights()[j];
      a_.push_back(w * std::exp(lg_.back()));
      w_.push_back(w);
      lw_.push_back(glm::dvec3(w.x > 0.0 ? std::log(w.x) : -kInf, w.y > 0.0 ? std::log(w.y) : -kInf,
                               w.z > 0.0 ? std::log(w.z) : -kInf));
      c_.push_back(kPlanck * kLightSpeed / (l[j] * kBoltzmann * s.temperature()));
      for (int c = 0; c < 3; ++c)
        products_finite_ = products_finite_ && std::isfinite(a_.back()[c]);
    }
  }
  glm::dvec3 xyz(double D) const override {
    const double k = doppler_ ? D : 1.0; // x_j = c_j / (T'/T) = c_j D
    if (products_finite_ && (power_ == 0 || moderate_doppler(D))) {
      glm::dvec3 sum(0.0);
      for (size_t j = 0; j < a_.size(); ++j) {
        const double x = c_[j] * k;
        // A_j / expm1(x) < exp(lg_j - x): below the smallest double, nothing left. (Beyond
        // x ~ 709.8 expm1 is inf and the quotient 0, never NaN.)
        if (x - lg_[j] > 745.0) continue;
        // Beyond x = 700 expm1(x) = e^x to double precision, and it overflows past 709.8
        // while A_j e^-x may still be an ordinary number (huge scales): take it in logs.
        sum += x > 700.0 ? w_[j] * std::exp(lg_[j] - x) : a_[j] / std::expm1(x);
      }
      return scaled(sum, D, power_);
    }
    // Extreme D with a power of D left over (Doppler-only or searchlight-only switches),
    // or a scale whose products A_j overflow: combine per node in logarithms,
    // log(expm1(x)) = x + log(1 - exp(-x)) for x > 1.
    const double lp = power_ == 0 ? 0.0 : double(power_) * std::log(D);
    glm::dvec3 sum(0.0);
    for (size_t j = 0; j < a_.size(); ++j) {
      const double x = c_[j] * k;
      const double lx = x > 1.0 ? x + std::log(-std::expm1(-x)) : std::log(std::expm1(x));
      for (int c = 0; c < 3; ++c)
        if (lw_[j][c] > -kInf) sum[c] += std::exp(lw_[j][c] + lg_[j] - lx + lp);
    }
    return sum;
  }
  glm::dvec3 log_xyz(double D) const override {
    // The per-node logarithms of xyz's last branch, summed by LogSum.
    const double k = doppler_ ? D : 1.0;
    const double lp = power_ == 0 || D == 1.0 ? 0.0 : double(power_) * std::log(D);
    LogSum sum[3];
    for (size_t j = 0; j < a_.size(); ++j) {
      const double x = c_[j] * k;
      const double lx = x > 1.0 ? x + std::log(-std::expm1(-x)) : std::log(std::expm1(x));
      for (int c = 0; c < 3; ++c)
        if (lw_[j][c] > -kInf) sum[c].add(lw_[j][c] + lg_[j] - lx + lp);
    }
    return {sum[0].value(), sum[1].value(), sum[2].value()};
  }
  std::string method() const override { return "planck closed form B(lambda', T/D)"; }

private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  bool doppler_;
  int power_ = 0;
  bool products_finite_ = true;
  std::vector<glm::dvec3> a_, w_, lw_; // A_j = W_j exp(lg_j), W_j, and log W_j per component
  std::vector<double> lg_, c_;
};

// Planck through the quadrature's table: XYZ_c = s F_c(T') D^p', T' = T/D with the
// Doppler switch (T otherwise), p' as for PlanckObservation; all in logarithms, so no
// scale or Doppler factor overflows on the way (planck_table.h).
class PlanckTableObservation final : public Observation {
public:
  // The quadrature's whole table, shared by its Planck terms.
  PlanckTableObservation(const PlanckSpectrum& s, const SpectralQuadrature& q, const relativity::Effects& fx)
      : table_(q.planck_table()), light_(light(s, fx)) {}
  // The part of the table over T' = T / D for D in [d_lo, d_hi] only (T alone without the
  // Doppler switch): a few dozen nodes for a sequence job instead of the whole T' range.
  PlanckTableObservation(const PlanckSpectrum& s, const SpectralQuadrature& q, const relativity::Effects& fx,
                         double d_lo, double d_hi, bool own_bound)
      : table_(q.planck_table_part(std::log(s.temperature()) - (fx.doppler ? std::log(d_hi) : 0.0),
                                   std::log(s.temperature()) - (fx.doppler ? std::log(d_lo) : 0.0),
                                   own_bound)),
        light_(light(s, fx)) {}
  // One sample through the batch (the same bits as a sample of a batch: every path that
  // observes this term agrees).
  glm::dvec3 xyz(double D) const override {
    glm::dvec3 v;
    table_.observed_xyz(light_, std::span<const double>(&D, 1), std::span<glm::dvec3>(&v, 1));
    return v;
  }
  void xyz_batch(std::span<const double> D, std::span<glm::dvec3> out) const override {
    table_.observed_xyz(light_, D, out);
  }
  glm::dvec3 log_xyz(double D) const override {
    return table_.observed_log_xyz(light_, D, D == 1.0 ? 0.0 : std::log(D));
  }
  std::string method() const override { return "planck table F(T/D)"; }
  // The table's bound, plus the rounding of ln s + ln F: where the product is an ordinary
  // number the two are of one size, |ln s| (e^17340 for a 1 K light at 1000 lux), each
  // rounded to a few ulps of it, so exp of their sum is off by ~eps |ln s| relative:
  // 3e-11 at 1 K, 3e-5 at 1e-6 K, where a light that cold is no longer rendered within
  // the tolerance (and its bound says so). Plus the batch's own rounding (its exp and log:
  // PlanckTable::batch_rounding_bound).
  double error_bound() const override {
    return table_.relative_error_bound() + kLogRounding * std::abs(light_.log_s) +
           table_.batch_rounding_bound(light_.power);
  }

private:
  static PlanckTable::Light light(const PlanckSpectrum& s, const relativity::Effects& fx) {
    PlanckTable::Light l;
    l.log_s = s.log_scale();
    l.log_t = std::log(s.temperature());
    l.inv_t = 1.0 / s.temperature();
    l.doppler = fx.doppler;
    l.power = fx.radiance_exponent() + (fx.doppler ? 5 : 0); // q = 5 (Effects::radiance_exponent)
    return l;
  }
  static constexpr double kLogRounding = 8.0 * std::numeric_limits<double>::epsilon();
  const PlanckTable& table_;
  PlanckTable::Light light_;
};

// L = s lambda^-q (Rayleigh-Jeans: q = 4) or a constant (q = 0): every switch setting
// gives D^p times the rest-frame sum, p = q - 5 (full), q (Doppler only), -4, 0.
class PowerLawObservation final : public Observation {
public:
  PowerLawObservation(const SmoothSpectrum& s, int q, const SpectralQuadrature& quad,
                      const relativity::Effects& fx, std::string name)
      : name_(std::move(name)) {
    for (size_t j = 0; j < quad.wavelengths_m().size(); ++j)
      rest_ += quad.weights()[j] * s.value(quad.wavelengths_m()[j]);
    // L(lambda'/D) = D^q L(lambda') for L ~ lambda^-q.
    power_ = fx.radiance_exponent() + (fx.doppler ? q : 0);
  }
  glm::dvec3 xyz(double D) const override { return scaled(rest_, D, power_); }
  glm::dvec3 log_xyz(double D) const override {
    const double lp = power_ == 0 || D == 1.0 ? 0.0 : double(power_) * std::log(D);
    return glm::dvec3(std::log(rest_.x), std::log(rest_.y), std::log(rest_.z)) + lp;
  }
  std::string method() const override { return name_; }

private:
  glm::dvec3 rest_{0.0};
  int power_ = 0;
  std::string name_;
};

} // namespace

void Observation::xyz_batch(std::span<const double> D, std::span<glm::dvec3> out) const {
  for (size_t i = 0; i < D.size(); ++i)
    out[i] = xyz(D[i]);
}

glm::dvec3 Observation::log_xyz(double D) const {
  const glm::dvec3 v = xyz(D);
  return glm::dvec3(std::log(v.x), std::log(v.y), std::log(v.z));
}

// The closed forms each spectrum kind offers (spectrum.h); the default is none.
std::unique_ptr<const Observation> SmoothSpectrum::closed_form(const SpectralQuadrature&,
                                                               const relativity::Effects&) const {
  return nullptr;
}

std::unique_ptr<const Observation> PlanckSpectrum::closed_form(const SpectralQuadrature& q,
                                                               const relativity::Effects& fx) const {
  // The table needs logarithms of T and the scale (a scale beyond double's range is one:
  // it is held as its logarithm); anything else keeps the per-node sum.
  if (temperature() > 0.0 && std::isfinite(log_scale()) && std::isfinite(temperature()))
    return std::make_unique<PlanckTableObservation>(*this, q, fx);
  return std::make_unique<PlanckObservation>(*this, q, fx);
}

std::unique_ptr<const Observation> RayleighJeansSpectrum::closed_form(const SpectralQuadrature& q,
                                                                      const relativity::Effects& fx) const {
  return std::make_unique<PowerLawObservation>(*this, 4, q, fx, "rayleigh-jeans: D^p x constant XYZ");
}

std::unique_ptr<const Observation> ConstantSpectrum::closed_form(const SpectralQuadrature& q,
                                                                 const relativity::Effects& fx) const {
  return std::make_unique<PowerLawObservation>(*this, 0, q, fx, "constant: D^p x constant XYZ");
}

std::unique_ptr<const Observation> make_observation(const SpectrumPtr& spectrum, const SpectralQuadrature& q,
                                                    const relativity::Effects& fx, bool closed_forms) {
  if (closed_forms)
    if (std::unique_ptr<const Observation> exact = spectrum->closed_form(q, fx)) return exact;
  return std::make_unique<DirectQuadrature>(spectrum, q, fx);
}

std::unique_ptr<const Observation> make_observation(const SpectrumPtr& spectrum, const SpectralQuadrature& q,
                                                    const relativity::Effects& fx, bool closed_forms,
                                                    const ObservationRange& range) {
  if (closed_forms) {
    // A sequence job's Planck term: the part of the table its frames need.
    if (const auto* p = dynamic_cast<const PlanckSpectrum*>(spectrum.get());
        p && range.part_d_hi > 0.0 && range.part_d_lo > 0.0 && p->temperature() > 0.0 &&
        std::isfinite(p->temperature()) && std::isfinite(p->log_scale()))
      return std::make_unique<PlanckTableObservation>(*p, q, fx, range.part_d_lo, range.part_d_hi,
                                                      range.part_own_bound);
    if (std::unique_ptr<const Observation> exact = spectrum->closed_form(q, fx)) return exact;
    if (range.d_hi > 0.0 && q.size() >= kMinTableNodes && range.expected_samples > 0.0)
      if (std::unique_ptr<const Observation> table =
              LogDopplerTable::build(spectrum, q, fx, range.d_lo, range.d_hi, 0.25 * range.expected_samples))
        return table;
  }
  return std::make_unique<DirectQuadrature>(spectrum, q, fx);
}

} // namespace relray::spectral
