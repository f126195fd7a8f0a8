#include "relray/render/integrator.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

namespace relray::render {

glm::dvec3 Integrator::Li(const geometry::Ray& ray, double D, IntegratorCounters& c) const {
  const ShadingModel& shading = scene_.shading();
  const SpectralSensor& sensor = scene_.sensor();
  ++c.primary;
  const geometry::Hit hit = scene_.geometry().intersect(ray);
  if (!hit.hit) {
    if (!shading.has_background) return glm::dvec3(0.0);
    ++c.spectral;
    return sensor.observe(shading.background, D);
  }
  const int mi = scene_.objects()[size_t(hit.object)].material_at(hit.position);
  const PreparedMaterial& m = shading.materials[size_t(mi)];
  if (m.emitter) {
    ++c.spectral;
    return sensor.observe(m.emission, D);
  }
  glm::dvec3 xyz(0.0);
  // Offset shadow-ray origins along the normal by ~64 float ulps of the largest
  // coordinate involved (hit point, ray origin, distance): the rounding of Embree's
  // single-precision hit, independent of the scene's scale.
  const double mag =
      std::max({std::abs(hit.position.x), std::abs(hit.position.y), std::abs(hit.position.z),
                std::abs(ray.origin.x), std::abs(ray.origin.y), std::abs(ray.origin.z), hit.t});
  const double eps = 64.0 * 0x1.0p-24 * std::max(mag, 1e-30);
  for (size_t l = 0; l < shading.lights.size(); ++l) {
    const double cos_theta = glm::dot(hit.normal, shading.lights[l].to_light);
    if (cos_theta <= 0.0) continue;
    const geometry::Ray sray{hit.position + eps * hit.normal, shading.lights[l].to_light, 0.0,
                             std::numeric_limits<double>::infinity()};
    ++c.shadow;
    if (scene_.geometry().occluded(sray)) continue;
    ++c.spectral;
    xyz += cos_theta * sensor.observe(m.per_light[l], D);
  }
  return xyz;
}

geometry::Hit Integrator::first_hit(const geometry::Ray& ray, IntegratorCounters& c) const {
  ++c.aov;
  return scene_.geometry().intersect(ray);
}

} // namespace relray::render
