// World-frame radiance prepared from the scene description, and its observation.
//
// Lights and surfaces are both at rest in S, so a Lambert surface lit by a directional
// light reflects L(lambda) = rho(lambda) / pi * E(lambda) * cos(theta) * V
// (docs/physics.md section 3). Per (material, light) pair the spectral factor
// rho(lambda) E(lambda) / pi is fixed; only the scalar cos(theta) V changes per hit. So
// every pair is prepared once as a RadianceTerm, and a hit needs one observation per
// lit pair (the place where the render plan's fast spectral paths will plug in).
#pragma once

#include "relray/relativity/effects.h"
#include "relray/scene/scene.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/line_spectrum.h"
#include "relray/spectral/observation.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/spectrum.h"

#include <glm/vec3.hpp>
#include <vector>

namespace relray::render {

// A world-frame spectral radiance: a smooth spectrum, or lines whose weights are scaled by
// line_scale * modulation(lambda_i).
struct RadianceTerm {
  spectral::SpectrumPtr smooth;
  spectral::LineSpectrum lines;
  spectral::SpectrumPtr modulation; // optional, lines only
  double line_scale = 1.0;
  // The smooth spectrum bound to the render's quadrature (SpectralSensor::bind): its exact
  // closed form where one exists, else direct quadrature.
  std::shared_ptr<const spectral::Observation> observation;
  bool is_lines() const { return !smooth; }
  std::string describe() const;
};

// The spectral sensor: CIE colour-matching functions and the observer-frame wavelength
// quadrature, giving observed tristimulus values (Y in cd/m^2) of a term at Doppler
// factor D. (Not the moving observer: that is camera::Observer.)
class SpectralSensor {
public:
  // `closed_forms`: spectral method "auto" (exact closed forms per spectrum where they
  // exist) rather than "exact" (direct quadrature of every smooth spectrum).
  SpectralSensor(const spectral::ColorMatchingFunctions& cmf, int spectral_samples,
                 const relativity::Effects& fx, bool closed_forms);
  // Bound observations refer to this object's quadrature: not copyable or movable.
  SpectralSensor(const SpectralSensor&) = delete;
  SpectralSensor& operator=(const SpectralSensor&) = delete;
  // Binds every smooth term of the model to this observer's quadrature, once per render.
  void bind(struct ShadingModel& model) const;
  glm::dvec3 observe(const RadianceTerm& t, double D) const;
  const spectral::SpectralQuadrature& quadrature() const { return quadrature_; }
  const spectral::ColorMatchingFunctions& cmf() const { return cmf_; }

private:
  const spectral::ColorMatchingFunctions& cmf_;
  spectral::SpectralQuadrature quadrature_;
  relativity::Effects effects_;
  bool closed_forms_;
};

struct PreparedLight {
  glm::dvec3 to_light;              // unit, in S
  spectral::SpectrumPtr irradiance; // spectral irradiance normal to the light, W m^-3
  double scale = 1.0;               // irradiance = scale * (the light's unit-scale shape)
};

struct PreparedMaterial {
  bool emitter = false;
  RadianceTerm emission;               // emitter
  std::vector<RadianceTerm> per_light; // Lambert: rho E_l / pi for each light l
};

struct ShadingModel {
  std::vector<PreparedLight> lights;
  std::vector<PreparedMaterial> materials;
  bool has_background = false;
  RadianceTerm background;
};

// Normalises each light to its illuminance in lux (K_m integral ybar E = lux) and builds
// the radiance terms. Throws std::invalid_argument for a light whose spectrum has no
// luminous power (for example a Planck light far too cold to be seen).
ShadingModel prepare_shading(const scene::Scene& scene, const spectral::ColorMatchingFunctions& cmf);

} // namespace relray::render
