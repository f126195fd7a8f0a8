// The render plan: which stages a frame runs, read from what was built (the prepared
// scene, the observer and the film), not worked out again from the description
// (docs/architecture.md). Stages that are not needed are not run: an observer at rest
// does no aberration or Doppler work, scenes without a lit Lambert surface trace no shadow
// rays, AOVs are computed only when asked for; RenderStats counts each stage's work, and
// tests check that a skipped stage counted none. `relray info` and `-v` print it and the
// EXR stores it.
#pragma once

#include "relray/camera/observer.h"
#include "relray/render/film.h"
#include "relray/render/prepared_scene.h"

#include <string>
#include <vector>

namespace relray::render {

// One prepared spectral term (or a light's normalisation) and its quadrature.
struct SpectralTermPlan {
  std::string what;        // "light 0 normalisation", "material 'floor' x light 0", ...
  int nodes = 0;           // observer wavelength nodes it uses
  double error = 0.0;      // its computed relative error bound (spectral/quadrature_error.h)
  double at_doppler = 1.0; // where over the checked D range the bound is largest
  bool within_tolerance = true;
  std::string method; // its observation's (spectral::Observation::method), "" for none
};

struct RenderPlan {
  bool at_rest = true;         // beta = 0: no relativistic work at all
  bool aberrate = false;       // inverse-aberrate primary rays
  bool doppler_factor = false; // compute D per sample (needed by Doppler or searchlight)
  bool shadow_rays = false;    // some object has a Lambert material lit by some light
  bool background = false;     // a background spectrum is set
  scene::SpectralMethod spectral_method = scene::SpectralMethod::Auto;
  int spectral_samples = 0; // observer wavelength nodes
  double spectral_spacing_nm = 0.0;
  int lambert_light_pairs = 0;  // (material, light) radiance terms prepared
  std::vector<scene::Aov> aovs; // the film's AOVs, in channel order
  // The spectral error bound: the tolerance, the D range it covers, and every term.
  double spectral_tolerance = 0.0;
  double doppler_min = 1.0, doppler_max = 1.0;
  std::string doppler_range_source; // how [doppler_min, doppler_max] was found
  // The frame's observer is within the rapidity the bound was computed for (a PreparedScene
  // made for slower observers does not cover it; the plan says so).
  bool spectral_bound_covers_observer = true;
  std::vector<SpectralTermPlan> spectral_terms;
  double spectral_error_max() const; // the largest term bound (0 without smooth terms)
  // "term: N nodes, error <= E (at D = d)" for each term, joined by "; ".
  std::string spectral_error_summary() const;

  // One line per decision, e.g. "aberration of primary rays: on".
  std::string describe() const;
};

// What the observer and the scene's effect switches decide for a frame: render_frame runs
// by it and make_plan reports it (one function, so that the two cannot disagree).
struct FrameDecisions {
  bool at_rest = true;         // beta = 0: no relativistic work at all
  bool aberrate = false;       // inverse-aberrate primary rays
  bool doppler_factor = false; // compute D per sample (needed by Doppler or searchlight)
};
FrameDecisions decide(const PreparedScene& scene, const camera::Observer& observer);

// `aovs`: the AOVs the frame's film has (no film need exist: `relray info` plans without
// allocating one).
RenderPlan make_plan(const PreparedScene& scene, const camera::Observer& observer,
                     const std::vector<scene::Aov>& aovs);

} // namespace relray::render
