#include "relray/render/ray_query.h"

#include "relray/spectral/observed.h"

#include <cmath>
#include <limits>

namespace relray::render {

namespace {

// The plain sum of the terms' observations.
glm::dvec3 plain_sum(const PreparedScene& scene, const ShadedRay& s, double D) {
  glm::dvec3 xyz(0.0);
  for (const TermContribution& tc : s.terms)
    xyz += tc.weight * (tc.has_rho ? scene.sensor().observe_reflected(*tc.term, tc.rho, D)
                                   : scene.sensor().observe(*tc.term, D));
  return xyz;
}

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

} // namespace

glm::dvec3 observe_terms(const PreparedScene& scene, const ShadedRay& s, double D) {
  const glm::dvec3 xyz = plain_sum(scene, s, D);
  // As Li: a sum that is not finite again in logarithms, handed over in the film's form.
  return finite(xyz) ? xyz : overflowed_sample(observe_terms_log(scene, s, D));
}

bool add_observed_spectral_radiance(const PreparedScene& scene, const ShadedRay& s, double D,
                                    const std::vector<double>& wavelengths_nm, std::vector<double>& out) {
  const relativity::Effects& fx = scene.effects();
  const spectral::SmoothTransform tr = spectral::smooth_transform(D, fx);
  // log(tr.factor) without forming the factor, which can overflow (D^-5 at D = 1e-70).
  const int p = fx.radiance_exponent();
  const double log_factor = p != 0 ? double(p) * std::log(D) : 0.0;
  const bool moderate = spectral::moderate_doppler(D);
  bool lines = false;
  for (const TermContribution& tc : s.terms) {
    if (tc.term->is_lines()) {
      lines = true;
      continue;
    }
    for (size_t i = 0; i < wavelengths_nm.size(); ++i) {
      const double lw = wavelengths_nm[i] * 1e-9 * tr.arg_scale; // the world wavelength
      // factor * L; in logarithms where either leaves double's range (as
      // spectral::observed_xyz does, physics.md section 4). A per-hit reflectance
      // (textured glTF) multiplies the term of reflectance 1.
      const double rho = tc.has_rho ? tc.rho(lw * 1e9) : 1.0;
      double v = moderate ? tc.weight * rho * tr.factor * tc.term->smooth->value(lw) : 0.0;
      // (Also where a moderate D meets a value beyond double: a cold light's scale, held
      // as its logarithm, at a blue-shifted world wavelength.)
      if (!moderate || !std::isfinite(v))
        v = std::exp(std::log(tc.weight) + std::log(rho) + log_factor + tc.term->smooth->log_value(lw));
      out[i] += v;
    }
  }
  return lines;
}

RayAnswer query_ray(const PreparedScene& scene, const relativity::Velocity& velocity, double /*t*/,
                    const glm::dvec3& position, const glm::dvec3& d_obs,
                    const std::vector<double>& wavelengths_nm) {
  // The scene is static: the event's time changes nothing (docs/camera.md).
  const relativity::Effects& fx = scene.effects();
  const relativity::Aberration ab(velocity);
  RayAnswer a;
  // As the renderer does (render_frame.cpp): with aberration off the world ray is the
  // observer ray, and D is still that of the observer direction.
  a.world = fx.aberration ? ab.to_world(d_obs)
                          : relativity::AberratedDirection{d_obs, ab.doppler_from_observer(d_obs)};
  const double D = a.world.doppler; // the effect switches act in the observation
  const Integrator integrator(scene);
  IntegratorCounters c;
  const ShadedRay s =
      integrator.shade({position, a.world.direction, 0.0, std::numeric_limits<double>::infinity()}, c);
  a.hit = s.hit.hit;
  a.distance = s.hit.hit ? s.hit.t : 0.0;
  a.object = s.hit.hit ? s.hit.object : -1;
  a.material = s.material;
  a.spectral_radiance.assign(wavelengths_nm.size(), 0.0);
  // In full double precision: a sum that is not finite again in logarithms, each
  // component exp of its logarithm (inf only where it is beyond double).
  a.xyz = plain_sum(scene, s, D);
  if (!finite(a.xyz)) {
    const glm::dvec3 l = observe_terms_log(scene, s, D);
    a.xyz = glm::dvec3(std::exp(l.x), std::exp(l.y), std::exp(l.z));
  }
  a.has_lines = add_observed_spectral_radiance(scene, s, D, wavelengths_nm, a.spectral_radiance);
  return a;
}

} // namespace relray::render
