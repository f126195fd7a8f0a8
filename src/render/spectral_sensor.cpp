#include "relray/render/spectral_sensor.h"

#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/render/shading.h"
#include "relray/spectral/observed.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>
#include <optional>

namespace relray::render {

namespace {

// rho(lambda) times a lit term's spectrum, on the stack for one observation per hit.
class HitReflected final : public spectral::SmoothSpectrum {
public:
  HitReflected(const spectral::SigmoidPolynomial& rho, const spectral::SmoothSpectrum& lit)
      : rho_(rho), lit_(lit) {}
  double value(double lambda_m) const override { return rho_(lambda_m * 1e9) * lit_.value(lambda_m); }
  double log_value(double lambda_m) const override {
    return rho_.log_value(lambda_m * 1e9) + lit_.log_value(lambda_m);
  }
  std::string describe() const override { return "per-hit reflectance x (" + lit_.describe() + ")"; }

private:
  const spectral::SigmoidPolynomial& rho_;
  const spectral::SmoothSpectrum& lit_;
};

} // namespace

glm::dvec3 SpectralSensor::observe_reflected(const RadianceTerm& t, const spectral::SigmoidPolynomial& rho,
                                             double D) const {
  // The kernel table where it covers D (bind built it: method "auto"); its sum is finite for
  // finite coefficients, else (or outside its range) direct quadrature.
  if (t.reflected && t.reflected->covers(D)) {
    const glm::dvec3 r = t.reflected->xyz(rho, D);
    if (std::isfinite(r.x + r.y + r.z)) return r;
  }
  const HitReflected s(rho, *t.smooth);
  // The term's quadrature exists (bind built it), so this lookup only reads the map.
  return spectral::observed_xyz(s, D, effects_, quadrature(t.nodes > 0 ? t.nodes : policy_.samples));
}

void SpectralSensor::observe_reflected(const RadianceTerm& t,
                                       std::span<const spectral::SigmoidPolynomial> rho,
                                       std::span<const double> D, std::span<glm::dvec3> out) const {
  if (t.reflected) t.reflected->xyz(rho, D, out);
  // Where the table does not cover D or its sum is not finite, the single form (which
  // then takes direct quadrature, as it does on its own).
  for (size_t i = 0; i < D.size(); ++i)
    if (!t.reflected || !std::isfinite(out[i].x + out[i].y + out[i].z))
      out[i] = observe_reflected(t, rho[i], D[i]);
}

glm::dvec3 SpectralSensor::observe_reflected_log(const RadianceTerm& t,
                                                 const spectral::SigmoidPolynomial& rho, double D) const {
  const HitReflected s(rho, *t.smooth);
  return spectral::observed_log_xyz(s, D, effects_, quadrature(t.nodes > 0 ? t.nodes : policy_.samples));
}

SpectralSensor::SpectralSensor(const spectral::ColorMatchingFunctions& cmf, const SpectralPolicy& policy,
                               const relativity::Effects& fx, bool closed_forms)
    : cmf_(cmf), policy_(policy), effects_(fx), closed_forms_(closed_forms),
      probes_(policy.view_d_hi > 0.0 ? spectral::doppler_probes(policy.view_d_lo, policy.view_d_hi, fx)
                                     : spectral::doppler_probes(policy.rapidity, fx)) {
  policy_.max_samples = std::max(policy_.max_samples, policy_.samples);
  quadrature(policy_.samples);
}

const spectral::SpectralQuadrature& SpectralSensor::quadrature(int nodes) const {
  std::unique_ptr<const spectral::SpectralQuadrature>& q = quadratures_[nodes];
  if (!q) q = std::make_unique<const spectral::SpectralQuadrature>(cmf_, nodes);
  return *q;
}

SpectralSensor::Choice SpectralSensor::choose(const spectral::SmoothSpectrum& s,
                                              const std::vector<double>& probes, int min_nodes) const {
  Choice c;
  int n = std::max(policy_.samples, min_nodes);
  for (;;) {
    // The half-node partner of N nodes is (N + 1) / 2: for N = 2M - 1 the same nodes
    // every other one, so the ladder re-uses every quadrature it builds.
    c.nodes = n;
    c.error =
        spectral::quadrature_error(s, quadrature(n), quadrature(std::max(2, (n + 1) / 2)), probes, effects_);
    c.within_tolerance = c.error.relative <= policy_.tolerance;
    if (c.within_tolerance || 2 * n - 1 > policy_.max_samples) return c;
    n = 2 * n - 1;
  }
}

double SpectralSensor::luminous(const spectral::SmoothSpectrum& s, int nodes) const {
  const spectral::SpectralQuadrature& q = quadrature(nodes);
  double sum = 0.0; // the weights carry K_m and d lambda
  for (size_t j = 0; j < q.wavelengths_m().size(); ++j)
    sum += q.weights()[j].y * s.value(q.wavelengths_m()[j]);
  return sum;
}

double SpectralSensor::log_luminous(const spectral::SmoothSpectrum& s, int nodes) const {
  const spectral::SpectralQuadrature& q = quadrature(nodes);
  spectral::LogSum sum;
  for (size_t j = 0; j < q.wavelengths_m().size(); ++j)
    if (q.weights()[j].y > 0.0) sum.add(std::log(q.weights()[j].y) + s.log_value(q.wavelengths_m()[j]));
  return sum.value();
}

void SpectralSensor::bind(ShadingModel& m) const {
  std::map<std::pair<const spectral::SmoothSpectrum*, int>, std::shared_ptr<const spectral::ReflectedKernel>>
      kernels;
  auto bind_term = [&](RadianceTerm& t, int min_nodes, bool per_hit) {
    if (t.is_lines()) {
      if (closed_forms_ && t.modulation) {
        // observed_xyz(lines, modulation) forms K_m * (w_i * modulation(lambda_i)).
        t.modulated_lines = t.lines;
        for (spectral::SpectralLine& l : t.modulated_lines.lines)
          l.weight = l.weight * t.modulation->value(l.lambda_m);
        t.premodulated = true;
      }
      return;
    }
    const Choice c = choose(*t.smooth, probes_, min_nodes);
    t.nodes = c.nodes;
    t.error = c.error;
    t.within_tolerance = c.within_tolerance;
    // The D range its bound covers: the camera's view, else the whole sphere at the rapidity.
    spectral::ObservationRange range;
    if (policy_.view_d_hi > 0.0) {
      range.d_lo = policy_.view_d_lo;
      range.d_hi = policy_.view_d_hi;
    } else {
      range.d_lo = std::exp(-policy_.rapidity);
      range.d_hi = std::exp(policy_.rapidity);
    }
    range.expected_samples = policy_.expected_samples;
    if (policy_.view_d_hi <= 0.0 && policy_.part_rapidity >= 0.0) {
      const double part = std::min(policy_.part_rapidity, policy_.rapidity);
      range.part_d_lo = std::exp(-part);
      range.part_d_hi = std::exp(part);
    }
    t.observation = spectral::make_observation(t.smooth, quadrature(c.nodes), effects_, closed_forms_, range);
    // A fast path's own bound against direct quadrature adds to the quadrature's.
    t.error.relative += t.observation->error_bound();
    t.within_tolerance = t.error.relative <= policy_.tolerance;
    if (per_hit && closed_forms_) {
      // A per-hit colour multiplies this term (observe_reflected): its kernel over the
      // prepared D range (for a sequence job the whole worldline's, not its part's: jobs
      // that split a sequence differently must build the same grid, hence the same bits),
      // where the build costs at most a quarter of the direct quadratures the render is
      // expected to take (make_observation's rule); its own bound adds to the term's.
      const double lo = range.d_lo, hi = range.d_hi;
      const double budget = 0.25 * policy_.expected_samples * double(c.nodes);
      // One kernel per spectrum object and node count: the textured materials of a light
      // share their term's spectrum (prepare_shading), so they share its kernel.
      auto [it, fresh] = kernels.try_emplace({t.smooth.get(), c.nodes});
      if (fresh)
        it->second =
            spectral::ReflectedKernel::build(t.smooth, quadrature(c.nodes), effects_, lo, hi, budget);
      t.reflected = it->second;
      if (t.reflected) {
        t.error.relative += t.reflected->error_bound();
        t.within_tolerance = t.error.relative <= policy_.tolerance;
      }
    }
  };
  for (PreparedMaterial& pm : m.materials) {
    bind_term(pm.emission, 0, pm.per_hit_emission);
    // A lit term has at least its light's nodes, so that at rest it reproduces the light's
    // normalisation (grey rho facing E lux gives Y = rho E / pi).
    for (size_t l = 0; l < pm.per_light.size(); ++l)
      bind_term(pm.per_light[l], l < m.lights.size() ? m.lights[l].nodes : 0, pm.per_hit_reflectance);
  }
  if (m.has_background) bind_term(m.background, 0, false);
}

glm::dvec3 SpectralSensor::observe(const RadianceTerm& t, double D) const {
  if (t.observation) return t.observation->xyz(D);
  if (t.smooth) return spectral::observed_xyz(*t.smooth, D, effects_, quadrature());
  if (t.premodulated)
    return t.line_scale * spectral::observed_xyz(t.modulated_lines, nullptr, D, effects_, cmf_);
  return t.line_scale * spectral::observed_xyz(t.lines, t.modulation.get(), D, effects_, cmf_);
}

void SpectralSensor::observe(const RadianceTerm& t, std::span<const double> D,
                             std::span<glm::dvec3> out) const {
  if (t.observation) return t.observation->xyz_batch(D, out);
  for (size_t i = 0; i < D.size(); ++i)
    out[i] = observe(t, D[i]);
}

glm::dvec3 SpectralSensor::observe_log(const RadianceTerm& t, double D) const {
  if (t.observation) return t.observation->log_xyz(D);
  if (t.smooth) return spectral::observed_log_xyz(*t.smooth, D, effects_, quadrature());
  return std::log(t.line_scale) + spectral::observed_log_xyz(t.lines, t.modulation.get(), D, effects_, cmf_);
}

// The Doppler factors the camera's pixels can see. D = e^-eta + 2 sinh(eta) sin^2(alpha / 2)
// (aberration.h, with 1 - mu' = 2 sin^2(alpha / 2)) increases with the angle alpha between
// the viewing direction (in S') and the direction of motion n, so the view's D range is
// D(alpha_min) .. D(alpha_max). The angles are smooth in the film point, where ln D is not
// (near n at eta = 700 it changes by hundreds between neighbouring pixels): they are taken on
// a 65 x 65 grid of film points, edges included, and widened by twice the largest angle
// between grid neighbours (a film point is within a cell diagonal of a grid point), then
// mapped to D, computed without overflow to eta = 700 (sinh(700) ~ 5e303).
std::pair<double, double> camera_view_doppler_range(const scene::CameraDesc& cam) {
  if (cam.velocity.at_rest()) return {1.0, 1.0};
  const auto projection = camera::make_projection(cam);
  const camera::Observer observer = camera::Observer::from_camera(cam);
  const glm::dvec3 n = cam.velocity.direction();
  const auto angle = [](const glm::dvec3& a, const glm::dvec3& b) {
    return 2.0 * std::asin(std::min(1.0, 0.5 * glm::length(a - b))); // stable near 0 and pi
  };
  constexpr int kGrid = 64;
  double lo = INFINITY, hi = -INFINITY, step = 0.0;
  std::vector<std::optional<glm::dvec3>> prev(kGrid + 1);
  for (int j = 0; j <= kGrid; ++j)
    for (int i = 0; i <= kGrid; ++i) {
      const double x = projection->width() * double(i) / kGrid, y = projection->height() * double(j) / kGrid;
      std::optional<glm::dvec3> d = projection->direction(x, y);
      if (d) {
        d = observer.to_frame(*d);
        const double a = angle(*d, n);
        lo = std::min(lo, a);
        hi = std::max(hi, a);
        if (i > 0 && prev[size_t(i - 1)]) step = std::max(step, angle(*d, *prev[size_t(i - 1)]));
        if (j > 0 && prev[size_t(i)]) step = std::max(step, angle(*d, *prev[size_t(i)]));
      }
      // prev[i - 1] is this row's left neighbour, prev[i] (before this write) the row above.
      prev[size_t(i)] = d;
    }
  if (!(hi >= 0.0)) return {0.0, 0.0}; // no ray at all: the whole sphere
  const double eta = cam.velocity.rapidity();
  const auto doppler = [eta](double alpha) {
    const double s = std::sin(0.5 * std::clamp(alpha, 0.0, std::numbers::pi));
    return std::exp(-eta) + 2.0 * std::sinh(eta) * (s * s);
  };
  return {doppler(lo - 2.0 * step), doppler(hi + 2.0 * step)};
}

} // namespace relray::render
