#include "relray/render/render_plan.h"

#include <algorithm>
#include <sstream>

namespace relray::render {

FrameDecisions decide(const PreparedScene& scene, const camera::Observer& observer) {
  const relativity::Effects& fx = scene.effects();
  FrameDecisions d;
  d.at_rest = observer.at_rest();
  d.aberrate = !d.at_rest && fx.aberration;
  d.doppler_factor = !d.at_rest && (fx.doppler || fx.searchlight);
  return d;
}

RenderPlan make_plan(const PreparedScene& scene, const camera::Observer& observer,
                     const std::vector<scene::Aov>& aovs) {
  RenderPlan p;
  const relativity::Effects& fx = scene.effects();
  const FrameDecisions d = decide(scene, observer); // the ones render_frame runs by
  p.at_rest = d.at_rest;
  p.aberrate = d.aberrate;
  p.doppler_factor = d.doppler_factor;
  p.shadow_rays = scene.casts_shadow_rays();
  p.lambert_light_pairs = scene.lambert_light_pairs();
  p.background = scene.has_background();
  p.spectral_method = scene.info().spectral_method;
  const spectral::SpectralQuadrature& q = scene.sensor().quadrature();
  p.spectral_samples = q.size();
  p.spectral_spacing_nm = q.spacing_nm();
  for (const AovSpec* a : aov_specs(aovs)) {
    // Ids are exact in float32 only up to 2^24 (film.h, kMaxExactId).
    if (a->aov == scene::Aov::ObjectId) check_id_count(a->aov, scene.objects().size());
    if (a->aov == scene::Aov::MaterialId) check_id_count(a->aov, scene.material_names().size());
    p.aovs.push_back(a->aov);
  }

  const SpectralSensor& sensor = scene.sensor();
  p.spectral_tolerance = sensor.policy().tolerance;
  const std::vector<double>& probes = sensor.probes();
  p.doppler_min = *std::min_element(probes.begin(), probes.end());
  p.doppler_max = *std::max_element(probes.begin(), probes.end());
  const SpectralPolicy& policy = sensor.policy();
  if (p.at_rest || !fx.doppler)
    p.doppler_range_source = "D = 1 only: no Doppler shift";
  else if (policy.view_d_hi > 0.0)
    p.doppler_range_source =
        "the camera's view: the angles from the direction of motion on a 65 x 65 film grid, "
        "widened by two grid steps, mapped to D";
  else
    p.doppler_range_source =
        "every direction at rapidity " + std::to_string(policy.rapidity) + ": [e^-eta, e^eta]";
  p.spectral_bound_covers_observer =
      p.at_rest || scene.spectral_bound_covers(observer.velocity(), observer.forward(), observer.up());
  const ShadingModel& m = scene.shading();
  for (size_t l = 0; l < m.lights.size(); ++l) {
    const PreparedLight& pl = m.lights[l];
    p.spectral_terms.push_back({"light " + std::to_string(l) + " normalisation (D = 1)", pl.nodes,
                                pl.error.relative, pl.error.at_doppler, pl.within_tolerance, std::string()});
  }
  auto add = [&](const RadianceTerm& t, const std::string& what) {
    if (t.smooth)
      p.spectral_terms.push_back({what, t.nodes, t.error.relative, t.error.at_doppler, t.within_tolerance,
                                  (t.observation ? t.observation->method() : std::string()) +
                                      (t.reflected ? "; " + t.reflected->method() : std::string())});
  };
  for (size_t i = 0; i < m.materials.size(); ++i) {
    const std::string name =
        "material '" + (i < scene.material_names().size() ? scene.material_names()[i] : std::to_string(i)) +
        "'";
    const PreparedMaterial& pm = m.materials[i];
    if (pm.emitter || pm.emits) add(pm.emission, name + " emission");
    for (size_t l = 0; l < pm.per_light.size(); ++l)
      add(pm.per_light[l], name + " x light " + std::to_string(l));
  }
  if (m.has_background) add(m.background, "background");
  return p;
}

double RenderPlan::spectral_error_max() const {
  double e = 0.0;
  for (const SpectralTermPlan& t : spectral_terms)
    e = std::max(e, t.error);
  return e;
}

std::string RenderPlan::spectral_error_summary() const {
  std::ostringstream s;
  s.precision(3);
  for (size_t i = 0; i < spectral_terms.size(); ++i) {
    const SpectralTermPlan& t = spectral_terms[i];
    s << (i ? "; " : "") << t.what << ": " << t.nodes << " nodes, error <= " << t.error
      << " (at D = " << t.at_doppler << ")" << (t.within_tolerance ? "" : " ABOVE TOLERANCE at the node cap");
  }
  return s.str();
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
    s << "  Planck terms: a table of F(T/D); Rayleigh-Jeans and constant terms: D^p x a constant XYZ;\n"
         "  other smooth terms: a table over ln D for the render's D range where it pays, else direct\n"
         "  quadrature D^-5 L(lambda'/D); lines: exact sums (each term's method below)\n";
  else
    s << "  every smooth term: direct quadrature D^-5 L(lambda'/D); lines: exact sums\n";
  s.precision(3);
  s << "spectral error bound (tolerance " << spectral_tolerance << " relative, over D in [" << doppler_min
    << ", " << doppler_max << "]; |Q_N - Q_(N+1)/2|, docs/physics.md section 4):\n";
  if (!doppler_range_source.empty()) s << "  D range from " << doppler_range_source << "\n";
  if (!spectral_bound_covers_observer)
    s << "  NOT COVERING this observer: its D range is wider than the one checked (the scene was prepared "
         "for "
         "slower observers)\n";
  if (spectral_terms.empty()) s << "  no smooth spectra (lines are exact sums)\n";
  for (const SpectralTermPlan& t : spectral_terms) {
    s << "  " << t.what << ": " << t.nodes << " nodes" << (t.nodes > spectral_samples ? " (raised)" : "")
      << ", error <= " << t.error << " at D = " << t.at_doppler;
    if (!t.method.empty()) s << ", " << t.method;
    if (!t.within_tolerance) s << "  ABOVE TOLERANCE: the node cap is reached";
    s << "\n";
  }
  s.precision(6);
  s << "AOVs:";
  for (scene::Aov a : aovs)
    s << " " << scene::to_string(a);
  if (aovs.empty()) s << " none";
  s << "\n";
  return s.str();
}

} // namespace relray::render
