#include "relray/render/render_plan.h"

#include <sstream>

namespace relray::render {

RenderPlan make_plan(const scene::Scene& sc) {
  RenderPlan p;
  const auto& fx = sc.render.effects;
  p.at_rest = sc.camera.velocity.at_rest();
  p.aberrate = !p.at_rest && fx.aberration;
  p.doppler_factor = !p.at_rest && (fx.doppler || fx.searchlight);
  bool lambert = false;
  int lambert_count = 0;
  for (const auto& m : sc.materials)
    if (m.type == scene::MaterialDesc::Type::Lambert) {
      lambert = true;
      ++lambert_count;
    }
  p.shadow_rays = lambert && !sc.lights.empty() && !sc.objects.empty();
  p.lambert_light_pairs = lambert_count * int(sc.lights.size());
  p.background = sc.background.spectrum.has_value() && sc.background.scale > 0.0;
  p.spectral_method = sc.render.spectral.method;
  p.spectral_samples = sc.render.spectral.samples;
  p.spectral_spacing_nm = 470.0 / double(p.spectral_samples - 1);
  for (const std::string& a : sc.output.aovs) {
    if (a == "doppler")
      p.aovs.doppler = true;
    else if (a == "depth")
      p.aovs.depth = true;
    else if (a == "world_direction")
      p.aovs.world_direction = true;
    else if (a == "normal")
      p.aovs.normal = true;
    else if (a == "object_id")
      p.aovs.object_id = true;
    else if (a == "stderr")
      p.aovs.stderr_rgb = true;
  }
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
  s << "spectral: " << spectral_method << ", " << spectral_samples
    << " observer wavelengths over 360-830 nm (" << spectral_spacing_nm
    << " nm apart, piecewise-linear interpolant)\n";
  if (spectral_method == "auto")
    s << "  Planck terms: B(lambda', T/D) per node; Rayleigh-Jeans and constant terms: D^p x a constant "
         "XYZ;\n"
         "  other smooth terms: direct quadrature D^-5 L(lambda'/D); lines: exact sums\n";
  else
    s << "  every smooth term: direct quadrature D^-5 L(lambda'/D); lines: exact sums\n";
  s << "AOVs:";
  bool any = false;
  auto aov = [&](bool b, const char* n) {
    if (b) {
      s << " " << n;
      any = true;
    }
  };
  aov(aovs.doppler, "doppler");
  aov(aovs.depth, "depth");
  aov(aovs.world_direction, "world_direction");
  aov(aovs.normal, "normal");
  aov(aovs.object_id, "object_id");
  aov(aovs.stderr_rgb, "stderr");
  if (!any) s << " none";
  s << "\n";
  return s.str();
}

} // namespace relray::render
