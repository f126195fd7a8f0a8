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
#include "relray/render/spectral_sensor.h"
#include "relray/render/texture.h"
#include "relray/scene/scene.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/line_spectrum.h"
#include "relray/spectral/observation.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/quadrature_error.h"
#include "relray/spectral/reflected_kernel.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/spectrum.h"

#include <glm/vec3.hpp>
#include <map>
#include <memory>
#include <vector>

namespace relray::render {

// A world-frame spectral radiance: a smooth spectrum, or lines whose weights are scaled by
// line_scale * modulation(lambda_i).
struct RadianceTerm {
  spectral::SpectrumPtr smooth;
  spectral::LineSpectrum lines;
  spectral::SpectrumPtr modulation; // optional, lines only
  double line_scale = 1.0;
  // Method "auto": the lines with modulation(lambda_i) folded into their weights once
  // (it does not depend on D), so that a hit sums the CMF at the shifted lines only. The
  // same products as the per-hit sum, so the same bits (SpectralSensor::bind).
  bool premodulated = false;
  spectral::LineSpectrum modulated_lines;
  // The smooth spectrum bound to the render's quadrature (SpectralSensor::bind): its exact
  // closed form where one exists, else direct quadrature.
  std::shared_ptr<const spectral::Observation> observation;
  // For a term of a material with a per-hit reflectance or emission colour (method "auto"):
  // its kernel over ln D, so that a hit evaluates the sigmoid, not the light, per node
  // (spectral/reflected_kernel.h); null where it does not apply (direct quadrature).
  std::shared_ptr<const spectral::ReflectedKernel> reflected;
  // The wavelength nodes its observation uses and their estimated relative error over the
  // render's Doppler range (SpectralSensor::choose; 0 nodes for lines, which are exact).
  int nodes = 0;
  spectral::QuadratureError error;
  bool within_tolerance = true;
  bool is_lines() const { return !smooth; }
  std::string describe() const;
};

struct PreparedLight {
  glm::dvec3 to_light;              // unit, in S
  spectral::SpectrumPtr irradiance; // spectral irradiance normal to the light, W m^-3
  double scale = 1.0;               // irradiance = scale * (the light's unit-scale shape)
  // ln scale, which is what counts where the scale is beyond double's range (then `scale`
  // is inf or 0 and the irradiance holds the logarithm: SmoothSpectrum::scaled_log).
  double log_scale = 0.0;
  bool in_logs = false; // normalised in logarithms (prepare_shading), `scale` not used
  // Its normalisation: the nodes of the quadrature it was normalised with (the one that
  // renders it at rest) and that quadrature's bound on the shape at D = 1.
  int nodes = 0;
  spectral::QuadratureError error;
  bool within_tolerance = true;
};

struct PreparedMaterial {
  bool emitter = false;                // emission alone (a scene's emitter material)
  RadianceTerm emission;               // emitter, or the glTF emission when `emits`
  std::vector<RadianceTerm> per_light; // Lambert: rho E_l / pi for each light l
  // A glTF base colour that changes per hit (a texture, vertex colours: scene.h): the
  // terms are of reflectance 1, and each hit's reflectance is the RGB upsampling of
  // base.at(hit) (RgbToSpectrumTable::lookup), observed by SpectralSensor::observe_reflected.
  bool per_hit_reflectance = false;
  HitColour base;
  // glTF emission on top of the reflection (glTF 2.0 section 3.9.3): `emission` added to
  // the reflected light. With a texture (per_hit_emission) `emission` is the RGB radiance
  // of white at the material's luminance, and a hit's colour c = emission_colour.at(hit)
  // weights it by max(c) with the upsampled chromaticity c / max(c) as rho: the RGB
  // emitter spectrum of c (spectral::rgb_radiance_spectrum), per hit.
  bool emits = false;
  bool per_hit_emission = false;
  HitColour emission_colour;
};

struct ShadingModel {
  std::vector<PreparedLight> lights;
  std::vector<PreparedMaterial> materials;
  bool has_background = false;
  RadianceTerm background;
};

// Normalises each light to its illuminance in lux (K_m integral ybar E = lux) with the
// sensor's quadrature, the same sum that renders it, at the node count that keeps the
// light's shape within the tolerance, and builds the radiance terms (not yet bound:
// SpectralSensor::bind). A light whose illuminance per unit scale is beyond double's range
// (a Planck light of a few kelvin) is normalised in logarithms. Throws
// std::invalid_argument for a light whose spectrum has no luminous power at all (zero at
// every node with a ybar weight, such as a table that is zero over 360-830 nm).
ShadingModel prepare_shading(const scene::Scene& scene, const SpectralSensor& sensor);

} // namespace relray::render
