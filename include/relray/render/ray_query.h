// One observer-frame ray, answered exactly: the oracle of `relray trace` (docs/trace.md).
// The ray's event and its S' viewing direction, with the scene camera's velocity, give the
// world direction and the Doppler factor (docs/physics.md section 2); the world ray is
// traced and shaded as in a render (Integrator::shade), and the radiance terms it brings
// back are observed at that D: XYZ with the prepared scene's sensor (make the scene's
// spectral method "exact" for direct quadrature), and observed spectral radiance at given
// observer wavelengths, L'(lambda') = factor * L(lambda' * arg_scale) per the effect
// switches (spectral::smooth_transform; physics.md section 3).
#pragma once

#include "relray/relativity/aberration.h"
#include "relray/relativity/velocity.h"
#include "relray/render/integrator.h"
#include "relray/render/prepared_scene.h"

#include <glm/vec3.hpp>
#include <vector>

namespace relray::render {

struct RayAnswer {
  relativity::AberratedDirection world; // world-frame direction and D
  bool hit = false;
  double distance = 0.0; // world-frame distance to the hit
  int object = -1, material = -1;
  glm::dvec3 xyz{0.0}; // observed, Y in cd/m^2
  // Observed spectral radiance (W sr^-1 m^-3) at each requested observer wavelength (nm),
  // from the smooth terms; lines have no spectral density and add to XYZ only.
  std::vector<double> spectral_radiance;
  bool has_lines = false; // a line term contributed to XYZ
};

// The XYZ (Y in cd/m^2) of a shaded ray's terms observed at D: what Integrator::Li gives.
glm::dvec3 observe_terms(const PreparedScene& scene, const ShadedRay& shaded, double D);
// Adds the observed spectral radiance (W sr^-1 m^-3) of the shaded ray's smooth terms at
// the observer wavelengths (nm) into out[i] (docs/physics.md section 3, per the effect
// switches); returns whether a line term (no spectral density) was left out. Shared by
// `relray trace` and the spectral image of a render.
bool add_observed_spectral_radiance(const PreparedScene& scene, const ShadedRay& shaded, double D,
                                    const std::vector<double>& wavelengths_nm, std::vector<double>& out);

RayAnswer query_ray(const PreparedScene& scene, const relativity::Velocity& velocity, double t,
                    const glm::dvec3& position, const glm::dvec3& direction_observer,
                    const std::vector<double>& wavelengths_nm);

} // namespace relray::render
