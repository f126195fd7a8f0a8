#include "relray/render/shading.h"

#include "relray/spectral/constants.h"
#include "relray/spectral/observed.h"
#include "relray/spectral/rgb_upsampling.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace relray::render {

using scene::SpectrumDesc;
using spectral::SpectrumPtr;

namespace {

// The unit-scale luminance (lux per unit scale) below which, or above its inverse, a light
// is normalised in logarithms: far inside double's range, so that every ordinary light
// keeps the plain quotient E / lum it always had (the same bits).
constexpr double kPlainLuminance = 1e-200;

// An emitter's or the background's radiance: scale times the described spectrum.
RadianceTerm emission_term(const SpectrumDesc& d, double scale) {
  RadianceTerm t;
  if (d.is_lines()) {
    t.lines = d.lines;
    t.line_scale = scale;
  } else {
    t.smooth = d.smooth->scaled(scale);
  }
  return t;
}

} // namespace

std::string RadianceTerm::describe() const {
  if (smooth) return smooth->describe();
  std::string s = lines.describe();
  if (modulation) s += " x (" + modulation->describe() + ")";
  return s + " x " + std::to_string(line_scale);
}

ShadingModel prepare_shading(const scene::Scene& sc, const SpectralSensor& sensor) {
  ShadingModel m;
  for (size_t i = 0; i < sc.lights.size(); ++i) {
    const scene::LightDesc& l = sc.lights[i];
    const SpectrumPtr& shape = l.spectrum.smooth; // at unit scale
    if (!shape)
      throw std::invalid_argument("lights[" + std::to_string(i) + "]: a light needs a smooth spectrum");
    // The light's spectral irradiance is at rest in S: its normalisation is decided at
    // D = 1, with the quadrature that will render it there (docs/physics.md section 3).
    const SpectralSensor::Choice c = sensor.choose(*shape, {1.0});
    const double lum = sensor.luminous(*shape, c.nodes);
    PreparedLight pl;
    pl.to_light = l.direction_to_light;
    if (lum >= kPlainLuminance && lum <= 1.0 / kPlainLuminance) {
      pl.scale = l.illuminance_lux / lum;
      pl.log_scale = std::log(pl.scale);
      pl.irradiance = shape->scaled(pl.scale);
    } else {
      // A light whose illuminance per unit scale is beyond double's range, or near its
      // ends (a Planck light at 23 K or below: e^-25900 lux per unit scale at 1 K), still
      // emits light: normalised in logarithms, ln s = ln E - ln(K_m sum_j W_j.y E_j)
      // (docs/physics.md sections 3-4). (Its node count was chosen on the same sums in
      // logarithms: spectral::quadrature_error.)
      const double log_lum = sensor.log_luminous(*shape, c.nodes);
      if (!std::isfinite(log_lum))
        throw std::invalid_argument("lights[" + std::to_string(i) +
                                    "].spectrum: emits no visible light (zero at every wavelength node the "
                                    "luminous efficiency weights), cannot normalise to illuminance_lux");
      pl.log_scale = std::log(l.illuminance_lux) - log_lum;
      pl.scale = std::exp(pl.log_scale);
      pl.in_logs = true;
      pl.irradiance = shape->scaled_log(pl.log_scale);
    }
    pl.nodes = c.nodes;
    pl.error = c.error;
    pl.within_tolerance = c.within_tolerance;
    m.lights.push_back(pl);
  }
  const double inv_pi = 1.0 / std::numbers::pi;
  // A texture's decoded texels, shared with the scene.
  const auto bound = [&](const scene::TextureRef& ref) {
    BoundTexture b;
    if (ref.used()) b.texture = sc.textures[std::size_t(ref.texture)];
    b.ref = ref;
    return b;
  };
  std::map<std::pair<size_t, double>, SpectrumPtr> grey_terms; // (light, grey value)
  for (const scene::MaterialDesc& mat : sc.materials) {
    PreparedMaterial pm;
    if (mat.per_hit_colour() && mat.type == scene::MaterialDesc::Type::Lambert) {
      pm.per_hit_reflectance = true;
      pm.base.factor = mat.factor;
      pm.base.texture = bound(mat.texture);
      pm.base.vertex_colours = mat.vertex_colours;
    }
    if (mat.emission) {
      const scene::SurfaceEmission& e = *mat.emission;
      pm.emits = true;
      if (e.texture.used()) {
        pm.per_hit_emission = true;
        pm.emission_colour.factor = e.factor;
        pm.emission_colour.texture = bound(e.texture);
        // White's RGB radiance is the RGB white alone (its upsampling is flat 1): the
        // per-hit chromaticity multiplies it as rho.
        pm.emission.smooth = spectral::rgb_radiance_spectrum(glm::dvec3(e.luminance));
      } else {
        pm.emission = emission_term(e.spectrum, 1.0);
      }
    }
    // Load the upsampling table here, before any pixel, so that a missing or invalid data
    // file stops the run with its one-line error and no output.
    if (pm.per_hit_reflectance || pm.per_hit_emission) spectral::RgbToSpectrumTable::shared();
    if (mat.type == scene::MaterialDesc::Type::Emitter) {
      pm.emitter = true;
      pm.emission = emission_term(mat.spectrum, mat.scale);
    } else {
      for (size_t li = 0; li < m.lights.size(); ++li) {
        const PreparedLight& pl = m.lights[li];
        RadianceTerm t;
        if (mat.spectrum.is_lines()) {
          t.lines = mat.spectrum.lines;
          // Line reflectance weights are equivalent widths in nm (docs/scene-format.md):
          // reflected line radiance w_i * 1 nm * E(lambda_i) / pi, in W sr^-1 m^-2.
          t.modulation = pl.irradiance;
          t.line_scale = inv_pi * spectral::kNanometre;
        } else if (const std::optional<double> grey = mat.spectrum.smooth->constant_value()) {
          // Grey: fold rho / pi into the light's own form (its closed form, when it has
          // one; no product, one call per node). Scaling the unit-scale shape by
          // scale * rho / pi keeps the light's scale the one product it always was.
          // (In logarithms where the light's scale is held as one.)
          // Materials of one grey value under one light share the spectrum (the same
          // object, the same values), so that the sensor builds one per-hit kernel for all
          // the textured materials of a light (SpectralSensor::bind).
          SpectrumPtr& shared = grey_terms[{li, *grey}];
          if (!shared)
            shared = pl.in_logs
                         ? sc.lights[li].spectrum.smooth->scaled_log(pl.log_scale + std::log(*grey * inv_pi))
                         : sc.lights[li].spectrum.smooth->scaled(pl.scale * *grey * inv_pi);
          t.smooth = shared;
        } else {
          t.smooth = std::make_shared<spectral::ProductSpectrum>(mat.spectrum.smooth, pl.irradiance, inv_pi);
        }
        pm.per_light.push_back(std::move(t));
      }
    }
    m.materials.push_back(std::move(pm));
  }
  if (sc.background.spectrum && sc.background.scale > 0.0) {
    m.has_background = true;
    m.background = emission_term(*sc.background.spectrum, sc.background.scale);
  }
  return m;
}

} // namespace relray::render
