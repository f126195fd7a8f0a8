// Everything a scene needs before its first frame, built once and shared read-only by all
// frames and threads (docs/architecture.md): the CIE tables and wavelength quadrature (the
// spectral sensor), every radiance term bound to its observation method, the Embree
// geometry and the per-object shading. Nothing here depends on the observer, so an
// animation renders every frame from one PreparedScene.
#pragma once

#include "relray/geometry/embree_scene.h"
#include "relray/geometry/ray.h"
#include "relray/relativity/effects.h"
#include "relray/render/shading.h"
#include "relray/scene/mesh.h"
#include "relray/scene/scene.h"
#include "relray/spectral/cmf.h"

#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace relray::render {

// Per-object shading data: the material and, for checkered planes, the plane's frame.
struct ObjectShading {
  int material = -1;
  int checker_material = -1;
  double checker_size = 1.0;
  double checker_inverse = 0.0;       // 1 / checker_size where that is exact (a power of two), else 0
  void set_checker_size(double size); // sets both
  glm::dvec3 origin{0.0}, u{1, 0, 0}, v{0, 0, 1};
  // The material at world point p (the checker's squares: docs/scene-format.md). Inline:
  // the render loop asks per hit.
  int material_at(const glm::dvec3& p) const;
};

inline int ObjectShading::material_at(const glm::dvec3& p) const {
  if (checker_material < 0) return material;
  const glm::dvec3 q = p - origin;
  // Parity of floor(u) + floor(v), for every double: below 2^53 in magnitude x truncates
  // exactly to a 64-bit integer t, floor(x) = t - (t > x), and its low bit is the parity
  // (no library floor: this runs per hit); from 2^53 on doubles are even integers, and
  // non-finite cells (NaN fails the test too) count as even.
  auto odd = [](double x) {
    if (!(std::abs(x) < 0x1p53)) return false;
    const std::int64_t t = std::int64_t(x);
    const std::int64_t f = t - (double(t) > x ? 1 : 0);
    return (f & 1) != 0;
  };
  const double qu = glm::dot(q, u), qv = glm::dot(q, v);
  const bool a = odd(checker_inverse > 0.0 ? qu * checker_inverse : qu / checker_size);
  const bool b = odd(checker_inverse > 0.0 ? qv * checker_inverse : qv / checker_size);
  return a != b ? checker_material : material;
}

// The scene's identity and options as they go into each frame's metadata.
struct SceneInfo {
  std::filesystem::path file;
  std::string display_name; // scene::Scene::display_name
  std::string file_sha256;
  std::string source_json;
  std::vector<std::string> overrides;
  scene::SpectralMethod spectral_method = scene::SpectralMethod::Auto;
  int spectral_samples = 0;
  scene::ColourObserver observer = scene::ColourObserver::Cie1931_2deg;
  scene::OutputColourSpace colorspace = scene::OutputColourSpace::Rec709;
  int cryptomatte_depth = 6; // output.cryptomatte_depth
};

class PreparedScene {
public:
  // Throws std::runtime_error naming the scene file for what the loader could not know
  // (a light without visible power), GeometryError for Embree failures. `max_rapidity`:
  // the largest rapidity any frame's observer has (the spectral error bound covers D in
  // [e^-eta, e^eta]); negative means the scene camera's. `job_rapidity` (a sequence job,
  // <= max_rapidity): the largest rapidity of the frames this process renders, for which
  // alone the Planck tables are built (SpectralPolicy::part_rapidity); negative: all.
  explicit PreparedScene(const scene::Scene& scene, double max_rapidity = -1.0, double job_rapidity = -1.0);
  PreparedScene(const PreparedScene&) = delete;
  PreparedScene& operator=(const PreparedScene&) = delete;

  const spectral::ColorMatchingFunctions& cmf() const { return *cmf_; }
  const SpectralSensor& sensor() const { return *sensor_; }
  const ShadingModel& shading() const { return shading_; }
  const geometry::SceneGeometry& geometry() const { return *geometry_; }
  const std::vector<ObjectShading>& objects() const { return objects_; }
  const relativity::Effects& effects() const { return effects_; }
  // The material of a surface hit: its glTF primitive's, else its object's (a checkered
  // plane's square: ObjectShading::material_at). Inline: the render loop asks per hit.
  int material_at(const geometry::Hit& hit) const {
    return hit.surface ? hit.surface->material : objects_[size_t(hit.object)].material_at(hit.position);
  }
  const SceneInfo& info() const { return info_; }
  // Material names, in the order of shading().materials (for the plan's spectral lines).
  const std::vector<std::string>& material_names() const { return material_names_; }
  // Object names, in the order of objects(): the scene's, "objects[i]" where none is given
  // (the names the Cryptomatte object layer hashes).
  const std::vector<std::string>& object_names() const { return object_names_; }

  // What was built, for the render plan: a Lambert material lit by some light is used
  // by some object (shadow rays are cast), and how many (material, light) terms exist.
  bool casts_shadow_rays() const { return shadow_rays_; }
  int lambert_light_pairs() const { return lambert_light_pairs_; }
  bool has_background() const { return shading_.has_background; }
  // No material has a base colour that changes per hit (a glTF texture or vertex colours)
  // or glTF emission: then, on a scene without glTF instances, the batch Li may take its
  // lean path (integrator_lean.cpp). Found once here, not per batch.
  bool uniform_materials() const { return uniform_materials_; }
  // Whether the spectral bound was checked over exactly what an observer sees: every
  // direction of its velocity (a sequence's bound, or an observer no faster than it), or
  // the scene camera's own view (a single frame, the default), which only that camera's
  // observer and projection see.
  bool spectral_bound_covers(const relativity::Velocity& v, const glm::dvec3& forward,
                             const glm::dvec3& up) const;

private:
  // The scene camera's velocity and orientation when the bound covers only its view.
  struct View {
    double rapidity;
    glm::dvec3 direction, forward, up;
  };
  std::optional<View> view_;
  SceneInfo info_;
  relativity::Effects effects_;
  std::unique_ptr<const spectral::ColorMatchingFunctions> cmf_;
  std::unique_ptr<const SpectralSensor> sensor_; // refers to *cmf_
  ShadingModel shading_;                         // bound to *sensor_
  std::unique_ptr<const geometry::Device> device_;
  std::unique_ptr<const geometry::SceneGeometry> geometry_; // made from *device_
  std::vector<ObjectShading> objects_;
  bool shadow_rays_ = false;
  bool uniform_materials_ = true;
  int lambert_light_pairs_ = 0;
  std::vector<std::string> material_names_, object_names_;
};

} // namespace relray::render
