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
#include "relray/render/texture.h"
#include "relray/scene/scene.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/line_spectrum.h"
#include "relray/spectral/observation.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/quadrature_error.h"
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
  // The wavelength nodes its observation uses and their estimated relative error over the
  // render's Doppler range (SpectralSensor::choose; 0 nodes for lines, which are exact).
  int nodes = 0;
  spectral::QuadratureError error;
  bool within_tolerance = true;
  bool is_lines() const { return !smooth; }
  std::string describe() const;
};

// How the sensor chooses wavelength nodes per term (docs/physics.md section 4).
struct SpectralPolicy {
  int samples = 128;       // render.spectral.samples: the least node count of every term
  double tolerance = 1e-3; // relative quadrature error allowed per term
  int max_samples = 16384; // node counts are raised (N -> 2N - 1) up to this
  double rapidity = 0.0;   // the observer's: the Doppler range checked is [e^-eta, e^eta]
  // When view_d_hi > 0: the Doppler range the camera's own view can see (all its pixels'
  // directions), checked instead of the whole sphere [e^-eta, e^eta]; a render of another
  // observer (other orientation or velocity) falls outside it (render_plan reports that).
  double view_d_lo = 0.0, view_d_hi = 0.0;
  // A sequence job: the largest rapidity of the frames this process renders (<= rapidity),
  // or negative for all of [e^-eta, e^eta]. Node counts are still chosen for `rapidity`
  // (the whole worldline: every job chooses the same), but Planck tables are built only
  // for [e^-part, e^part] (ObservationRange::part_d_lo), so a job's set-up follows its frames.
  double part_rapidity = -1.0;
  // Pixels x spp of a frame: how many samples a term may take, for the choice of a ln D
  // table (spectral::make_observation); 0 (unknown) keeps direct quadrature.
  double expected_samples = 0.0;
};

// The spectral sensor: CIE colour-matching functions and the observer-frame wavelength
// quadratures, giving observed tristimulus values (Y in cd/m^2) of a term at Doppler
// factor D. (Not the moving observer: that is camera::Observer.) Each smooth term gets the
// least node count, from render.spectral.samples up, whose computed error bound
// (spectral/quadrature_error.h) over the render's Doppler range is within the tolerance.
class SpectralSensor {
public:
  // `closed_forms`: spectral method "auto" (exact closed forms per spectrum where they
  // exist) rather than "exact" (direct quadrature of every smooth spectrum).
  SpectralSensor(const spectral::ColorMatchingFunctions& cmf, const SpectralPolicy& policy,
                 const relativity::Effects& fx, bool closed_forms);
  SpectralSensor(const spectral::ColorMatchingFunctions& cmf, int spectral_samples,
                 const relativity::Effects& fx, bool closed_forms)
      : SpectralSensor(cmf, SpectralPolicy{spectral_samples}, fx, closed_forms) {}
  // Bound observations refer to this object's quadratures: not copyable or movable.
  SpectralSensor(const SpectralSensor&) = delete;
  SpectralSensor& operator=(const SpectralSensor&) = delete;
  // Binds every smooth term of the model to its quadrature, once per render (set-up only,
  // not thread-safe: it may build quadratures).
  void bind(struct ShadingModel& model) const;
  glm::dvec3 observe(const RadianceTerm& t, double D) const;
  // ln of observe's X, Y, Z (-inf for zero), finite where they overflow double (an
  // overflowing sample keeps its colour from these: render/integrator.cpp).
  glm::dvec3 observe_log(const RadianceTerm& t, double D) const;
  // A per-hit reflectance rho (a textured glTF base colour, RGB-upsampled) times a lit term
  // of reflectance 1 (t.smooth = E / pi): rho(lambda) t(lambda) observed at D by direct
  // quadrature at the term's nodes. Exact for that quadrature, just slower than the
  // prepared terms; it cannot be prepared, rho changing per hit.
  glm::dvec3 observe_reflected(const RadianceTerm& t, const spectral::SigmoidPolynomial& rho, double D) const;
  glm::dvec3 observe_reflected_log(const RadianceTerm& t, const spectral::SigmoidPolynomial& rho,
                                   double D) const;
  // The base quadrature (render.spectral.samples nodes).
  const spectral::SpectralQuadrature& quadrature() const { return *quadratures_.at(policy_.samples); }
  // The quadrature of `nodes` nodes, built on first use (set-up only).
  const spectral::SpectralQuadrature& quadrature(int nodes) const;
  const spectral::ColorMatchingFunctions& cmf() const { return cmf_; }
  const SpectralPolicy& policy() const { return policy_; }

  struct Choice {
    int nodes = 0;
    spectral::QuadratureError error;
    bool within_tolerance = true;
  };
  // The least node count >= max(samples, min_nodes) on the ladder N -> 2N - 1 whose bound
  // over `probes` is within the tolerance (or the largest one, marked not within it).
  Choice choose(const spectral::SmoothSpectrum& s, const std::vector<double>& probes,
                int min_nodes = 0) const;
  // The Doppler factors the render's terms are checked at (spectral::doppler_probes).
  const std::vector<double>& probes() const { return probes_; }
  // K_m sum_j W_j.y s(lambda_j) with the `nodes`-node quadrature: illuminance in lux of an
  // irradiance spectrum, as this sensor would render it.
  double luminous(const spectral::SmoothSpectrum& s, int nodes) const;
  // Its natural logarithm, from the logarithms of the nodes' values (LogSum): finite for a
  // light whose illuminance per unit scale is beyond double's range (a Planck light at a
  // few kelvin: e^-25900 at 1 K), -inf where no node sees light.
  double log_luminous(const spectral::SmoothSpectrum& s, int nodes) const;

private:
  const spectral::ColorMatchingFunctions& cmf_;
  SpectralPolicy policy_;
  mutable std::map<int, std::unique_ptr<const spectral::SpectralQuadrature>> quadratures_;
  relativity::Effects effects_;
  bool closed_forms_;
  std::vector<double> probes_;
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
