#include "relray/render/render_plan.h"

#include <sstream>

namespace relray::render {

RenderPlan make_plan(const PreparedScene& scene, const camera::Observer& observer,
                     const std::vector<scene::Aov>& aovs) {
  RenderPlan p;
  const relativity::Effects& fx = scene.effects();
  // The same decisions render_frame takes from the same objects.
  p.at_rest = observer.at_rest();
  p.aberrate = !p.at_rest && fx.aberration;
  p.doppler_factor = !p.at_rest && (fx.doppler || fx.searchlight);
  p.shadow_rays = scene.casts_shadow_rays();
  p.lambert_light_pairs = scene.lambert_light_pairs();
  p.background = scene.has_background();
  p.spectral_method = scene.info().spectral_method;
  const spectral::SpectralQuadrature& q = scene.sensor().quadrature();
  p.spectral_samples = q.size();
  p.spectral_spacing_nm = q.spacing_nm();
  for (const AovSpec* a : aov_specs(aovs))
    p.aovs.push_back(a->aov);
  return p;
}

std::string RenderPlan::describe() const {
  std::ostringstream s;
  auto on = [](bool b) { return b ? "on" : "off"; };
  s << "observer: " << (at_rest ? "at rest (no aberration or Doppler work)" : "moving") << "\n";
  s << "aberration of primary rays: " << on(aberrate) << "\n";
  s << "Doppler factor per sample: " << on(doppler_factor) << "\n";
  s << "shadow rays: " << on(shadow_rays) << " (" << lambert_light_pairs << " material-light pairs)\n";
  s << "background: " << (background ? "spectrum" : "black") << "\n";
  s << "spectral: " << scene::to_string(spectral_method) << ", " << spectral_samples
    << " observer wavelengths over 360-830 nm (" << spectral_spacing_nm
    << " nm apart, piecewise-linear interpolant)\n";
  if (spectral_method == scene::SpectralMethod::Auto)
    s << "  Planck terms: B(lambda', T/D) per node; Rayleigh-Jeans and constant terms: D^p x a constant "
         "XYZ;\n"
         "  other smooth terms: direct quadrature D^-5 L(lambda'/D); lines: exact sums\n";
  else
    s << "  every smooth term: direct quadrature D^-5 L(lambda'/D); lines: exact sums\n";
  s << "AOVs:";
  for (scene::Aov a : aovs)
    s << " " << scene::to_string(a);
  if (aovs.empty()) s << " none";
  s << "\n";
  return s.str();
}

} // namespace relray::render
