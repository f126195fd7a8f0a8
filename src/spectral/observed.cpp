#include "relray/spectral/observed.h"

#include "relray/spectral/constants.h"

#include <cmath>
#include <span>
#include <vector>

namespace relray::spectral {

namespace {

// The exponent p of the radiance factor D^p for smooth spectra under the switches.
double smooth_exponent(const relativity::Effects& fx) { return double(fx.radiance_exponent()); }

// The exponent for a line's weight: the delta function's Jacobian D on top when shifted
// (q = 1): D^-4 with the searchlight, D with Doppler alone, 1 with neither.
double line_exponent(const relativity::Effects& fx) {
  return double(fx.radiance_exponent() + (fx.doppler ? 1 : 0));
}

// Per-thread buffer for the node arguments and values of direct quadrature: grown to
// the largest quadrature once, then reused, so a call allocates nothing. A sample()
// that itself runs a quadrature (re-entry on the same thread) gets its own vector.
class NodeScratch {
public:
  explicit NodeScratch(std::size_t n) {
    if (shared().busy) {
      own_.resize(n);
      data_ = own_.data();
      return;
    }
    Shared& sh = shared();
    if (sh.buffer.size() < n) sh.buffer.resize(n);
    sh.busy = true;
    held_ = true;
    data_ = sh.buffer.data();
  }
  ~NodeScratch() {
    if (held_) shared().busy = false;
  }
  NodeScratch(const NodeScratch&) = delete;
  NodeScratch& operator=(const NodeScratch&) = delete;
  std::span<double> span(std::size_t offset, std::size_t n) const { return {data_ + offset, n}; }

private:
  struct Shared {
    std::vector<double> buffer;
    bool busy = false;
  };
  static Shared& shared() {
    thread_local Shared s;
    return s;
  }
  std::vector<double> own_;
  double* data_ = nullptr;
  bool held_ = false;
};

} // namespace

SmoothTransform smooth_transform(double D, const relativity::Effects& fx) {
  if (D == 1.0) return {1.0, 1.0}; // observer at rest or a ray across the motion
  return {fx.doppler ? 1.0 / D : 1.0, std::pow(D, smooth_exponent(fx))};
}

glm::dvec3 observed_xyz(const SmoothSpectrum& s, double D, const relativity::Effects& fx,
                        const SpectralQuadrature& q) {
  const std::vector<double>& lambda = q.wavelengths_m();
  const std::vector<glm::dvec3>& w = q.weights();
  glm::dvec3 xyz(0.0);
  if (moderate_doppler(D)) {
    const SmoothTransform t = smooth_transform(D, fx);
    // Every node in one sample() call: arguments lambda'_j / D, then the values.
    const std::size_t n = lambda.size();
    NodeScratch scratch(2 * n);
    const std::span<double> args = scratch.span(0, n), values = scratch.span(n, n);
    for (std::size_t j = 0; j < n; ++j)
      args[j] = lambda[j] * t.arg_scale;
    s.sample(args, values);
    for (std::size_t j = 0; j < n; ++j)
      xyz += w[j] * values[j];
    const glm::dvec3 r = t.factor * xyz;
    // (Every component is >= 0: a finite sum means three finite ones.)
    if (std::isfinite(r.x + r.y + r.z)) return r;
    // A node value beyond double (a cold light's scale, held as its logarithm, times a
    // blue-shifted world wavelength) or a sum beyond it: per node in logarithms below, so
    // that a finite XYZ comes out finite, and one beyond double as inf, never NaN.
    xyz = glm::dvec3(0.0);
  }
  // Extreme Doppler factors (eta beyond ~69 along the motion): exp(log D^p + log L).
  const double arg = fx.doppler ? 1.0 / D : 1.0;
  const double log_factor = smooth_exponent(fx) * std::log(D);
  for (size_t j = 0; j < lambda.size(); ++j) {
    const double lv = log_factor + s.log_value(lambda[j] * arg);
    // Per component, skipping zero weights: 0 * exp(800) must stay 0, not become NaN.
    for (int c = 0; c < 3; ++c)
      if (w[j][c] > 0.0) xyz[c] += std::exp(std::log(w[j][c]) + lv);
  }
  return xyz;
}

glm::dvec3 observed_log_xyz(const SmoothSpectrum& s, double D, const relativity::Effects& fx,
                            const SpectralQuadrature& q) {
  const std::vector<double>& lambda = q.wavelengths_m();
  const std::vector<glm::dvec3>& w = q.weights();
  const double arg = !fx.doppler || D == 1.0 ? 1.0 : 1.0 / D;
  const double log_factor = D == 1.0 ? 0.0 : smooth_exponent(fx) * std::log(D);
  LogSum sum[3];
  for (size_t j = 0; j < lambda.size(); ++j) {
    const double lv = log_factor + s.log_value(lambda[j] * arg);
    for (int c = 0; c < 3; ++c)
      if (w[j][c] > 0.0) sum[c].add(std::log(w[j][c]) + lv);
  }
  return {sum[0].value(), sum[1].value(), sum[2].value()};
}

glm::dvec3 observed_xyz(const LineSpectrum& lines, const SmoothSpectrum* modulation, double D,
                        const relativity::Effects& fx, const ColorMatchingFunctions& cmf) {
  const bool shift = fx.doppler && D != 1.0;
  const double p = D == 1.0 ? 0.0 : line_exponent(fx);
  const bool plain = moderate_doppler(D);
  // D^-4 (the searchlight's, the common case) by products: within 2 ulps of pow's, at a
  // fraction of its cost, and no under/overflow for moderate D (D^4 within 1e+-120).
  const double d2 = D * D;
  const double factor = !plain ? 0.0 : p == -4.0 ? 1.0 / (d2 * d2) : std::pow(D, p);
  const double log_factor = plain ? 0.0 : p * std::log(D); // (only the extreme branch uses it)
  glm::dvec3 xyz(0.0);
  for (const SpectralLine& l : lines.lines) {
    const double lp = shift ? D * l.lambda_m : l.lambda_m;
    const glm::dvec3 c = cmf.at_nm(lp / kNanometre);
    if (c == glm::dvec3(0.0)) continue; // outside the visible: contributes nothing
    const double a = kLuminousEfficacy * (modulation ? l.weight * modulation->value(l.lambda_m) : l.weight);
    if (plain) {
      xyz += a * factor * c;
    } else {
      for (int k = 0; k < 3; ++k) // per component: a zero CMF value must not meet an inf
        if (c[k] > 0.0) xyz[k] += std::exp(std::log(a * c[k]) + log_factor);
    }
  }
  return xyz;
}

glm::dvec3 observed_log_xyz(const LineSpectrum& lines, const SmoothSpectrum* modulation, double D,
                            const relativity::Effects& fx, const ColorMatchingFunctions& cmf) {
  const bool shift = fx.doppler && D != 1.0;
  const double log_factor = D == 1.0 ? 0.0 : line_exponent(fx) * std::log(D);
  LogSum sum[3];
  for (const SpectralLine& l : lines.lines) {
    const glm::dvec3 c = cmf.at_nm((shift ? D * l.lambda_m : l.lambda_m) / kNanometre);
    // K_m w_i modulation(lambda_i) D^p cmf_c(lambda'_i), the modulation from its logarithm
    // (a cold light's irradiance need not be a double).
    const double la =
        std::log(kLuminousEfficacy * l.weight) + (modulation ? modulation->log_value(l.lambda_m) : 0.0);
    for (int k = 0; k < 3; ++k)
      if (c[k] > 0.0) sum[k].add(la + std::log(c[k]) + log_factor);
  }
  return {sum[0].value(), sum[1].value(), sum[2].value()};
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
  for (const SpectralLine& l : lines.lines)
    sum += l.weight * cmf.at_nm(l.lambda_m / kNanometre).y;
  return kLuminousEfficacy * sum;
}

} // namespace relray::spectral
