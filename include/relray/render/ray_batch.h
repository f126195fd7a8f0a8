// Many observer rays answered the one way `relray trace` and the Python API's trace()
// share (docs/trace.md). The scene is prepared with spectral method "exact" on the finest
// node grid (RayTracer::scene_overrides); then each smooth term that has a closed form on
// that grid (a Planck spectrum through its table F(T/D), Rayleigh-Jeans and constant
// spectra as power laws of D) is observed through it, and every other term by direct
// quadrature as before. The closed forms agree with direct quadrature over the same nodes
// within their stated bounds (spectral/observation.h), and at D = 1 the direct quadrature
// is used itself (computed once); error_bound() is the largest of
// the terms', so every XYZ component is within that relative bound of the direct
// quadrature of all terms (a sum of non-negative terms is off by at most its worst term's
// relative error). Each answer depends on its ray alone: the same bits on any thread
// count and in any batch.
#pragma once

#include "relray/render/prepared_scene.h"
#include "relray/render/ray_query.h"
#include "relray/scene/formats/ray_list_file.h"
#include "relray/spectral/observation.h"

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace relray::render {

class RayTracer {
public:
  // The --set overrides that prepare a scene for tracing: method exact, the most nodes.
  static std::vector<std::string> scene_overrides();
  // `scene` prepared with scene_overrides(), observed at `velocity` (every direction: the
  // scene should be prepared with PreparedScene(scene, velocity's rapidity)).
  RayTracer(const PreparedScene& scene, const relativity::Velocity& velocity,
            std::vector<double> wavelengths_nm);
  RayAnswer answer(const scene::ObserverRay& ray) const;
  // The largest stated relative error of a closed form against direct quadrature over the
  // same nodes (0 when every term is observed by direct quadrature or exactly).
  double error_bound() const { return bound_; }
  // Smooth terms observed through a closed form, and in all.
  int closed_form_terms() const { return closed_; }
  int smooth_terms() const { return smooth_; }
  const std::vector<double>& wavelengths() const { return wavelengths_; }

private:
  glm::dvec3 observe(const ShadedRay& s, double D) const;
  const PreparedScene& scene_;
  relativity::Velocity velocity_;
  relativity::Aberration aberration_;
  std::vector<double> wavelengths_;
  struct Fast {
    std::unique_ptr<const spectral::Observation> observation;
    // At D = 1 (every ray of an observer at rest) the direct quadrature itself, computed
    // once: the light's normalisation is that sum, so a grey wall facing E lux gives
    // rho E / pi to rounding, as before.
    glm::dvec3 at_rest{0.0};
  };
  std::unordered_map<const RadianceTerm*, Fast> fast_;
  double bound_ = 0.0;
  int closed_ = 0, smooth_ = 0;
};

} // namespace relray::render
