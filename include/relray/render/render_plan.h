// The render plan: which stages a scene and its options need (docs/architecture.md "The render
// plan"). Stages that are not needed are not run: an observer at rest does no
// aberration or Doppler work, emitter-only scenes trace no shadow rays, AOVs are
// computed only when asked for. `relray info` prints it and the EXR stores it.
#pragma once

#include "relray/scene/scene.h"

#include <string>

namespace relray::render {

struct AovFlags {
  bool doppler = false, depth = false, world_direction = false, normal = false, object_id = false,
       stderr_rgb = false;
  // AOVs of the pixel-centre ray: its direction and D, and (for some) its first hit.
  bool needs_centre_ray() const { return doppler || world_direction || needs_centre_trace(); }
  bool needs_centre_trace() const { return depth || normal || object_id; }
};

struct RenderPlan {
  bool at_rest = true;         // beta = 0: no relativistic work at all
  bool aberrate = false;       // inverse-aberrate primary rays
  bool doppler_factor = false; // compute D per sample (needed by Doppler or searchlight)
  bool shadow_rays = false;    // some Lambert surface and some light exist
  bool background = false;     // a background spectrum is set
  std::string spectral_method; // "auto" or "exact"
  int spectral_samples = 0;    // observer wavelength nodes
  double spectral_spacing_nm = 0.0;
  int lambert_light_pairs = 0; // (material, light) radiance terms prepared
  AovFlags aovs;

  // One line per decision, e.g. "aberration: on (beta = 0.9)".
  std::string describe() const;
};

RenderPlan make_plan(const scene::Scene& scene);

} // namespace relray::render
